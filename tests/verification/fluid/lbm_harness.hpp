// hemoscale — tests/verification/fluid/lbm_harness.hpp: small helpers for lattice-unit fluid tests.
#pragma once
#include "core/domain.hpp"
#include "modules/fluid_lbm/lattice.hpp"

#include <Kokkos_Core.hpp>

#include <cmath>
#include <vector>

namespace hemoscale::test {

struct Macro {
    std::array<long, 3> n;
    std::vector<double> rho, u; // compact, u interleaved
    double ux(long i, long j, long k) const { return u[3 * (i + n[0] * (j + n[1] * k))]; }
    double r(long i, long j, long k) const { return rho[i + n[0] * (j + n[1] * k)]; }
};

inline Macro macro(fluid_lbm::AALattice& lat, std::array<double, 3> bf)
{
    const auto n = lat.n();
    const long nodes = n[0] * n[1] * n[2];
    Kokkos::View<double*> rho("rho", nodes), u("u", 3 * nodes);
    lat.macroscopic(bf, Kokkos::View<double*>(), rho, u);
    Macro m{n, std::vector<double>(rho.data(), rho.data() + nodes), std::vector<double>(u.data(), u.data() + 3 * nodes)};
    return m;
}

inline double total_mass(fluid_lbm::AALattice& lat)
{
    const Macro m = macro(lat, {0, 0, 0});
    double s = 0.0;
    for (double r : m.rho) s += r;
    return s;
}

/// Least-squares slope of log(err) against log(h) (h = 1/N): the observed order.
inline double observed_order(const std::vector<double>& N, const std::vector<double>& err)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = double(N.size());
    for (std::size_t i = 0; i < N.size(); ++i) {
        const double x = -std::log(N[i]), y = std::log(err[i]);
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

} // namespace hemoscale::test
