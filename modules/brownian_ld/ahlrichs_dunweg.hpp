// hemoscale — modules/brownian_ld/ahlrichs_dunweg.hpp
/// \file
/// \brief The Ahlrichs-Duenweg g of this coupling from a lattice sum, independent of the solver.
///
/// A point force F spread with trilinear weights onto a D3Q19 fluid with Guo forcing, read back with
/// the same weights from the half-force velocity, moves the fluid at the particle by mu_f F. In the
/// Stokes (linear, steady) limit the lattice-Boltzmann update is a linear map, so in a periodic box
/// of side L every Fourier mode k != 0 solves a 19x19 system (docs/brownian.md, "The
/// Ahlrichs-Duenweg correction"):
///     (diag(e^{i k.c_q}) - A) f_k = b F,   u_k = sum_q c_q f_k,q + F/2
/// with A the linearised TRT collision (omega+, omega-) and b_q = 3 w_q c_q (Guo's source, whole).
/// eta mu_f, averaged over particle positions in a cell, is then
///     eta mu(L) = eta / L^3 sum_{k != 0} prod_d (2 + cos k_d)/3 * tr G(k)/3,
/// and 1/g = lim eta mu(L) = eta mu(L) + 2.837297/(6 pi L) + O(L^-3) (Hasimoto).
/// Steady TRT solutions depend on the collision only through Lambda = (1/w+ - 1/2)(1/w- - 1/2)
/// (BGK: Lambda = (tau - 1/2)^2), so g = g(Lambda).
#pragma once

namespace hemoscale::brownian_ld {

/// eta times the fluid's self-mobility at a particle in a periodic box of side L (lattice units,
/// rho = 1), for omega+ = 1/tau and omega- (BGK: omega- = omega+). offset < 0: averaged over
/// positions in a cell (the exact cell average); offset in [0, 1]: the particle at node + offset
/// (1, 1, 1) (0: on a node, 0.5: at a cell centre). Cost ~ (L/2)^3/6 solves of 19x19.
double lattice_self_mobility(double omega_plus, double omega_minus, long L, double offset = -1.0);

/// g for an unbounded fluid: 1/g = eta mu(L) + 2.837297/(6 pi L), extrapolated in L^-3 from
/// L = 32 and 48 (remainder below 1e-5 relative). Depends only on Lambda; cached per Lambda.
double ahlrichs_dunweg_g(double lambda, double offset = -1.0);

/// Lambda of a TRT (or BGK: omega_minus = omega_plus) fluid.
inline double trt_lambda(double omega_plus, double omega_minus)
{
    return (1.0 / omega_plus - 0.5) * (1.0 / omega_minus - 0.5);
}

} // namespace hemoscale::brownian_ld

#include <string>

namespace hemoscale::brownian_ld {

/// The friction a particle module integrates with, from hydrodynamics.correction (auto | none |
/// ahlrichs_dunweg), the deck's g (g_deck > 0 when given) and the coupled fluid (coupled: a
/// two-way coupler moves the fluid with the particles' forces; lambda: its TRT Lambda).
/// zeta, eta_dx in any one unit system (SI: N s/m); d_p, dx in metres (for the warning).
struct CorrectionChoice {
    bool corrected = false;
    double zeta_in = 0.0;     ///< input friction (zeta when uncorrected)
    double g = 0.0;           ///< g used (0: none)
    std::string warning;      ///< set when a correction was asked for or due but impossible
    std::string description;  ///< for the report
};
CorrectionChoice choose_correction(const std::string& module, const std::string& mode, double g_deck, bool coupled,
                                   double lambda, double zeta, double eta_dx, double dp, double dx);

} // namespace hemoscale::brownian_ld
