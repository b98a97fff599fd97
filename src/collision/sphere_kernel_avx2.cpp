// The sphere kernel with one AVX2 register (4 doubles) per value. This file alone is compiled
// with -mavx2 -mfma (and -ffp-contract=off, so no fused multiply-add changes a result); it is
// only called after __builtin_cpu_supports("avx2") and ("fma") (sphere_checker.cpp).
#include "sphere_kernel.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace mobimo::collision::detail {
namespace avx2_lanes {

struct V {
  __m256d v;
};
struct M {
  __m256d m;
};
inline V set1(double x) {
  return {_mm256_set1_pd(x)};
}
inline V load(const double* p) {
  return {_mm256_loadu_pd(p)};
}
inline void store(double* p, V a) {
  _mm256_storeu_pd(p, a.v);
}
inline V operator+(V a, V b) {
  return {_mm256_add_pd(a.v, b.v)};
}
inline V operator-(V a, V b) {
  return {_mm256_sub_pd(a.v, b.v)};
}
inline V operator*(V a, V b) {
  return {_mm256_mul_pd(a.v, b.v)};
}
inline V vmin(V a, V b) {
  return {_mm256_min_pd(a.v, b.v)};
}  // a < b ? a : b
inline V vmax(V a, V b) {
  return {_mm256_max_pd(a.v, b.v)};
}  // a > b ? a : b
inline V vsqrt(V a) {
  return {_mm256_sqrt_pd(a.v)};
}
inline V vabs(V a) {
  return {_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v)};
}
inline V vfloor(V a) {
  return {_mm256_floor_pd(a.v)};
}
inline M lt(V a, V b) {
  return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)};
}
inline M le(V a, V b) {
  return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)};
}
inline M mand(M a, M b) {
  return {_mm256_and_pd(a.m, b.m)};
}
inline M mor(M a, M b) {
  return {_mm256_or_pd(a.m, b.m)};
}
inline M mandnot(M a, M b) {
  return {_mm256_andnot_pd(b.m, a.m)};
}
inline bool any(M a) {
  return _mm256_movemask_pd(a.m) != 0;
}
inline bool all(M a) {
  return _mm256_movemask_pd(a.m) == 0xF;
}
inline V select(M m, V a, V b) {
  return {_mm256_blendv_pd(b.v, a.v, m.m)};
}

#include "sphere_kernel.inc"

}  // namespace avx2_lanes

void sphereKernelAvx2(const SphereChecker& checker, SphereCheckData& data, int mode, double* out) {
  avx2_lanes::evaluate(checker, data, mode, out);
}

}  // namespace mobimo::collision::detail
