#pragma once
// The one FK step shared by tree and chain kinematics, written out in scalars. Two facts make it
// fast: nearly every fixed rotation of a real robot (after aligning joint axes with z) is a
// signed permutation, applied by moving columns; and sin/cos come from one polynomial
// evaluation (libm's sincos costs as much as the rest of the step).
#include <mobimo/core/model.hpp>

#include <array>
#include <cmath>
#include <cstdint>

namespace mobimo::core::detail {

/// sin and cos of x, |error| < 4e-16 for |x| < 1e5 (libm beyond that).
inline void fastSinCos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kPiOver2Hi = 1.5707963267948966;  // Cody-Waite split of pi/2
  constexpr double kPiOver2Lo = 6.123233995736766e-17;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double k = (x * kTwoOverPi + kRound) - kRound;
  const double r = (x - k * kPiOver2Hi) - k * kPiOver2Lo;  // |r| <= pi/4
  const double r2 = r * r;
  // Taylor series, truncation error < 5e-17 on [-pi/4, pi/4]
  const double sr =
      r +
      r * r2 *
          (-1.0 / 6 +
           r2 * (1.0 / 120 +
                 r2 * (-1.0 / 5040 +
                       r2 * (1.0 / 362880 + r2 * (-1.0 / 39916800 +
                                                  r2 * (1.0 / 6227020800 +
                                                        r2 * (-1.0 / 1307674368000.0 +
                                                              r2 * (1.0 / 355687428096000.0))))))));
  const double cr =
      1.0 +
      r2 * (-0.5 +
            r2 * (1.0 / 24 +
                  r2 * (-1.0 / 720 +
                        r2 * (1.0 / 40320 + r2 * (-1.0 / 3628800 +
                                                  r2 * (1.0 / 479001600 +
                                                        r2 * (-1.0 / 87178291200.0 +
                                                              r2 * (1.0 / 20922789888000.0))))))));
  switch (static_cast<int64_t>(k) & 3) {
    case 0:
      s = sr;
      c = cr;
      break;
    case 1:
      s = cr;
      c = -sr;
      break;
    case 2:
      s = -sr;
      c = -cr;
      break;
    default:
      s = -cr;
      c = sr;
      break;
  }
}

/// out = parent * fixed * Rz(value) (revolute) or parent * fixed * Tz(value) (prismatic).
/// `out` must not alias `parent`.
inline void composeJointMotion(const Transform& parent, const Transform& fixed,
                               const RotationShortcut& kind, JointType type, double value,
                               Transform& out) {
  const double* a = parent.rotation.data();  // column-major: a[row + 3 * col]
  double* r = out.rotation.data();
  if (kind.is_permutation) {
    for (int col = 0; col < 3; ++col) {
      const double sg = kind.sign[static_cast<size_t>(col)];
      const double* src = a + 3 * kind.perm[static_cast<size_t>(col)];
      r[3 * col] = sg * src[0];
      r[3 * col + 1] = sg * src[1];
      r[3 * col + 2] = sg * src[2];
    }
  } else {
    const double* b = fixed.rotation.data();
    for (int col = 0; col < 3; ++col) {
      const double b0 = b[3 * col], b1 = b[3 * col + 1], b2 = b[3 * col + 2];
      r[3 * col] = a[0] * b0 + a[3] * b1 + a[6] * b2;
      r[3 * col + 1] = a[1] * b0 + a[4] * b1 + a[7] * b2;
      r[3 * col + 2] = a[2] * b0 + a[5] * b1 + a[8] * b2;
    }
  }
  const double* t = fixed.translation.data();
  const double* p = parent.translation.data();
  double* o = out.translation.data();
  o[0] = a[0] * t[0] + a[3] * t[1] + a[6] * t[2] + p[0];
  o[1] = a[1] * t[0] + a[4] * t[1] + a[7] * t[2] + p[1];
  o[2] = a[2] * t[0] + a[5] * t[1] + a[8] * t[2] + p[2];
  if (type == JointType::Revolute) {
    double s = 0.0, c = 1.0;
    fastSinCos(value, s, c);
    for (int row = 0; row < 3; ++row) {
      const double x = r[row], y = r[row + 3];
      r[row] = c * x + s * y;
      r[row + 3] = c * y - s * x;
    }
  } else {
    o[0] += value * r[6];
    o[1] += value * r[7];
    o[2] += value * r[8];
  }
}

}  // namespace mobimo::core::detail
