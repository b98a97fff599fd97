#pragma once
// Checks of URDF text made before any parser sees it (issue 13: 10^5 nested elements overflowed
// urdfdom's recursive parser, -1e309 in a radius became -inf).
//
// buildModelFromUrdfString and collision::readUrdfCollisionGeometryFromString call it first;
// call it yourself before handing URDF text of unknown origin to urdfdom or KDL.
//
//   core::checkUrdfText(xml, "robot.urdf");  // throws core::ModelError "robot.urdf:12: ..."
#include <mobimo/core/model.hpp>

#include <string>

namespace mobimo::core {

/// Deepest element nesting a URDF may have (a real one nests 5 deep: robot, link, collision,
/// geometry, mesh); deeper input is refused before a recursive parser sees it.
inline constexpr int kMaxUrdfElementDepth = 64;
/// Most joints between the root link and any link (a humanoid has about 10).
inline constexpr int kMaxUrdfChainDepth = 1000;

/// Checks URDF text: well-formed XML with a <robot> element, nesting within kMaxUrdfElementDepth,
/// chains within kMaxUrdfChainDepth joints, every numeric attribute (origins, axes, limits,
/// inertia, geometry sizes, mesh scales, mimic factors, dynamics) a finite number, sizes and
/// masses not negative. Throws ModelError "source:line: cause".
void checkUrdfText(const std::string& xml, const std::string& source);

}  // namespace mobimo::core
