// hemoscale — modules/membrane_sl/model.cpp
#include "model.hpp"

#include "core/error.hpp"

#include <cmath>
#include <string>

namespace hemoscale::membrane_sl {

double wlc_a(double x0)
{
    const double q = 1.0 - x0;
    return x0 / (2.0 * q * q * q) - 1.0 / (4.0 * q * q) + 0.25;
}

double wlc_b(double x0)
{
    const double q = 1.0 - x0;
    return 1.0 / (4.0 * q * q) - 0.25 + x0;
}

double pow_coefficient(double ks, double x0, double m, double l0) { return ks * std::pow(l0, m) * wlc_b(x0); }

WlcPow wlc_pow_from_shear_modulus(double mu0, double x0, double m, double l0, double kT)
{
    if (!(x0 > 0.0 && x0 < 1.0)) throw Error("WLC-POW: x0 = l0/l_m must lie in (0, 1)");
    if (!(mu0 > 0.0) || !(l0 > 0.0) || !(kT > 0.0)) throw Error("WLC-POW: mu0, l0 and kT must be positive");
    if (!(m > 1.0)) throw Error("WLC-POW: the POW exponent m must exceed 1");
    WlcPow w;
    w.ks = 4.0 * mu0 * l0 / (std::sqrt(3.0) * (wlc_a(x0) + (m + 1.0) * wlc_b(x0)));
    w.p = kT / w.ks;
    w.kp = pow_coefficient(w.ks, x0, m, l0);
    w.lm = l0 / x0;
    return w;
}

double shear_modulus(double kT, double p, double x0, double m, double l0, double kp)
{
    const double lm = l0 / x0;
    return std::sqrt(3.0) * kT / (4.0 * p * lm * x0) * wlc_a(x0) +
           std::sqrt(3.0) * kp * (m + 1.0) / (4.0 * std::pow(l0, m + 1.0));
}

double spontaneous_angle(int nv)
{
    if (nv < 12) throw Error("spontaneous angle: needs at least 12 vertices (got " + std::to_string(nv) + ")");
    const double s = std::sqrt(3.0) * (nv - 2.0);
    const double pi = 3.14159265358979323846;
    return std::acos((s - 5.0 * pi) / (s - 3.0 * pi));
}

double dihedral_constant(double kc) { return 2.0 * kc / std::sqrt(3.0); }

} // namespace hemoscale::membrane_sl
