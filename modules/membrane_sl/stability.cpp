// hemoscale — modules/membrane_sl/stability.cpp
/// \file
/// \brief The membrane's stable time step: the linear limit of each integrator for a mode of
/// frequency omega with drag rate gamma, the stiffening of a stretched link, omega_max now, the
/// sub-step count (docs/membrane.md, "Time step").
#include "membrane_sl.hpp"

#include "model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

namespace hemoscale::membrane_sl {

double link_stiffness_ratio(double x, double x0, double m)
{
    // d^2U/dl^2 of a stress-free WLC-POW link in units of ks/l_m, at x and at x0 (same l0):
    // WLC 1/(2(1-x)^3) + 1, POW m B(x0) x0^m / x^(m+1).
    auto k = [&](double y) {
        const double q = 1.0 - y;
        return 1.0 / (2.0 * q * q * q) + 1.0 + m * wlc_b(x0) * std::pow(x0, m) / std::pow(y, m + 1.0);
    };
    if (!(x < 1.0)) return 1e300;
    if (!(x > 0.0)) return 1e300;
    return std::max(1.0, k(x) / k(x0)); // compressed links stiffen through the POW term
}

double stable_time_step(Integrator integ, double omega, double gamma)
{
    if (integ == Integrator::SymplecticEuler)
        return 4.0 / (gamma + std::sqrt(gamma * gamma + 4.0 * omega * omega));
    // Velocity Verlet with the drag implicit in the second half kick (see integrate()):
    // amplification of (x, v) for f = -M omega^2 x - M gamma v.
    auto radius = [&](double dt) {
        const double a = omega * omega * dt, g = gamma * dt;
        // v_h = (1 - g/2) v - (a/2) x ; x' = x + dt v_h ; v' = (v_h - (a/2) x') / (1 + g/2)
        const double m00 = 1.0 - a * dt / 2.0, m01 = dt * (1.0 - g / 2.0);
        const double h10 = -a / 2.0, h11 = 1.0 - g / 2.0;
        const double m10 = (h10 - a / 2.0 * m00) / (1.0 + g / 2.0), m11 = (h11 - a / 2.0 * m01) / (1.0 + g / 2.0);
        const double tr = m00 + m11, det = m00 * m11 - m01 * m10;
        const std::complex<double> disc = std::sqrt(std::complex<double>(tr * tr - 4.0 * det));
        return std::max(std::abs((tr + disc) / 2.0), std::abs((tr - disc) / 2.0));
    };
    double lo = 0.0, hi = 4.0 / (gamma + std::sqrt(gamma * gamma + 4.0 * omega * omega)) * 4.0;
    while (radius(hi) <= 1.0 + 1e-12) hi *= 2.0;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (radius(mid) <= 1.0 + 1e-12 ? lo : hi) = mid;
    }
    return lo;
}

double MembraneSL::omega_max_now(int iterations)
{
    Kokkos::fence();
    // Forces without the external load: the Hessian of the internal energy.
    return std::sqrt(std::max(0.0, max_frequency_squared(cells_, mod_, *work_, AllTerms, x_, mass_, iterations)));
}

int MembraneSL::substeps_for(double bound) const
{
    if (stability_ != "substep" || !(dt_ > bound)) return 1;
    return int(std::ceil(dt_ / bound * (1.0 + 1e-12)));
}

} // namespace hemoscale::membrane_sl
