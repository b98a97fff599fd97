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

/// sin and cos of x, |error| < 1e-15 for |x| < 1e5 (libm beyond that).
inline void fastSinCos(double x, double& s, double& c) {
  if (!(std::abs(x) < 1e5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  constexpr double kTwoOverPi = 0.63661977236758134308;
  // Cody-Waite split of pi/2 (fdlibm): the head has 33 significant bits, so k * head is exact
  constexpr double kPiOver2Hi = 1.57079632673412561417e+00;
  constexpr double kPiOver2Lo = 6.07710050650619224932e-11;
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
  // translation first: it reads only the parent
  const double* t = fixed.translation.data();
  const double* p = parent.translation.data();
  double o0 = a[0] * t[0] + a[3] * t[1] + a[6] * t[2] + p[0];
  double o1 = a[1] * t[0] + a[4] * t[1] + a[7] * t[2] + p[1];
  double o2 = a[2] * t[0] + a[5] * t[1] + a[8] * t[2] + p[2];
  // columns x, y, z of parent * fixed
  double x0, x1, x2, y0, y1, y2, z0, z1, z2;
  if (kind.is_permutation) {
    const double* cx = a + 3 * kind.perm[0];
    const double* cy = a + 3 * kind.perm[1];
    const double* cz = a + 3 * kind.perm[2];
    const double sx = kind.sign[0], sy = kind.sign[1], sz = kind.sign[2];
    x0 = sx * cx[0], x1 = sx * cx[1], x2 = sx * cx[2];
    y0 = sy * cy[0], y1 = sy * cy[1], y2 = sy * cy[2];
    z0 = sz * cz[0], z1 = sz * cz[1], z2 = sz * cz[2];
  } else {
    const double* b = fixed.rotation.data();
    x0 = a[0] * b[0] + a[3] * b[1] + a[6] * b[2];
    x1 = a[1] * b[0] + a[4] * b[1] + a[7] * b[2];
    x2 = a[2] * b[0] + a[5] * b[1] + a[8] * b[2];
    y0 = a[0] * b[3] + a[3] * b[4] + a[6] * b[5];
    y1 = a[1] * b[3] + a[4] * b[4] + a[7] * b[5];
    y2 = a[2] * b[3] + a[5] * b[4] + a[8] * b[5];
    z0 = a[0] * b[6] + a[3] * b[7] + a[6] * b[8];
    z1 = a[1] * b[6] + a[4] * b[7] + a[7] * b[8];
    z2 = a[2] * b[6] + a[5] * b[7] + a[8] * b[8];
  }
  double* r = out.rotation.data();
  if (type == JointType::Revolute) {
    double s = 0.0, c = 1.0;
    fastSinCos(value, s, c);
    r[0] = c * x0 + s * y0, r[1] = c * x1 + s * y1, r[2] = c * x2 + s * y2;
    r[3] = c * y0 - s * x0, r[4] = c * y1 - s * x1, r[5] = c * y2 - s * x2;
  } else {
    r[0] = x0, r[1] = x1, r[2] = x2, r[3] = y0, r[4] = y1, r[5] = y2;
    o0 += value * z0, o1 += value * z1, o2 += value * z2;
  }
  r[6] = z0, r[7] = z1, r[8] = z2;
  double* o = out.translation.data();
  o[0] = o0, o[1] = o1, o[2] = o2;
}

/// out = a * b for transforms, in scalars (see composeJointMotion for why).
inline void composeTransforms(const Transform& a, const Transform& b, Transform& out) {
  const double* m = a.rotation.data();
  const double* n = b.rotation.data();
  const double* t = b.translation.data();
  const double a0 = m[0], a1 = m[1], a2 = m[2], a3 = m[3], a4 = m[4], a5 = m[5], a6 = m[6],
               a7 = m[7], a8 = m[8];
  const double o0 = a0 * t[0] + a3 * t[1] + a6 * t[2] + a.translation[0];
  const double o1 = a1 * t[0] + a4 * t[1] + a7 * t[2] + a.translation[1];
  const double o2 = a2 * t[0] + a5 * t[1] + a8 * t[2] + a.translation[2];
  const double r0 = a0 * n[0] + a3 * n[1] + a6 * n[2], r1 = a1 * n[0] + a4 * n[1] + a7 * n[2],
               r2 = a2 * n[0] + a5 * n[1] + a8 * n[2], r3 = a0 * n[3] + a3 * n[4] + a6 * n[5],
               r4 = a1 * n[3] + a4 * n[4] + a7 * n[5], r5 = a2 * n[3] + a5 * n[4] + a8 * n[5],
               r6 = a0 * n[6] + a3 * n[7] + a6 * n[8], r7 = a1 * n[6] + a4 * n[7] + a7 * n[8],
               r8 = a2 * n[6] + a5 * n[7] + a8 * n[8];
  double* r = out.rotation.data();
  r[0] = r0, r[1] = r1, r[2] = r2, r[3] = r3, r[4] = r4, r[5] = r5, r[6] = r6, r[7] = r7, r[8] = r8;
  out.translation[0] = o0, out.translation[1] = o1, out.translation[2] = o2;
}

}  // namespace mobimo::core::detail
