#pragma once
// Stage 6 of the imitation pipeline: verification and hold. Every configuration the pipeline
// emits is checked for static stability independently of the stabilization's bookkeeping (only
// FK, the CoM and the SRDF sole rectangles); a failing frame is stabilized again from the last
// stable legs (the pipeline does that, it needs IK and stabilization) and, if it still fails,
// replaced by the last stable configuration.
#include <mobimo/core/data.hpp>
#include <mobimo/core/model.hpp>
#include <mobimo/core/stability.hpp>
#include <mobimo/imitation/posture.hpp>

#include <array>

namespace mobimo::imitation {

struct VerificationParams {
  double stability_margin = 0.01;           ///< [m] CoM projection inside the polygon by this
  double contact_height_tolerance = 0.003;  ///< [m] support soles within this of one plane
  double contact_tilt_tolerance = 0.07;     ///< [rad] support soles parallel within this
  bool hold_unstable = true;  ///< emit the last stable configuration for a failing frame
  /// Improvement (false = faithful): a frame failing the check is stabilized again from the legs
  /// of the last stable frame (leg targets half way, then the feet kept; arms of this frame)
  /// before it is held.
  bool retry_unstable = true;
};

/// Result of the independent static-stability check of one configuration.
struct SupportStability {
  bool stable = false;       ///< contacts consistent and CoM at least `margin` inside
  bool contacts_ok = false;  ///< support soles coplanar and parallel, swing sole above ground
  double margin_m = 0.0;     ///< signed distance of the CoM projection to the polygon [m]
};

/// Static stability of the configuration in `data` (after forwardKinematics) standing on the
/// soles of `support` (left and right sole of `soles`): ground normal = mean sole normal, the CoM
/// projected along it must lie `params.stability_margin` inside the convex hull of the support
/// sole rectangles; support soles must be coplanar and parallel within the contact tolerances
/// and in single support the swing sole must not be below the ground. Independent of the
/// stabilization's own bookkeeping (only FK, CoM and the sole rectangles).
SupportStability checkSupportStability(const core::Model& model, const core::Data& data,
                                       const std::array<core::Sole, 2>& soles, SupportMode support,
                                       const VerificationParams& params = {});

/// The last configuration that passed the check, with its support mode and offset: what a
/// failing frame emits instead (hold_unstable).
struct StablePose {
  Eigen::VectorXd q;  ///< dim model.nq
  SupportMode support = SupportMode::Double;
  double offset = 0.5;
  void set(const Eigen::VectorXd& configuration, SupportMode mode, double robot_offset) {
    q = configuration;  // same size: no allocation
    support = mode;
    offset = robot_offset;
  }
};

}  // namespace mobimo::imitation
