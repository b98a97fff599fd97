// The sphere kernel with four plain doubles per value, lane after lane (any CPU).
#include "sphere_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace mobimo::collision::detail {
namespace scalar_lanes {

struct V {
  double v[4];
};
struct M {
  bool v[4];
};
inline V set1(double x) {
  return {{x, x, x, x}};
}
inline V load(const double* p) {
  return {{p[0], p[1], p[2], p[3]}};
}
inline void store(double* p, V a) {
  for (int i = 0; i < 4; ++i) p[i] = a.v[i];
}
template <class F>
inline V map2(V a, V b, F f) {
  V r;
  for (int i = 0; i < 4; ++i) r.v[i] = f(a.v[i], b.v[i]);
  return r;
}
inline V operator+(V a, V b) {
  return map2(a, b, [](double x, double y) { return x + y; });
}
inline V operator-(V a, V b) {
  return map2(a, b, [](double x, double y) { return x - y; });
}
inline V operator*(V a, V b) {
  return map2(a, b, [](double x, double y) { return x * y; });
}
inline V vmin(V a, V b) {
  return map2(a, b, [](double x, double y) { return x < y ? x : y; });
}
inline V vmax(V a, V b) {
  return map2(a, b, [](double x, double y) { return x > y ? x : y; });
}
inline V vsqrt(V a) {
  return map2(a, a, [](double x, double) { return std::sqrt(x); });
}
inline V vabs(V a) {
  return map2(a, a, [](double x, double) { return std::fabs(x); });
}
inline V vfloor(V a) {
  return map2(a, a, [](double x, double) { return std::floor(x); });
}
inline M lt(V a, V b) {
  M m;
  for (int i = 0; i < 4; ++i) m.v[i] = a.v[i] < b.v[i];
  return m;
}
inline M le(V a, V b) {
  M m;
  for (int i = 0; i < 4; ++i) m.v[i] = a.v[i] <= b.v[i];
  return m;
}
inline M mand(M a, M b) {
  for (int i = 0; i < 4; ++i) a.v[i] = a.v[i] && b.v[i];
  return a;
}
inline M mor(M a, M b) {
  for (int i = 0; i < 4; ++i) a.v[i] = a.v[i] || b.v[i];
  return a;
}
inline M mandnot(M a, M b) {
  for (int i = 0; i < 4; ++i) a.v[i] = a.v[i] && !b.v[i];
  return a;
}
inline bool any(M a) {
  return a.v[0] || a.v[1] || a.v[2] || a.v[3];
}
inline bool all(M a) {
  return a.v[0] && a.v[1] && a.v[2] && a.v[3];
}
inline V select(M m, V a, V b) {
  for (int i = 0; i < 4; ++i) a.v[i] = m.v[i] ? a.v[i] : b.v[i];
  return a;
}

#include "sphere_kernel.inc"

}  // namespace scalar_lanes

void sphereKernelScalar(const SphereChecker& checker, SphereCheckData& data, int mode,
                        double* out) {
  scalar_lanes::evaluate(checker, data, mode, out);
}

}  // namespace mobimo::collision::detail
