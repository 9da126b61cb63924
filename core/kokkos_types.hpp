// hemoscale — core/kokkos_types.hpp
/// \file
/// \brief The small shared vocabulary of every module: the execution space, view aliases and a
/// host 3-vector. One definition here instead of one per module.
#pragma once
#include <Kokkos_Core.hpp>

#include <array>
#include <cstdint>

namespace hemoscale {

using ExecSpace = Kokkos::DefaultExecutionSpace;
using HostSpace = Kokkos::HostSpace;
using Unmanaged = Kokkos::MemoryTraits<Kokkos::Unmanaged>;

using ScalarView = Kokkos::View<double*>;          ///< one value per entity
using Vec3View = Kokkos::View<double* [3]>;        ///< [entity][xyz]
using Sym6View = Kokkos::View<double* [6]>;        ///< symmetric 3x3 as xx yy zz xy xz yz
using IdView = Kokkos::View<std::int64_t*>;        ///< global ids
using TriView = Kokkos::View<int* [3]>;            ///< triangles as vertex indices
using MaskView = Kokkos::View<unsigned char*>;     ///< 1 = solid / flagged

/// Host 3-vector (set-up code, geometry); kernels use plain double[3].
using Vec3 = std::array<double, 3>;

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

} // namespace hemoscale
