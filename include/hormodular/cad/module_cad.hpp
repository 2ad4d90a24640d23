// SPDX-License-Identifier: GPL-3.0-or-later
// The printable REPY-2.1 module, derived from a servo and a square board by the module rules of
// the thesis (chapter 4), written as OpenSCAD source.
//
// Module frame (assembly, hinge at 0): the long axis is +z, the lower part's base plate outer face
// at z = 0, the upper part's at z = assembledHeight; the hinge (servo output axis) is along +x at
// height hingeHeight; the servo's output points to +x (the "front" ear), its fake axis to -x.
#pragma once

#include <string>
#include <vector>

#include "hormodular/cad/hardware.hpp"
#include "hormodular/cad/mesh.hpp"

namespace hormodular::cad {

struct Interval {
  double from = 0, to = 0;
};

struct ModuleGeometry {
  Servo servo;
  Board board;
  std::string hornName;
  Horn horn;

  double scaleX = 0, scaleY = 0, scaleZ = 0;  // servo relative to the S3003
  double side = 0;                            // square cross-section
  double plateThickness = 0, plateCornerRadius = 1.5;
  double hingeHeight = 0;  // from the lower plate's outer face
  double assembledHeight = 0;
  double partHeight = 0;  // each printed part, plate on the bed
  double earRadius = 0;   // rounded end of every ear, about the hinge

  // Along x (the hinge axis).
  Interval upperFrontEar, upperBackEar, lowerFrontEar, lowerBackEar;
  double servoBottomX = 0;  // the servo's bottom face (its top faces +x)
  Interval servoBodyZ;      // body along the long axis

  // Tolerances (mm).
  double bodyToleranceX = 0.5, bodyToleranceY = 1.0, earClearance = 0.5, fakeAxisTolerance = 0.5;

  // Connector pattern: the board's 4 drills, on both base plates and (when they fit) both side
  // faces.
  double drillDiameter = 0, drillSpacingX = 0, drillSpacingY = 0;
  double nutPocketRadius = 3.3, nutPocketDepth = 8;
  bool sideConnectors = false;
  double sideConnectorCentreZ = 0;  // in the module frame

  double hornSeatDepth = 0;
  double fakeAxisRadius = 0;
};

// Throws Error when the servo does not fit the board or the horn is unknown.
ModuleGeometry deriveModule(const Servo& servo, const Board& board, const std::string& horn);

enum class Part { Lower, Upper, Assembly };
std::string partName(Part part);

// Stand-alone OpenSCAD source. Lower and Upper are laid flat for printing (plate on z = 0); the
// assembly is in the module frame, with the servo and horn when withServo.
std::string moduleScad(const ModuleGeometry& module, Part part, bool withServo);

// Where the connector holes are meant to be, in the frame of the part's source (print layout for
// Lower and Upper): on each connector face ("front", "back", "left", "right") the hole centres at
// mid-depth of the drilled wall, and the drill axis (a unit vector along x or z).
struct ConnectorHole {
  std::string face;
  Vec3 centre;
  Vec3 axis;
};
std::vector<ConnectorHole> connectorHoles(const ModuleGeometry& module, Part part);

}  // namespace hormodular::cad
