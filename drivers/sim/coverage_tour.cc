#include "drivers/sim/coverage_tour.h"

#include <utility>

namespace seekmap::drivers::sim {

CoverageTour::CoverageTour(std::shared_ptr<Simulator> simulator, MobileBaseInterface* base,
                           ExplorerOptions explorer)
    : simulator_(std::move(simulator)), base_(base), options_(explorer) {
  options_.robot_radius_m = simulator_->options().robot.radius_m;
}

void CoverageTour::Cycle(SteadyTime now) {
  if (finished_ || base_->state() != LifecycleState::kActive) return;
  if (!explorer_) explorer_.emplace(&simulator_->world(), options_, simulator_->start_pose());
  observations_.clear();
  simulator_->TakeObservations(&observations_);
  for (const SimObservation& o : observations_) explorer_->Observe(o.laser_pose, o.scan);
  const SimTruth truth = simulator_->Truth();
  if (!have_command_ || truth.time_s != last_update_s_) {
    // A new simulated instant: the explorer decides. Otherwise the last
    // command is repeated (it keeps the base's watchdog fed while the
    // simulation has not stepped).
    const Explorer::Command c = explorer_->Update(truth.robot_pose, truth.time_s, truth.collided);
    last_command_ = {c.v_mps, c.omega_radps};
    last_update_s_ = truth.time_s;
    have_command_ = true;
  }
  simulator_->SetScenarioProgress(explorer_->coverage());
  if (explorer_->finished()) {
    (void)base_->Stop();
    simulator_->EndScenario();
    finished_ = true;
    return;
  }
  (void)base_->SetVelocity(last_command_, now);
}

}  // namespace seekmap::drivers::sim
