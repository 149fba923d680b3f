#ifndef SEEKMAP_DRIVERS_SIM_COVERAGE_TOUR_H_
#define SEEKMAP_DRIVERS_SIM_COVERAGE_TOUR_H_

#include <memory>
#include <optional>
#include <vector>

#include "drivers/interfaces/mobile_base.h"
#include "drivers/sim/explorer.h"
#include "drivers/sim/simulator.h"

namespace seekmap::drivers::sim {

// The simulator's driver: tours the simulated world with the coverage
// explorer (sim::Explorer), steering the robot through its base's
// MobileBaseInterface as any client would. It plans on the world and follows
// the true pose (Simulator's truth), which only the simulator's stand-in for
// whoever steers the robot may do; the system under test sees only odometry
// and scans. It attaches to the simulator as its driver: one command per
// control period, in lockstep, so a tour repeats exactly whatever the
// threads' timing. When the tour is done it stops the base and ends the
// scenario (the simulation's status turns finished), or, with
// end_scenario false, leaves the simulation running for whoever drives
// next (still in lockstep: the next driver commands every period, a stop
// included, or the simulation waits).
//
// Thread-safety: Cycle from one thread (the runtime's task loop, or a
// test's); the Simulator synchronises with its intake thread.
class CoverageTour {
 public:
  // `simulator` and `base` must outlive the tour; `base` is the simulator's.
  // explorer.robot_radius_m is overridden with the simulated robot's radius.
  CoverageTour(std::shared_ptr<Simulator> simulator, MobileBaseInterface* base,
               ExplorerOptions explorer, bool end_scenario = true);

  // One control step at `now`: when the simulation has reached a new control
  // period (it waits there: AttachDriver's lockstep), credits the scans
  // emitted since the last step and commands the base for the period.
  // Does nothing before the base is active and once finished.
  void Cycle(SteadyTime now);

  bool finished() const { return finished_; }
  // Seen / target cells, [0, 1].
  double coverage() const { return explorer_ ? explorer_->coverage() : 0.0; }
  // Null before the first Cycle after configuration.
  const Explorer* explorer() const { return explorer_ ? &*explorer_ : nullptr; }

 private:
  std::shared_ptr<Simulator> simulator_;
  MobileBaseInterface* base_;
  ExplorerOptions options_;
  bool end_scenario_;
  std::optional<Explorer> explorer_;
  std::vector<SimObservation> observations_;
  bool finished_ = false;
  // Control periods commanded (SimTruth::periods_reached when last commanded).
  uint64_t commanded_periods_ = 0;
};

}  // namespace seekmap::drivers::sim

#endif  // SEEKMAP_DRIVERS_SIM_COVERAGE_TOUR_H_
