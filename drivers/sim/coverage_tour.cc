#include "drivers/sim/coverage_tour.h"

#include <utility>

namespace seekmap::drivers::sim {

CoverageTour::CoverageTour(std::shared_ptr<Simulator> simulator, MobileBaseInterface* base,
                           ExplorerOptions explorer, bool end_scenario)
    : simulator_(std::move(simulator)),
      base_(base),
      options_(explorer),
      end_scenario_(end_scenario) {
  options_.robot_radius_m = simulator_->options().robot.radius_m;
  simulator_->AttachDriver();
}

void CoverageTour::Cycle(SteadyTime now) {
  if (finished_ || base_->state() != LifecycleState::kActive) return;
  const SimTruth truth = simulator_->Truth();
  if (truth.periods_reached <= commanded_periods_) return;  // the period is commanded
  if (!explorer_) explorer_.emplace(&simulator_->world(), options_, simulator_->start_pose());
  observations_.clear();
  simulator_->TakeObservations(&observations_);
  for (const SimObservation& o : observations_) explorer_->Observe(o.laser_pose, o.scan);
  const Explorer::Command c = explorer_->Update(truth.robot_pose, truth.time_s, truth.collided);
  commanded_periods_ = truth.periods_reached;
  simulator_->SetScenarioProgress(explorer_->coverage());
  if (explorer_->finished()) {
    (void)base_->Stop();
    if (end_scenario_) simulator_->EndScenario();
    finished_ = true;
    return;
  }
  (void)base_->SetVelocity({c.v_mps, c.omega_radps}, now);
}

}  // namespace seekmap::drivers::sim
