#pragma once
// The two builds of the sphere-check kernel (sphere_kernel.inc): see sphere_checker.cpp.
#include <mobimo/collision/sphere_checker.hpp>

namespace mobimo::collision::detail {

using SphereKernelFunction = void (*)(const SphereChecker& checker, SphereCheckData& data, int mode,
                                      double* out);
void sphereKernelScalar(const SphereChecker& checker, SphereCheckData& data, int mode, double* out);
/// Only call when the CPU supports AVX2 and FMA.
void sphereKernelAvx2(const SphereChecker& checker, SphereCheckData& data, int mode, double* out);

}  // namespace mobimo::collision::detail
