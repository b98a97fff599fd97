#pragma once
// Which joints of an arbitrary BVH skeleton are the pelvis, head, shoulders, wrists, hips and
// ankles: by the naming conventions of the common sources (config/mocap/*.yaml, compiled in),
// else by the structure of the rest skeleton (the chains from the root to each end).
//
// Names: a convention matches when every joint it names (and every joint it `require`s) exists.
// A prefix shared by every joint and ending in ':', '_' or '-' ("mixamorig:", "Skeleton_") is
// stripped first; a convention with a `namespace` (Mixamo) matches only behind such a prefix
// that starts with it. Conventions are tried by their `order`, then by file name.
//
// Structure (the fallback): in the rest pose (metres, mobimo's Z-up world, left = +Y) the feet
// are the lowest end of each side below the pelvis, the pelvis is the deepest joint both leg
// chains share, a hip is the first joint of its leg chain that lies aside of the pelvis, an ankle
// the first joint of the chain within 12% of the height above the floor; the hands are the
// deepest joint shared by the ends of each side (fingers) or the joint carrying a single end
// site; a shoulder is the first joint aside of the chest (the joint both arms share), the head
// the deepest joint of the chain to the highest end below 95% of the height. Sides are swapped when
// the toes point backwards (a character facing -Z in BVH).
#include <mobimo/imitation/mocap_frame.hpp>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace mobimo::imitation {

struct BvhMapping;

/// The rest skeleton a detection works on (BVH joints and End Sites, in file order).
struct RestSkeleton {
  std::vector<std::string> names;
  std::vector<int> parents;                ///< -1 for a root
  std::vector<bool> end_sites;             ///< End Site pseudo-joints ("<parent>_End")
  std::vector<Eigen::Vector3d> positions;  ///< [m] rest pose, Z up, left +Y, forward +X
};

/// One convention that did not match and the names it missed.
struct ConventionAttempt {
  std::string convention;
  std::vector<std::string> missing;
};

/// The result of detectSkeleton(): a convention name ("cmu", "mixamo", ..., or "structure"), the
/// joint index of each BodyPart, and what was tried.
struct SkeletonDetection {
  std::string convention;                        ///< "" when refused
  std::string stripped_prefix;                   ///< the shared prefix removed before matching
  std::array<int, kBodyPartCount> body_parts{};  ///< joint index per BodyPart (-1: none)
  std::vector<ConventionAttempt> tried;          ///< conventions that did not match, in order
  std::string structure_failure;                 ///< why the structural fallback failed

  bool detected() const { return !convention.empty(); }
  /// One line: the conventions tried with the names each missed, and the structural reason.
  std::string refusal() const;
};

/// Detects the body parts of `skeleton` by `conventions` (tried in the given order), else by
/// structure. Never throws for an unknown skeleton: a refusal is a SkeletonDetection without a
/// convention.
SkeletonDetection detectSkeleton(const RestSkeleton& skeleton,
                                 const std::vector<BvhMapping>& conventions);

/// The structural fallback alone (convention "structure"); `structure_failure` says why not.
SkeletonDetection detectSkeletonByStructure(const RestSkeleton& skeleton);

}  // namespace mobimo::imitation
