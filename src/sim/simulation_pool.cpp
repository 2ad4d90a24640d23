// SPDX-License-Identifier: GPL-3.0-or-later
#include "hormodular/sim/simulation_pool.hpp"

namespace hormodular {

SimulationPool::Lease SimulationPool::acquire() {
  std::unique_ptr<MujocoSimulation> simulation;
  {
    std::lock_guard lock(mutex_);
    if (!idle_.empty()) {
      simulation = std::move(idle_.back());
      idle_.pop_back();
    }
  }
  if (simulation)
    simulation->reset();
  else
    simulation = std::make_unique<MujocoSimulation>(model_);
  return Lease(*this, std::move(simulation));
}

void SimulationPool::giveBack(std::unique_ptr<MujocoSimulation> simulation) {
  std::lock_guard lock(mutex_);
  idle_.push_back(std::move(simulation));
}

}  // namespace hormodular
