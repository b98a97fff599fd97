#pragma once
// The collision geometry of a robot read from the <collision> elements of a URDF: one or more
// shapes per link, each with its origin in the link frame.
#include <mobimo/collision/shapes.hpp>

#include <string>
#include <vector>

namespace mobimo::collision {

/// Collision shapes of one link; each pose is the URDF <origin> in the link frame.
struct LinkGeometry {
  std::string link;
  std::vector<PlacedShape> shapes;
};

/// Read the collision shapes of every link of a URDF file (links without <collision> are left
/// out), in URDF link order. Mesh file names are resolved with resolveMeshPath against the URDF's
/// folder. Throws core::ModelError when the file cannot be parsed and GeometryError (naming the
/// link and the mesh) when a mesh file cannot be found.
std::vector<LinkGeometry> readUrdfCollisionGeometry(const std::string& urdf_path);

/// Same for URDF text; relative mesh paths are resolved against `base_dir`; `source` names the
/// text in error messages.
std::vector<LinkGeometry> readUrdfCollisionGeometryFromString(
    const std::string& xml, const std::string& base_dir = ".",
    const std::string& source = "<string>");

/// Resolve a URDF mesh file name: `file://` prefixes are dropped; relative paths are taken
/// against `base_dir`; `package://pkg/rest` is looked up as `pkg/rest` and `rest` in `base_dir` and
/// its parent folders. Returns the first existing path; throws GeometryError naming `uri` when
/// none exists.
std::string resolveMeshPath(const std::string& uri, const std::string& base_dir);

}  // namespace mobimo::collision
