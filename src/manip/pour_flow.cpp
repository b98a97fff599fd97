// The liquid of a pour: a tilted cylinder's volume below its free surface, Torricelli outflow
// through the mouth, and the level-camera Kalman filter that decides when to tilt back.
#include <mobimo/manip/pour_flow.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace mobimo::manip {
namespace {

constexpr double kPi = std::numbers::pi;

// Area of the disk of radius r where the coordinate across it is below d.
double diskBelow(double r, double d) {
  if (d <= -r) return 0.0;
  if (d >= r) return kPi * r * r;
  return d * std::sqrt(r * r - d * d) + r * r * std::asin(d / r) + 0.5 * kPi * r * r;
}

// Primitive of diskBelow in d, zero at d = -r.
double diskBelowIntegral(double r, double d) {
  const auto g = [r](double x) {
    const double w = std::sqrt(std::max(0.0, r * r - x * x));
    return -w * w * w / 3.0 + r * r * (x * std::asin(x / r) + w) + 0.5 * kPi * r * r * x;
  };
  if (d <= -r) return 0.0;
  if (d >= r) return kPi * r * r * r + kPi * r * r * (d - r);
  return g(d) - g(-r);
}

// splitmix64: small, seedable, the same on every platform
std::uint64_t nextRandom(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double uniform01(std::uint64_t& state) {
  return static_cast<double>(nextRandom(state) >> 11) * 0x1.0p-53;
}

double uprightLevel(const CylinderVessel& v, double volume) {
  return volume / (kPi * v.radius * v.radius);
}

}  // namespace

double CylinderVessel::capacity() const {
  return kPi * radius * radius * height;
}

double liquidVolumeBelow(const CylinderVessel& v, double tilt, double surface) {
  const double r = v.radius, h = v.height;
  const double c = std::cos(tilt), s = std::sin(tilt);
  if (std::abs(s) < 1e-9)  // upright or upside down
    return c > 0 ? kPi * r * r * std::clamp(surface, 0.0, h)
                 : kPi * r * r * std::clamp(h + surface, 0.0, h);
  if (std::abs(c) < 1e-9) return h * diskBelow(r, surface / s);  // lying
  // d(x) = (surface - x c) / s along the axis x: V = (s / c) (F(d(0)) - F(d(h)))
  const double v0 = diskBelowIntegral(r, surface / s);
  const double v1 = diskBelowIntegral(r, (surface - h * c) / s);
  return std::clamp(s / c * (v0 - v1), 0.0, v.capacity());
}

double liquidSurface(const CylinderVessel& v, double tilt, double volume) {
  const double c = std::cos(tilt), s = std::abs(std::sin(tilt));
  double lo = std::min(0.0, v.height * c) - v.radius * s;
  double hi = std::max(0.0, v.height * c) + v.radius * s;
  if (volume <= 0.0) return lo;
  if (volume >= v.capacity()) return hi;
  while (hi - lo > 1e-7) {
    const double mid = 0.5 * (lo + hi);
    (liquidVolumeBelow(v, tilt, mid) < volume ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double outflowRate(const CylinderVessel& v, double tilt, double volume,
                   const PourFlowParams& params, double discharge) {
  if (volume <= 0.0) return 0.0;
  const double head = liquidSurface(v, tilt, volume) - v.height * std::cos(tilt);
  if (head <= 0.0) return 0.0;
  return discharge * kPi * params.mouth_radius_m * params.mouth_radius_m *
         std::sqrt(2.0 * params.gravity * head);
}

double tiltForHead(const CylinderVessel& v, double volume, double head) {
  const auto head_at = [&](double tilt) {
    return liquidSurface(v, tilt, volume) - v.height * std::cos(tilt);
  };
  if (head_at(kPi) < head) return kPi;
  double lo = 0.0, hi = kPi;  // the head grows with the tilt (the mouth sinks faster)
  while (hi - lo > 1e-6) {
    const double mid = 0.5 * (lo + hi);
    (head_at(mid) < head ? lo : hi) = mid;
  }
  return hi;
}

PourStream::PourStream(const CylinderVessel& source, double source_volume,
                       const CylinderVessel& target, double target_volume,
                       const PourFlowParams& params, std::uint64_t seed)
    : source_(source),
      target_(target),
      params_(params),
      source_volume_(source_volume),
      target_volume_(target_volume),
      model_source_volume_(source_volume),
      estimate_(uprightLevel(target, target_volume)),
      rng_state_(seed) {
  // the factor's prior: uniform within the stated spread
  p11_ = params.discharge_spread * params.discharge_spread / 3.0 + 1e-6;
  if (source.radius <= 0 || source.height <= 0 || target.radius <= 0 || target.height <= 0)
    throw std::invalid_argument("PourStream: vessels need a positive radius and height");
  true_discharge_ =
      params.discharge * (1.0 + params.discharge_spread * (2 * uniform01(rng_state_) - 1));
  occluded_ = uniform01(rng_state_) < params.occlusion_rate;
}

double PourStream::gaussian() {
  const double u1 = std::max(uniform01(rng_state_), 1e-300), u2 = uniform01(rng_state_);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void PourStream::step(double tilt, double dt) {
  if (dt <= 0.0) return;
  const double area = kPi * target_.radius * target_.radius;
  // the world: the true stream
  const double poured = std::min(
      source_volume_, outflowRate(source_, tilt, source_volume_, params_, true_discharge_) * dt);
  source_volume_ -= poured;
  target_volume_ += poured;
  if (target_volume_ > target_.capacity()) {
    spilled_ += target_volume_ - target_.capacity();
    target_volume_ = target_.capacity();
  }
  // the controller: predict with the nominal model
  const double predicted =
      std::min(model_source_volume_,
               outflowRate(source_, tilt, model_source_volume_, params_, params_.discharge) * dt);
  model_source_volume_ -= predicted;
  // Kalman filter over (level, stream factor): the level grows by factor x the model's
  // increment; the factor (the unknown discharge coefficient over the nominal one) is learnt
  // from the camera
  const double d = predicted / area;
  estimate_ += factor_ * d;
  const double q_level = 0.05 * d * 0.05 * d + 1e-12;  // turbulence
  p00_ += 2.0 * d * p01_ + d * d * p11_ + q_level;
  p01_ += d * p11_;
  p11_ += 1e-8;
  since_reading_ += dt;
  if (since_reading_ + 1e-12 >= 1.0 / params_.level_rate_hz) {
    since_reading_ = 0.0;
    const double sigma = params_.level_noise_m * (occluded_ ? params_.occluded_noise_factor : 1.0);
    const double reading = trueLevel() + sigma * gaussian();
    const double assumed = params_.level_noise_m * params_.level_noise_m;  // occlusion unknown
    const double innovation = reading - estimate_;
    const double s = p00_ + assumed;
    const double k0 = p00_ / s, k1 = p01_ / s;
    estimate_ += k0 * innovation;
    factor_ += k1 * innovation;
    p11_ -= k1 * p01_;
    p01_ *= 1.0 - k0;
    p00_ *= 1.0 - k0;
  }
}

double PourStream::predictedFinalLevel(double tilt, double angular_speed,
                                       double angular_acceleration) const {
  const double area = kPi * target_.radius * target_.radius;
  const double dt = 0.01;
  double level = estimate_, volume = model_source_volume_, speed = 0.0;
  for (double a = tilt; a > 0.0 && angular_speed > 0.0; a -= speed * dt) {
    speed = std::min(angular_speed, speed + angular_acceleration * dt);  // from rest
    const double q = factor_ * outflowRate(source_, a, volume, params_, params_.discharge);
    if (q <= 0.0) break;  // the tilt only falls from here: the stream has ended
    volume -= q * dt;
    level += q * dt / area;
  }
  return std::min(level, target_.height);
}

double PourStream::trueLevel() const {
  return uprightLevel(target_, target_volume_);
}

double PourStream::estimatedLevel() const {
  return estimate_;
}

}  // namespace mobimo::manip
