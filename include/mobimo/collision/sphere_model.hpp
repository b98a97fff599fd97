#pragma once
// SphereModel: a conservative sphere approximation of a robot's collision geometry, the input of
// the vectorised SphereChecker (sphere_checker.hpp).
//
//   auto model = collision::generateSphereModel(collision::readUrdfCollisionGeometry(urdf),
//                                               core::loadSemanticDescriptionFor(urdf));
//   collision::writeSphereModel(model, "models/omnirob.spheres.yaml");
//
// Conservative: every point of every collision shape of a link lies inside some sphere of that
// link, so "the spheres are free" implies "the shapes are free". Each shape is covered on its own:
//   sphere  -> itself;
//   cylinder, capsule -> spheres centred on the axis, each enclosing a slab of the solid;
//   box     -> a grid of cells, one sphere per cell through the cell's corners;
//   mesh    -> the box of its vertices (an enclosure of the solid the vertices span).
// `max_overshoot` (and `relative_overshoot` of the shape's size) trade count for tightness: no
// sphere reaches farther than about that beyond its shape (exactly that for cylinder sides; up to
// (sqrt(3) - 1) / 2 of a cell's side beyond a box face, the cell chosen so that this is <=
// max_overshoot). The allowed (never checked) link pairs are the SRDF's disable_collisions, stored
// with the spheres so the file is the whole input of a sphere check.
#include <mobimo/collision/urdf_geometry.hpp>
#include <mobimo/core/semantic.hpp>

#include <string>
#include <utility>
#include <vector>

namespace mobimo::collision {

struct SphereModelOptions {
  /// [m] how far a sphere may reach beyond its shape (see the header comment).
  double max_overshoot = 0.04;
  /// and at most this fraction of the shape's smallest half-extent (radius, half length, half
  /// side): thin links get tight spheres, so spheres of links that pass close to each other by
  /// design (a tibia above its ankle) do not overlap in every configuration.
  double relative_overshoot = 1.0;
  /// [m] added to every radius: covers rounding in the file and FCL's contact tolerance (1e-6).
  double padding = 1e-5;
};

/// One sphere in its link frame.
struct LinkSphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< [m], link frame
  double radius = 0.0;                               ///< [m]
};

/// The spheres of one link (or attached object), in its frame.
struct LinkSpheres {
  std::string link;
  std::vector<LinkSphere> spheres;
};

struct SphereModel {
  std::string robot;  ///< robot name (from the SRDF, may be empty)
  SphereModelOptions options;
  std::vector<LinkSpheres> links;  ///< URDF order, links with collision shapes only
  /// Link pairs never checked (SRDF disable_collisions), each as given there.
  std::vector<std::pair<std::string, std::string>> allowed_pairs;
  /// Link pairs the spheres cannot resolve: links that pass within millimetres of each other by
  /// design (the omniRob's lwr_link_5 and lwr_link_7 stay within 2.2 mm across J6), whose
  /// spheres overlap in most configurations where the shapes are apart. Sphere checks leave them
  /// out; callers check them exactly (FCL). Found by findExactPairs.
  std::vector<std::pair<std::string, std::string>> exact_pairs;

  std::size_t numSpheres() const;
};

/// Conservative spheres of one shape placed at `pose` (in the frame the spheres are given in).
/// Throws GeometryError on negative dimensions, an unreadable mesh or an OctoMap (not a robot
/// shape).
std::vector<LinkSphere> enclosingSpheres(const Shape& shape, const core::Transform& pose,
                                         const SphereModelOptions& options = {});

/// Spheres of every link of `links`, allowed pairs from `semantic`. Throws std::invalid_argument
/// on a non-positive max_overshoot or a negative padding.
SphereModel generateSphereModel(const std::vector<LinkGeometry>& links,
                                const core::SemanticDescription& semantic,
                                const SphereModelOptions& options = {});

/// The checked link pairs (different bodies, not allowed) whose spheres overlap in more than
/// half of the random configurations (`samples`, uniform in the joint limits, fixed seed) where
/// FCL finds the two links apart: the pairs a sphere check would call colliding nearly always.
std::vector<std::pair<std::string, std::string>> findExactPairs(const std::string& urdf_path,
                                                                const SphereModel& model,
                                                                int samples = 1000);

/// Same from a URDF file and the SRDF beside it, exact pairs included (findExactPairs).
SphereModel generateSphereModelForUrdf(const std::string& urdf_path,
                                       const SphereModelOptions& options = {});

/// The file beside the URDF: models/omnirob.urdf -> models/omnirob.spheres.yaml.
std::string sphereModelPathFor(const std::string& urdf_path);

/// The model as YAML text (fixed format, so regenerating gives the same bytes).
std::string sphereModelToYaml(const SphereModel& model);
/// Write sphereModelToYaml to `path`; throws GeometryError when the file cannot be written.
void writeSphereModel(const SphereModel& model, const std::string& path);
/// Read a sphere file. Throws GeometryError naming the file (and line) on bad input: missing
/// keys, non-finite or negative numbers.
SphereModel readSphereModel(const std::string& path);
/// Parse sphere YAML text; `source` names it in messages.
SphereModel parseSphereModel(const std::string& text, const std::string& source = "<string>");

/// The sphere file beside the URDF when it exists, else generated with default options.
SphereModel loadOrGenerateSphereModel(const std::string& urdf_path);

}  // namespace mobimo::collision
