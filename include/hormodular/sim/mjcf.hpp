// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once

#include <string>
#include <vector>

#include "hormodular/sim/settings.hpp"
#include "hormodular/topology/robot_description.hpp"
#include "hormodular/topology/wiring.hpp"  // kinematicRoot

namespace hormodular {

// How many contacts and constraint rows MuJoCo's buffers hold (MJCF <size nconmax njmax>).
struct ContactCapacity {
  int contacts = 0;
  int rows = 0;
  bool operator==(const ContactCapacity&) const = default;
};

// Room for `contacts` contacts of 4 rows each (pyramidal friction cone) plus every joint at its limit.
ContactCapacity contactCapacityFor(int contacts, const RobotDescription& robot);

// A first guess sized from the robot: a quarter of the box corners on the floor and some room for
// boxes touching each other. The simulation grows it when a step needs more (never an error).
ContactCapacity initialContactCapacity(const RobotDescription& robot);

// Room for a model written for the user's own MuJoCo (export-mjcf, Python's Robot.to_mjcf), which
// cannot grow its buffers as the simulation does: every box flat on the ground (4 contacts each)
// and the first guess's 32 more. MuJoCo 2.2.2 drops the contacts beyond nconmax (and warns);
// MuJoCo 3 and later size their buffers themselves.
ContactCapacity writtenModelContactCapacity(const RobotDescription& robot);

// The generated model: one MJCF file, plus parts it includes when the kinematic tree nests deeper
// than one XML file may (MuJoCo's XML reader refuses elements nested more than 100 deep).
struct Mjcf {
  struct Part {
    std::string fileName;  // as the main file's <include> names it
    std::string text;
  };
  std::string main;
  std::vector<Part> parts;
  std::vector<Part> assets;  // binary files the model reads (the module meshes), held in memory
};

// Visual meshes of the module's two halves (binary STL, module frame, metres), drawn instead of the
// boxes. They never touch anything and weigh nothing: the physics stays the boxes', bit for bit.
struct ModuleMeshes {
  std::string bodyStl, headStl;
};

// A connection a scenario unbolts or bolts while the robot runs. Such runs build it as a weld
// constraint between the two halves that carry the connectors (active from the start when it is
// bolted at the start), and cut the kinematic tree there: every part is a free body of its own,
// held on by its welds until the simulation switches one off. Runs without scenarios have none.
struct SwitchableBolt {
  int module = 0;
  Connector connector = Connector::Front;
  int other = 0;
  Connector otherConnector = Connector::Front;
  int rotation = 0;  // the mating rotation seen from `module`
  bool boltedAtStart = true;
  bool operator==(const SwitchableBolt&) const = default;
};

// The MuJoCo model of the whole robot, generated from its description: two boxes per module on a
// ±90° hinge about X, modules placed by mating connector faces, resting on a floor. Module 0 keeps
// its place (centre and trajectory do not depend on how the tree is rooted); the kinematic tree is
// rooted at the robot's centre module (the one with the fewest hops to the farthest module; the
// lowest index among equals), so it stays shallow. Parts are named `partPrefix`-part<N>.xml.
// Throws Error when the placed modules' orientations disagree with the robot file.
// With `bolts`, each bolt k is the weld "bolt<k>" and each part cut off the kinematic tree hangs
// from a free joint "free<module>" (the module at the far side of its first bolt).
Mjcf generateMjcf(const RobotDescription& robot, const SimulationSettings& settings, const ContactCapacity& capacity,
                  const std::string& partPrefix = "hormodular-robot", const ModuleMeshes* meshes = nullptr,
                  const std::vector<SwitchableBolt>& bolts = {});
Mjcf generateMjcf(const RobotDescription& robot, const SimulationSettings& settings);

// The most modules a model may have (docs/simulation.md "Robots of any size"), measured on MuJoCo 2.2.2; the one place.
//  - Its mjData keeps the constraint rows against each other in one buffer sized by an int
//    (12·rows² + 24·rows·dofs bytes under 2^31: about 13000 rows). A contact takes 4 rows and the
//    capacity grows with the contacts the robot makes: a 1500-module robot failed before its first
//    step ("could not create mjData"), a 500-module snake that curled up after 2 s. 250 modules
//    leave room for 13 contacts a module (two boxes flat on the floor make 8).
//  - Its XML reader recurses once per nested body, two per module: a 4200-module snake (2100
//    connections from its centre) crashed it with SIGSEGV on an 8 MiB stack; 250 modules nest at
//    most 250 bodies deep, about 0.5 MiB.
inline constexpr int kMaxSimulatedModules = 250;
// Throws Error naming the robot file when the robot has more modules: checked before any model is
// generated (generateMjcf: simulate, export-mjcf, render, view, evolve, Python) and by generate-robot.
void checkModelLimits(const RobotDescription& robot);
// The most constraint rows MuJoCo 2.2.2's mjData holds for a model of `dofs` degrees of freedom.
int maxConstraintRows(int dofs);

// Up to this many modules, ContactPairs::Auto lists the pairs of boxes in the model instead of
// letting MuJoCo sweep for them (measured: bench/physics_bench.cpp).
inline constexpr int kListedPairsMaxModules = 24;

// MJCF names, shared by the generator and the backend.
std::string moduleBodyName(int module);  // the body half
std::string moduleHeadName(int module);  // the head half
std::string jointName(int module);
std::string meshGeomName(const std::string& halfGeomName);  // the visual mesh of a half: "<half>_mesh"
std::string boltName(size_t bolt);
std::string freeJointName(int module);  // a part's own free joint
// The name of the half that carries connector `c`.
std::string halfName(int module, Connector c);

}  // namespace hormodular
