// SPDX-License-Identifier: GPL-3.0-or-later
// Robots built without orientations (the random trees) are placed by the simulation exactly where
// the robot description put them, and the generator's no-overlap rule holds in MuJoCo's geometry.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "hormodular/cad/module_catalogue.hpp"
#include "hormodular/sim/mjcf.hpp"
#include "hormodular/sim/mujoco_backend.hpp"
#include "hormodular/topology/random_robot.hpp"
#include "sim/mujoco_internal.hpp"

namespace hormodular {
namespace {

TEST(RandomTreeInSimulation, ModulesSitWhereTheirDerivedOrientationsSayAndDoNotOverlap) {
  installMujocoHandlers();
  for (std::uint64_t seed = 0; seed < 8; ++seed) {
    const RobotPtr robot = randomTree(20, seed, cad::defaultModule());
    // generateMjcf places every module through its parent connection and throws when that gives
    // another orientation than the description's.
    mjModel* m = compileMjcf(generateMjcf(*robot, {}), robot->name());
    mjData* d = mj_makeData(m);
    mj_forward(m, d);
    for (const auto& module : robot->modules()) {
      const int body = mj_name2id(m, mjOBJ_BODY, moduleBodyName(module.index).c_str());
      ASSERT_GE(body, 0);
      const Rotation expected = module.orientation.rotation();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(d->xmat[9 * body + 3 * i + j], expected.m[i][j], 1e-9) << robot->name() << " " << module.index;
    }
    for (int k = 0; k < d->ncon; ++k)
      EXPECT_GT(d->contact[k].dist, -1e-6)
          << robot->name() << ": geoms " << d->contact[k].geom1 << " and " << d->contact[k].geom2 << " overlap at rest";
    mj_deleteData(d);
    mj_deleteModel(m);
  }
}

}  // namespace
}  // namespace hormodular
