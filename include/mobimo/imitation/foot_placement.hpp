#pragma once
// Stage 5, second step: the feet placed for the CoM target of a Stabilizer (seed section 2.4.3).
// Double support: Eq. 2.12's retargeting of one foot towards the CoM (Fig. 2.6) or, with planted
// feet, both feet translated together (a pelvis shift); optionally levelled along the normal.
// Single support: the ground normal of Eq. 2.12 (or the pelvis shift), the swing foot kept above
// the ground and lowered flat on touch-down. Every foot pose by the 5-D foot IK (position and
// sole normal), `stabilization_passes` rounds since the CoM moves with the legs.
#include <mobimo/imitation/frame_result.hpp>
#include <mobimo/imitation/stabilizer.hpp>

namespace mobimo::imitation {

class FootPlacement {
 public:
  FootPlacement(const StabilizationParams& params, const StabilizerCoupling& coupling);

  /// Places the feet for `target` (offset in [0, 1]) in the support mode the stabilizer chose
  /// (state.robot_support), planted or leaning; updates the swing-foot part of `state`,
  /// state.robot_offset = target and result.robot_offset / robot_support / achieved_offset.
  /// Returns the foot IK iterations.
  int place(RobotLimbs& limbs, StabilizationState& state, const StabilizerInput& input,
            double target, bool planted, FrameResult& result) const;

  /// The 5-D foot task of one side (0 left, 1 right): sole centre at `centre` with the sole
  /// normal along `normal` (chain root frame); forward() after. Returns the iterations.
  int solveFoot(RobotLimbs& limbs, int side, const Eigen::Vector3d& centre,
                const Eigen::Vector3d& normal) const;

 private:
  StabilizationParams params_;
  StabilizerCoupling coupling_;
};

}  // namespace mobimo::imitation
