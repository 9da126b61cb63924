// hemoscale — core/wall.hpp
/// \file
/// \brief The analytic walls of the scene (core/domain.hpp shapes), one definition for every user:
/// Domain::wall_distance, contact_morse's wall pairs, brownian_ld's wall backstop.
///
/// Coordinates relative to the vessel axis / mid-plane (y = z = 0 in SI domain coordinates; in
/// node coordinates the axis is at (yc, zc) = -origin/dx).
#pragma once
#include <Kokkos_Core.hpp>

#include <cmath>

namespace hemoscale {

/// shape 0 box (no wall), 1 channel (walls y = +-H/2), 2 tube (r = R); lengths in the caller's unit.
struct Wall {
    int shape = 0;
    double R = 0.0;  ///< tube radius
    double H = 0.0;  ///< channel height (wall to wall)
};

/// Distance of p to the wall (positive in the fluid) and the unit gradient n = grad r (pointing
/// away from the wall). Returns false where there is no wall (box: r = 1e300) or n is undefined
/// (tube axis).
KOKKOS_INLINE_FUNCTION bool wall_distance(const Wall& w, const double p[3], double& r, double n[3])
{
    n[0] = n[1] = n[2] = 0.0;
    if (w.shape == 2) {
        const double rho = std::sqrt(p[1] * p[1] + p[2] * p[2]);
        r = w.R - rho;
        if (!(rho > 0.0)) return false;
        n[1] = -p[1] / rho;
        n[2] = -p[2] / rho;
        return true;
    }
    if (w.shape == 1) {
        r = 0.5 * w.H - std::abs(p[1]);
        n[1] = p[1] >= 0.0 ? -1.0 : 1.0;
        return true;
    }
    r = 1e300;
    return false;
}

/// Keep a centre within `lim` of the axis (tube: radius; channel: |y - yc|) by reflecting what
/// went beyond back inside (a step longer than the whole width lands on the limit). Node or SI
/// coordinates alike; (yc, zc) is the axis. Returns whether the centre was moved (a clamp the
/// caller counts and reports: brownian_ld's `wall_reflections`).
KOKKOS_INLINE_FUNCTION bool reflect_inside(int shape, double lim, double yc, double zc, double& y, double& z)
{
    if (shape == 2) {
        const double dy = y - yc, dz = z - zc, r = std::sqrt(dy * dy + dz * dz);
        if (r > lim) {
            double rn = 2.0 * lim - r;
            if (rn < 0.0) rn = lim; // a step longer than the diameter: back onto the limit
            y = yc + dy * (rn / r);
            z = zc + dz * (rn / r);
            return true;
        }
    } else if (shape == 1) {
        const double dy = y - yc, ady = std::abs(dy);
        if (ady > lim) {
            double an = 2.0 * lim - ady;
            if (an < 0.0) an = lim;
            y = yc + (dy > 0 ? an : -an);
            return true;
        }
    }
    return false;
}

} // namespace hemoscale
