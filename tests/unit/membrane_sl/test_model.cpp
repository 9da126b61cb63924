// hemoscale — tests/unit/membrane_sl/test_model.cpp
/*! The spectrin-link constants (validation-data.md section 3): (mu0, x0, m, l0) -> (p, k_p)
 *  reproduces the section's table ("Values for our model"); the linear shear modulus formula
 *  inverts exactly; the force-balance k_p equals the algebraically different form of the
 *  korali/dpdprops codes; theta0(498) = 6.972 deg (Mirheo's 6.97), theta0(613) = 6.275 deg.
 */
#include "core/units.hpp"
#include "modules/membrane_sl/model.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {
const double kT = k_boltzmann * 310.0;  // T = 310 K, as the table
const double x0 = 1.0 / 2.2, mu0 = 6.3e-6;

double l0_equilateral(double A0, int nv) { return std::sqrt(4.0 * A0 / (std::sqrt(3.0) * (2 * nv - 4))); }

/// k_p as korali's calc_kp writes it: ks l0^(m+1) (6lm^2 - 9 lm l0 + 4 l0^2)/(4lm^3 - 8 l0 lm^2 + 4 l0^2 lm).
double kp_korali(double ks, double l0, double lm, double m)
{
    return ks * std::pow(l0, m + 1) * (6 * lm * lm - 9 * lm * l0 + 4 * l0 * l0) /
           (4 * lm * lm * lm - 8 * l0 * lm * lm + 4 * l0 * l0 * lm);
}
} // namespace

TEST(MembraneModel, WlcPowConstantsReproduceTheTable)
{
    struct Row {
        int nv;
        double A0, l0, lm, ks, p, kp;       // table (4 significant digits)
        double ks_ref, p_ref, kp_ref;       // 10 digits, from an independent script (python, korali k_p form)
    };
    const Row rows[] = {
        {613, 134.1e-12, 0.5034e-6, 1.1075e-6, 1.857e-12, 2.305e-9, 4.92e-25, 1.8567753785e-12, 2.3050779052e-9,
         4.9165348889e-25},
        {613, 132.87e-12, 0.5011e-6, 1.1024e-6, 1.848e-12, 2.316e-9, 4.85e-25, 1.8482403493e-12, 2.3157225746e-9,
         4.8490466372e-25},
        {500, 132.87e-12, 0.5551e-6, 1.2211e-6, 2.047e-12, 2.091e-9, 6.59e-25, 2.0472193648e-12, 2.0906464513e-9,
         6.5898292598e-25},
    };
    for (const auto& r : rows) {
        const double l0 = l0_equilateral(r.A0, r.nv);
        const WlcPow w = wlc_pow_from_shear_modulus(mu0, x0, 2.0, l0, kT);
        // Against the 10-digit references: 1e-6 relative (the requirement; the references carry 1e-10).
        EXPECT_NEAR(w.ks / r.ks_ref, 1.0, 1e-6);
        EXPECT_NEAR(w.p / r.p_ref, 1.0, 1e-6);
        EXPECT_NEAR(w.kp / r.kp_ref, 1.0, 1e-6);
        // Against the printed table: half a unit in its last digit (um with 4 decimals, 4 or 3
        // significant digits), plus 1 % of that unit for binary round-off of the printed values.
        EXPECT_NEAR(l0, r.l0, 0.51e-10);
        EXPECT_NEAR(w.lm, r.lm, 0.51e-10);
        EXPECT_NEAR(w.ks, r.ks, 0.51e-15);
        EXPECT_NEAR(w.p, r.p, 0.51e-12);
        EXPECT_NEAR(w.kp, r.kp, 0.51e-27);
        // The two k_p forms are algebraically equal: round-off only.
        EXPECT_NEAR(w.kp / kp_korali(w.ks, l0, w.lm, 2.0), 1.0, 1e-12);
        // The shear-modulus formula inverts exactly (round-off).
        EXPECT_NEAR(shear_modulus(kT, w.p, x0, 2.0, l0, w.kp) / mu0, 1.0, 1e-12);
    }
    // Other exponents and x0 invert too.
    for (double m : {1.5, 2.0, 3.0})
        for (double x : {0.3, 1.0 / 2.2, 0.6}) {
            const WlcPow w = wlc_pow_from_shear_modulus(mu0, x, m, 0.5e-6, kT);
            EXPECT_NEAR(shear_modulus(kT, w.p, x, m, 0.5e-6, w.kp) / mu0, 1.0, 1e-12);
        }
}

TEST(MembraneModel, SpontaneousAngleAndBendingConstant)
{
    const double deg = 180.0 / pi;
    EXPECT_NEAR(spontaneous_angle(498) * deg, 6.972, 5e-4);  // Mirheo test value 6.97, uDeviceX RBCnv 498
    EXPECT_NEAR(spontaneous_angle(500) * deg, 6.958, 5e-4);
    EXPECT_NEAR(spontaneous_angle(613) * deg, 6.275, 5e-4);  // section 3: 6.275 deg = 0.1095 rad
    EXPECT_NEAR(spontaneous_angle(613), 0.1095, 5e-5);
    // k_b = 2 k_c / sqrt(3): 2.4e-19 J -> 2.771e-19 J (section 3).
    EXPECT_NEAR(dihedral_constant(2.4e-19), 2.771e-19, 0.5e-22);
    EXPECT_NEAR(2.4e-19 / kT, 56.1, 0.05);
}
