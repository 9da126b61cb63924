// hemoscale — modules/membrane_sl/mesh_vec.hpp
/// \file
/// \brief Small 3-vector helpers of the mesh code (mesh_generate, mesh_topology, mesh_metrics,
/// mesh_io), private to the module.
#pragma once
#include "mesh.hpp"

#include <cmath>
#include <cstdint>

namespace hemoscale::membrane_sl::mesh_vec {

constexpr double kPi = 3.14159265358979323846;

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) { return scale(a, 1.0 / norm(a)); }

inline std::uint64_t edge_key(int a, int b) { return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b); }

inline double angle_at(const Vec3& p, const Vec3& a, const Vec3& b)
{
    const Vec3 u = sub(a, p), v = sub(b, p);
    return std::atan2(norm(cross(u, v)), dot(u, v));
}

} // namespace hemoscale::membrane_sl::mesh_vec
