// hemoscale — modules/brownian_ld/ahlrichs_dunweg.cpp
// The lattice sum of ahlrichs_dunweg.hpp: the steady linearised D3Q19 update solved mode by mode.
// It shares only the velocity set with the fluid module, not its code: the test that compares it
// with a time-stepped fluid therefore checks the solver against an independent calculation.
#include "ahlrichs_dunweg.hpp"

#include "core/seams.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <mutex>
#include <utility>

namespace hemoscale::brownian_ld {

namespace {

using cd = std::complex<double>;
constexpr int Q = d3q19::Q;
constexpr double pi = 3.14159265358979323846;

/// Solves M X = B in place (Gaussian elimination, partial pivoting), M QxQ, B Qx3.
void solve(cd (&M)[Q][Q], cd (&B)[Q][3])
{
    for (int c = 0; c < Q; ++c) {
        int piv = c;
        for (int r = c + 1; r < Q; ++r)
            if (std::abs(M[r][c]) > std::abs(M[piv][c])) piv = r;
        if (piv != c) {
            std::swap(M[piv], M[c]);
            std::swap(B[piv], B[c]);
        }
        const cd inv = 1.0 / M[c][c];
        for (int r = c + 1; r < Q; ++r) {
            const cd m = M[r][c] * inv;
            if (m == cd(0.0)) continue;
            for (int k = c; k < Q; ++k) M[r][k] -= m * M[c][k];
            for (int a = 0; a < 3; ++a) B[r][a] -= m * B[c][a];
        }
    }
    for (int c = Q - 1; c >= 0; --c) {
        for (int a = 0; a < 3; ++a) {
            cd s = B[c][a];
            for (int k = c + 1; k < Q; ++k) s -= M[c][k] * B[k][a];
            B[c][a] = s / M[c][c];
        }
    }
}

/// tr G(k) / 3: the mean diagonal velocity response (half-force velocity) to a unit point force.
double trace_response(double omega_plus, double omega_minus, const double k[3])
{
    using namespace d3q19;
    cd M[Q][Q], B[Q][3];
    for (int q = 0; q < Q; ++q) {
        const int qb = opposite(q);
        const int eq[3] = {cx[q], cy[q], cz[q]};
        for (int p = 0; p < Q; ++p) {
            // Linearised post-collision population (rho = 1 + delta rho, j small):
            // f*_q = (1-w+) f+_q + w+ w_q rho + (1-w-) f-_q + 3 w- w_q c_q.j  (+ 3 w_q c_q.F below)
            const double dqp = q == p ? 1.0 : 0.0, dqbp = qb == p ? 1.0 : 0.0;
            double a = (1.0 - omega_plus) * 0.5 * (dqp + dqbp) + omega_plus * w[q];
            if (q != 0) a += (1.0 - omega_minus) * 0.5 * (dqp - dqbp);
            a += 3.0 * omega_minus * w[q] * (eq[0] * cx[p] + eq[1] * cy[p] + eq[2] * cz[p]);
            M[q][p] = -a;
        }
        const double phase = k[0] * eq[0] + k[1] * eq[1] + k[2] * eq[2];
        M[q][q] += cd(std::cos(phase), std::sin(phase)); // streaming: f_q(x + c_q) = f*_q(x)
        // Guo's source, linearised: (1 - w-/2) 3 w_q c.F plus w- times the F/2 of the equilibrium
        // velocity: 3 w_q c.F whatever the relaxation.
        for (int a = 0; a < 3; ++a) B[q][a] = 3.0 * w[q] * eq[a];
    }
    solve(M, B);
    double tr = 0.0;
    for (int a = 0; a < 3; ++a) {
        cd j = 0.0;
        for (int q = 0; q < Q; ++q) {
            const int eq[3] = {cx[q], cy[q], cz[q]};
            j += double(eq[a]) * B[q][a];
        }
        tr += j.real() + 0.5; // half-force velocity u = j + F/2
    }
    return tr / 3.0;
}

} // namespace

double lattice_self_mobility(double omega_plus, double omega_minus, long L, double offset)
{
    // tr G(k) and the stencil factor are invariant under sign changes and permutations of k's
    // components (cubic lattice; n and L - n give the same cosine), so sum over 0 <= m1 <= m2 <= m3
    // <= L/2 with the number of wave vectors each stands for.
    const long H = L / 2;
    auto count = [&](long m) { return (m == 0 || 2 * m == L) ? 1.0 : 2.0; };
    auto stencil = [&](double c) {
        if (offset < 0.0) return (2.0 + c) / 3.0; // cell average of the two weights' product
        const double a = offset;
        return (1.0 - a) * (1.0 - a) + a * a + 2.0 * a * (1.0 - a) * c;
    };
    double sum = 0.0;
    for (long m1 = 0; m1 <= H; ++m1)
        for (long m2 = m1; m2 <= H; ++m2)
            for (long m3 = m2; m3 <= H; ++m3) {
                if (m3 == 0) continue; // k = 0: the mean flow, not part of the self-mobility
                const double perms = (m1 == m2 && m2 == m3) ? 1.0 : (m1 == m2 || m2 == m3) ? 3.0 : 6.0;
                const double mult = perms * count(m1) * count(m2) * count(m3);
                const double k[3] = {2.0 * pi * m1 / L, 2.0 * pi * m2 / L, 2.0 * pi * m3 / L};
                const double s = stencil(std::cos(k[0])) * stencil(std::cos(k[1])) * stencil(std::cos(k[2]));
                sum += mult * s * trace_response(omega_plus, omega_minus, k);
            }
    const double eta = (1.0 / omega_plus - 0.5) / 3.0;
    return eta * sum / double(L * L * L);
}

double ahlrichs_dunweg_g(double lambda, double offset)
{
    static std::mutex m;
    static std::map<std::pair<double, double>, double> cache;
    std::lock_guard<std::mutex> lock(m);
    const auto key = std::make_pair(lambda, offset);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    // omega+ = 1 (tau = 1) and omega- from Lambda: any tau gives the same steady eta u / F.
    const double wp = 1.0, wm = 1.0 / (lambda / 0.5 + 0.5);
    constexpr double hasimoto = 2.837297;
    auto h = [&](long L) { return lattice_self_mobility(wp, wm, L, offset) + hasimoto / (6.0 * pi * L); };
    const long L1 = 32, L2 = 48;
    const double c1 = double(L1) * L1 * L1, c2 = double(L2) * L2 * L2;
    const double inv_g = (c2 * h(L2) - c1 * h(L1)) / (c2 - c1); // removes the L^-3 remainder
    return cache[key] = 1.0 / inv_g;
}

} // namespace hemoscale::brownian_ld

