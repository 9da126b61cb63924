// hemoscale — modules/brownian_ld/particles.hpp
/// \file
/// \brief What the Langevin-dynamics module shares with coupling modules, and its counter-based
/// random numbers.
///
/// Lattice units throughout: positions are node coordinates (node (i,j,k) at X = (i,j,k), so
/// X = (x - origin)/dx), velocities in dx/dt, forces in m_u dx/dt^2 with m_u = rho_ref dx^3.
/// A rank holds particles at indices [0, n) of the views, in ascending global id (pf.id). While
/// `distributed` is false every rank holds all particles (n == n_global, index == id); when true,
/// each particle is held by exactly one rank (the owner of its slab) and reductions over particles
/// must gather by global id so that results do not depend on the rank count.
#pragma once
#include <Kokkos_Core.hpp>
#include <Random123/philox.h>

#include <cmath>
#include <cstdint>
#include <functional>

namespace hemoscale::brownian_ld {

using Vec3View = Kokkos::View<double* [3]>;

/// `<name>.particles` (published as `ParticleFields*`: read it at each use, since views are
/// resized when particles migrate): the particle module owns x, f and u; a coupler reads x and f (Spread) and
/// writes u, the fluid velocity at each particle (Interpolate). Without a coupler u stays 0.
struct ParticleFields {
    Vec3View x;                      ///< node coordinates (wrapped into the periodic box)
    Vec3View f;                      ///< conservative force C_p (eqn:ld2), set in Forces
    Vec3View u;                      ///< fluid velocity at the particle (eqn:ld3), set in Interpolate
    /// Force the fluid receives, -F^H (eqn:fsi3, eqn:fsi4), set in Forces: C_p when overdamped
    /// (C + F^H = 0); C_p - m_p dv/dt of the previous step for the inertial integrator.
    Vec3View reaction;
    Kokkos::View<std::int64_t*> id;  ///< global ids, ascending over [0, n)
    long n = 0;                      ///< particles held by this rank (indices [0, n))
    long n_global = 0;               ///< particles in the scene
    bool distributed = false;        ///< false: every rank holds every particle
    double radius = 0.0;             ///< d_p / 2, lattice units
    double zeta = 0.0;               ///< friction 3 pi mu d_p, lattice units
    /// Set by a two-way coupler at its set-up: the coupled fluid's TRT Lambda (BGK: (tau - 1/2)^2),
    /// callable once every module is set up (the fluid sets up after its coupler). Empty: no
    /// two-way coupling. The particle module takes the Ahlrichs-Duenweg g from it.
    std::function<double()> coupled_lambda;
};

/// What a random draw is for (the last word of the Philox counter).
enum class Purpose : std::uint64_t { Seed = 1, Noise = 2, Velocity = 3 };

/// Four uniforms in (0, 1) from Philox4x64-10 keyed by (seed) with counter (id, step, sub-step,
/// purpose): the same numbers for a particle whoever computes them.
KOKKOS_INLINE_FUNCTION void uniforms4(std::uint64_t seed, std::uint64_t id, std::uint64_t step,
                                      std::uint64_t substep, Purpose purpose, double out[4])
{
    r123::Philox4x64 rng;
    r123::Philox4x64::ctr_type c = {{id, step, substep, static_cast<std::uint64_t>(purpose)}};
    r123::Philox4x64::key_type k = {{seed, 0x6865'6d6f'7363'616cULL}}; // "hemoscal"
    const auto r = rng(c, k);
    for (int i = 0; i < 4; ++i) out[i] = (double(r[i] >> 11) + 0.5) * (1.0 / 9007199254740992.0); // 2^-53
}

/// Four standard normals (Box-Muller on uniforms4).
KOKKOS_INLINE_FUNCTION void normals4(std::uint64_t seed, std::uint64_t id, std::uint64_t step,
                                     std::uint64_t substep, Purpose purpose, double out[4])
{
    double u[4];
    uniforms4(seed, id, step, substep, purpose, u);
    constexpr double two_pi = 6.283185307179586476925;
    for (int i = 0; i < 2; ++i) {
        const double r = std::sqrt(-2.0 * std::log(u[2 * i]));
        out[2 * i] = r * std::cos(two_pi * u[2 * i + 1]);
        out[2 * i + 1] = r * std::sin(two_pi * u[2 * i + 1]);
    }
}

} // namespace hemoscale::brownian_ld
