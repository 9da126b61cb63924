// hemoscale — modules/membrane_sl/model.hpp
/// \file
/// \brief The spectrin-link model's constants from physical targets (validation-data.md section 3).
///
/// In-plane energy per link (WLC + POW, Fedosov 2010):
///   U_s = kT l_m (3x^2 - 2x^3) / (4p(1 - x)) + k_p / ((m - 1) l^(m-1)),  x = l/l_m,
/// link tension dU/dl = (kT/p) [1/(4(1-x)^2) - 1/4 + x] - k_p / l^m.
/// Stress-free: each link keeps its rest length l0,i with l_m,i = l0,i/x0 and k_p,i from force
/// balance at l0,i, so the reference mesh carries no in-plane stress.
#pragma once

namespace hemoscale::membrane_sl {

/// WLC-POW constants of one link family.
struct WlcPow {
    double p = 0;   ///< persistence length (m)
    double ks = 0;  ///< kT/p (N)
    double kp = 0;  ///< POW coefficient (N m^m) at the given l0
    double lm = 0;  ///< maximum length l0/x0 (m)
};

/// A(x0) = x0/(2(1-x0)^3) - 1/(4(1-x0)^2) + 1/4 and B(x0) = 1/(4(1-x0)^2) - 1/4 + x0 (the WLC
/// tension at x0 over ks); the link's linear stiffness at l0 is (ks/l0) (A + (m+1) B).
double wlc_a(double x0);
double wlc_b(double x0);

/// (mu0, x0, m, l0) -> (p, k_p): inverts the linear shear modulus of a regular stress-free network
///   mu0 = sqrt(3) ks/(4 l0) [A + (m+1) B]   (section 3, with k_p = ks l0^m B from force balance).
WlcPow wlc_pow_from_shear_modulus(double mu0, double x0, double m, double l0, double kT);
/// section 3's formula: mu0 = sqrt(3) kT/(4 p l_m x0) A + sqrt(3) k_p (m+1)/(4 l0^(m+1)).
double shear_modulus(double kT, double p, double x0, double m, double l0, double kp);
/// k_p = ks l0^m B: the POW term balances the WLC tension at l0.
double pow_coefficient(double ks, double x0, double m, double l0);

/// Spontaneous dihedral angle of a sphere triangulated with Nv vertices (section 3):
/// theta0 = arccos[(sqrt(3)(Nv - 2) - 5 pi) / (sqrt(3)(Nv - 2) - 3 pi)]  (radians).
double spontaneous_angle(int nv);
/// Dihedral (Kantor) constant from the bending modulus: k_b = 2 k_c / sqrt(3).
double dihedral_constant(double kc);

} // namespace hemoscale::membrane_sl