#include "core/error.hpp"
#include "core/log.hpp"

namespace hemoscale::brownian_ld {

CorrectionChoice choose_correction(const std::string& module, const std::string& mode, double g_deck, bool coupled,
                                   double lambda, double zeta, double eta_dx, double dp, double dx)
{
    CorrectionChoice c;
    c.zeta_in = zeta;
    if (mode == "none") {
        c.description = "none";
        return c;
    }
    if (!coupled && (mode == "auto" || g_deck <= 0.0)) {
        if (mode != "auto")
            throw Error("module '" + module + "': hydrodynamics.correction: ahlrichs_dunweg needs a two-way particle_fluid "
                        "coupler (the correction cancels the fluid it drags) or an explicit hydrodynamics.g");
        c.description = "none (no two-way fluid coupling)";
        return c;
    }
    c.g = g_deck > 0.0 ? g_deck : ahlrichs_dunweg_g(lambda);
    const std::string source = g_deck > 0.0 ? "the deck's hydrodynamics.g" : log::fmt("the fluid's Lambda = ", lambda);
    const double bound = c.g * eta_dx; // 1/zeta = 1/zeta_in + 1/(g eta dx)
    if (zeta < bound) {
        c.zeta_in = 1.0 / (1.0 / zeta - 1.0 / bound);
        c.corrected = true;
        c.description = log::fmt("ahlrichs_dunweg, g = ", c.g, " (from ", source, ")");
        return c;
    }
    c.description = "none possible (3 pi d_p >= g dx)";
    c.warning = log::fmt(
        "module '", module, "': no Ahlrichs-Duenweg correction exists for d_p = ", dp, " m at dx = ", dx,
        " m: 3 pi d_p = ", 3.0 * pi * dp / dx, " dx >= g dx = ", c.g, " dx (g from ", source,
        "; it needs d_p < g dx/(3 pi) = ", c.g * dx / (3.0 * pi),
        " m). The fluid dragged by the point force alone already gives more mobility than 1/zeta, so the "
        "particles run uncorrected: a pulled particle drifts about ", 1.0 + zeta / bound,
        " times faster than F/zeta (the diffusivity stays kT/zeta). Coarsen dx (above 3 pi d_p / g) or use smaller "
        "particles: a point particle must be small against dx.");
    return c;
}

} // namespace hemoscale::brownian_ld
