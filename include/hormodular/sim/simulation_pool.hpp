// SPDX-License-Identifier: GPL-3.0-or-later
// Simulations of one model kept for reuse: allocating MuJoCo's data for every short evaluation
// costs more than the evaluation. Owned by whoever evaluates (a gait problem and its copies, an
// `evaluateGenotypes` call), never global, so two users in one process never share one.
#pragma once

#include <memory>
#include <mutex>
#include <vector>

#include "hormodular/sim/mujoco_simulation.hpp"

namespace hormodular {

class SimulationPool {
 public:
  explicit SimulationPool(MujocoModelPtr model) : model_(std::move(model)) {}

  // A simulation at the model's initial state, for this holder alone until the lease ends.
  class Lease {
   public:
    Lease(SimulationPool& pool, std::unique_ptr<MujocoSimulation> simulation)
        : pool_(&pool), simulation_(std::move(simulation)) {}
    Lease(Lease&&) = default;
    ~Lease() {
      if (simulation_) pool_->giveBack(std::move(simulation_));
    }
    MujocoSimulation& operator*() const { return *simulation_; }
    MujocoSimulation* operator->() const { return simulation_.get(); }

   private:
    SimulationPool* pool_;
    std::unique_ptr<MujocoSimulation> simulation_;
  };

  Lease acquire();
  const MujocoModelPtr& model() const { return model_; }

 private:
  void giveBack(std::unique_ptr<MujocoSimulation> simulation);

  MujocoModelPtr model_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<MujocoSimulation>> idle_;
};

}  // namespace hormodular
