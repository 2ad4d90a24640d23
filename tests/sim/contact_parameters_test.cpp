// SPDX-License-Identifier: GPL-3.0-or-later
// The contact pairs we list take their parameters from the generated model, not from the geoms they
// join; they must be what MuJoCo's own sweep would give those geoms, on every ground.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <filesystem>

#include "hormodular/sim/mujoco_model.hpp"
#include "hormodular/sim/terrain.hpp"
#include "hormodular/topology/robot_description.hpp"

namespace hormodular {
namespace {

const std::filesystem::path kSource = HORMODULAR_SOURCE_DIR;

// The friction MuJoCo mixes for two geoms in contact: the higher priority's, else the larger.
double mixed(const mjModel* m, int g1, int g2, int k) {
  if (m->geom_priority[g1] != m->geom_priority[g2])
    return m->geom_friction[3 * (m->geom_priority[g1] > m->geom_priority[g2] ? g1 : g2) + k];
  return std::max(m->geom_friction[3 * g1 + k], m->geom_friction[3 * g2 + k]);
}

void expectPairsAsTheirGeoms(const std::string& terrain, double groundSliding) {
  SCOPED_TRACE(terrain);
  const RobotPtr robot = loadRobotFile(kSource / "robots/multidof-7-tripod.xml").robot;
  SimulationSettings settings;
  settings.terrain = parseTerrain(terrain);
  const auto model = MujocoModel::build(robot, settings);
  const mjModel* m = model->model();
  ASSERT_GT(m->npair, 0);
  int withGround = 0;
  for (int p = 0; p < m->npair; ++p) {
    const int g1 = m->pair_geom1[p], g2 = m->pair_geom2[p];
    const mjtNum* friction = m->pair_friction + 5 * p;
    EXPECT_EQ(friction[0], mixed(m, g1, g2, 0)) << "pair " << p;  // sliding, both tangent directions
    EXPECT_EQ(friction[1], mixed(m, g1, g2, 0)) << "pair " << p;
    EXPECT_EQ(friction[2], mixed(m, g1, g2, 1)) << "pair " << p;  // torsional
    EXPECT_EQ(friction[3], mixed(m, g1, g2, 2)) << "pair " << p;  // rolling, both axes
    EXPECT_EQ(friction[4], mixed(m, g1, g2, 2)) << "pair " << p;
    for (int k = 0; k < mjNREF; ++k) {
      EXPECT_EQ(m->pair_solref[mjNREF * p + k], m->geom_solref[mjNREF * g1 + k]) << "pair " << p;
      EXPECT_EQ(m->pair_solref[mjNREF * p + k], m->geom_solref[mjNREF * g2 + k]) << "pair " << p;
    }
    if (m->geom_bodyid[g1] == 0 || m->geom_bodyid[g2] == 0) {
      ++withGround;
      EXPECT_EQ(friction[0], groundSliding) << "pair " << p;
    }
  }
  EXPECT_GT(withGround, 0);
}

TEST(ContactParameters, ListedPairsAreWhatTheirGeomsWouldMakeOnEveryGround) {
  const double robotSliding = SimulationSettings{}.friction;
  expectPairsAsTheirGeoms("flat", robotSliding);
  expectPairsAsTheirGeoms("flat,friction=0.6", 0.6);
  expectPairsAsTheirGeoms("slope:5,friction=0.3", 0.3);
  expectPairsAsTheirGeoms("rough:0.01:0.25:7,friction=1.5", 1.5);
}

}  // namespace
}  // namespace hormodular
