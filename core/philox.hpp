// hemoscale — core/philox.hpp
/// \file
/// \brief Counter-based random numbers (Random123 Philox4x64-10) keyed by (seed, global id, step,
/// sub-step, purpose): the same numbers for an entity whoever computes them, so results do not
/// depend on the thread or rank count. Every module that draws random numbers uses these.
#pragma once
#include <Kokkos_Core.hpp>
#include <Random123/philox.h>

#include <cmath>
#include <cstdint>

namespace hemoscale {

/// What a random draw is for (the last word of the Philox counter). Append new purposes; never
/// renumber (checkpointed runs and bitwise tests depend on the values).
enum class Purpose : std::uint64_t { Seed = 1, Noise = 2, Velocity = 3, Placement = 4 };

/// Four uniforms in (0, 1) with counter (id, step, sub-step, purpose) and key (seed, "hemoscal").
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

} // namespace hemoscale
