// hemoscale — tests/verification/fluid_membrane/membrane_harness.hpp: fluid momentum and mass read
// straight from the populations (natural AA state), for the link bounce-back tests.
#pragma once
#include "modules/fluid_lbm/lattice.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace hemoscale::test {

/// Total mass and momentum sum_x sum_q (1, c_q) f_q(x) over the owned fluid nodes (natural state),
/// with compensated (Neumaier) sums: a plain sum of 1.5e5 populations into a total of 8e3 carries
/// errors of 1e-10 to 1e-8 (an ulp of the total per addition), above the conservation being tested.
inline std::array<double, 4> fluid_totals(const fluid_lbm::AALattice& lat)
{
    if (lat.steps() % 2 != 0) throw std::logic_error("fluid_totals needs the natural state (even step count)");
    const auto f = lat.populations();
    const auto n = lat.n();
    const long P = lat.padded();
    std::array<double, 4> s{0, 0, 0, 0}, comp{0, 0, 0, 0};
    auto add = [&](int a, double v) {
        const double t = s[a] + v;
        comp[a] += std::abs(s[a]) >= std::abs(v) ? (s[a] - t) + v : (v - t) + s[a];
        s[a] = t;
    };
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j)
            for (long i = 0; i < n[0]; ++i) {
                if (lat.solid(i, j, k)) continue;
                const long x = lat.index(i, j, k);
                for (int q = 0; q < fluid_lbm::Q; ++q) {
                    const double v = f(q * P + x);
                    add(0, v);
                    add(1, fluid_lbm::cx[q] * v);
                    add(2, fluid_lbm::cy[q] * v);
                    add(3, fluid_lbm::cz[q] * v);
                }
            }
    for (int a = 0; a < 4; ++a) s[a] += comp[a];
    return s;
}

} // namespace hemoscale::test
