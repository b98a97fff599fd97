#pragma once
// How much a tilted bottle pours (issue 15: the fill level of `pour` on the robot skills).
//
// The vessels are the world's cylinders (radius R, height H). A bottle tilted by `tilt` (the
// angle of its axis from upright) holds its liquid below a horizontal free surface; the volume
// below a surface at height Z (above the centre of the bottom disk) is, with u the coordinate
// across the axis towards the top of a cross-section,
//   V(Z) = integral over s in [0, H] of A((Z - s cos tilt) / sin tilt) ds,
//   A(d) = area of the disk of radius R where u < d = d sqrt(R^2 - d^2) + R^2 asin(d/R) + pi R^2/2
// in closed form (the primitive of A). The mouth is a circular orifice of radius r at the centre
// of the top disk, at height H cos tilt; liquid leaves it by Torricelli's law,
//   Q = C_d pi r^2 sqrt(2 g h),   h = Z(V, tilt) - H cos tilt  (> 0, else no flow),
// with the discharge coefficient C_d (the neck, the air that must enter). The target cup stands
// upright: its level is its volume over pi R_cup^2, up to its brim.
#include <cstdint>

namespace mobimo::manip {

/// An upright-axis cylindrical vessel (the world objects' cylinder geometry).
struct CylinderVessel {
  double radius = 0.04;  ///< [m]
  double height = 0.28;  ///< [m]
  double capacity() const;
};

/// Liquid volume [m^3] below a horizontal surface `surface` [m] above the centre of the bottom
/// disk of `vessel` tilted by `tilt` [rad] (0 upright, pi/2 lying, pi upside down).
double liquidVolumeBelow(const CylinderVessel& vessel, double tilt, double surface);
/// The surface height [m] of `volume` [m^3] in the tilted vessel (bisection to 1e-7 m; clamped to
/// the vessel's lowest and highest point).
double liquidSurface(const CylinderVessel& vessel, double tilt, double volume);

struct PourFlowParams {
  double mouth_radius_m = 0.01;  ///< the bottle's neck
  double discharge = 0.6;        ///< C_d the controller assumes (a sharp orifice's 0.6)
  /// The true C_d of one pour is drawn uniformly within discharge * (1 +- spread): the neck's
  /// glugging, the liquid, the wetting differ from pour to pour and the controller does not know.
  double discharge_spread = 0.2;
  double gravity = 9.81;
  /// Head [m] of liquid over the mouth at the pour tilt (chosen for the bottle's content before
  /// pouring): a slow, steady stream. 0.02 m gives about 0.1 l/s from a 1 cm neck.
  double pour_head_m = 0.02;
  double target_level_m = 0.08;  ///< desired level in the target above its bottom
  /// The level camera (the seed's RGBD camera looking down onto the table, Section 6.6.3):
  /// rate, noise (1 sigma), and how often and how much worse when the bottle occludes it.
  double level_rate_hz = 10.0;
  double level_noise_m = 0.004;
  double occlusion_rate = 0.2;
  double occluded_noise_factor = 4.0;
  double max_pour_s = 30.0;  ///< hold at most this long (an empty bottle stops the pour)
};

/// Outflow [m^3/s] of `volume` in `vessel` tilted by `tilt` through its mouth.
double outflowRate(const CylinderVessel& vessel, double tilt, double volume,
                   const PourFlowParams& params, double discharge);
/// The smallest tilt [rad] at which `volume` stands `head` [m] above the mouth (bisection);
/// pi when even upside down it does not.
double tiltForHead(const CylinderVessel& vessel, double volume, double head);

/// The pour's liquid bookkeeping along the executed tilt: the true stream (true C_d) into the
/// target, and the controller's level estimate: a Kalman filter over (level, stream factor)
/// that predicts with the nominal C_d times the factor and corrects both with the level camera
/// (the factor learns the unknown C_d / nominal).
class PourStream {
 public:
  PourStream(const CylinderVessel& source, double source_volume, const CylinderVessel& target,
             double target_volume, const PourFlowParams& params, std::uint64_t seed);
  /// Advance by `dt` [s] at tilt `tilt` [rad] of the source (true flow, prediction, and a camera
  /// reading when one is due).
  void step(double tilt, double dt);
  /// The target level the estimate will reach when the source is tilted back from `tilt`,
  /// from rest at `angular_acceleration` [rad/s^2] up to `angular_speed` [rad/s], now (the
  /// model's after-flow, scaled by the learnt stream factor, added).
  double predictedFinalLevel(double tilt, double angular_speed, double angular_acceleration) const;
  double trueLevel() const;                        ///< [m] in the target, up to its brim
  double estimatedLevel() const;                   ///< [m]
  double streamFactor() const { return factor_; }  ///< learnt true / nominal stream
  double sourceVolume() const { return source_volume_; }
  double targetVolume() const { return target_volume_; }
  double spilled() const { return spilled_; }  ///< [m^3] over the brim
  double trueDischarge() const { return true_discharge_; }
  bool occluded() const { return occluded_; }

 private:
  CylinderVessel source_, target_;
  PourFlowParams params_;
  double source_volume_, target_volume_, spilled_ = 0.0;
  double model_source_volume_;  ///< what the controller believes is left in the source
  double estimate_, factor_ = 1.0;
  double p00_ = 1e-6, p01_ = 0.0, p11_ = 0.0;  ///< covariance of (level, factor)
  double true_discharge_;
  bool occluded_;
  double since_reading_ = 0.0;
  std::uint64_t rng_state_;
  double gaussian();
};

}  // namespace mobimo::manip
