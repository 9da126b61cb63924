// hemoscale — tests/unit/membrane_sl/test_forces.cpp
/*! Forces are the analytic gradients of the energies (eqn:sl3): for each term separately and for
 *  all together, on randomly perturbed 162- and 613-vertex RBC meshes (two cells in one flat
 *  structure, the second moved and rotated), the force equals a central finite difference of the
 *  energy to 1e-6 relative; internal forces have zero net force and torque per cell to round-off;
 *  the reference mesh is stress-free in-plane; forces are bitwise identical between the default
 *  (OpenMP) execution space and Serial, and between repeated runs. The force kernel (one team of
 *  threads per cell, connectivity shared by the cells of one mesh): on a scene of three cells of
 *  two different meshes, the gradient check holds, the forces are bitwise the same with 1 and 2
 *  threads per cell and in Serial, and an external force is added to the internal one.
 */
#include "modules/membrane_sl/forces.hpp"
#include "modules/membrane_sl/model.hpp"

#include "core/units.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

using namespace hemoscale;
using namespace hemoscale::membrane_sl;

namespace {

struct Scene {
    Cells cells;
    Moduli mod;
    Positions x;
};

/// Two cells of n vertices in metres; the second shifted by 10 um and rotated 30 deg about x.
Scene make(int n, double perturb, unsigned seed)
{
    GeneratorOptions o;
    o.vertices = n;
    const TriMesh um = generate_rbc(o);
    std::vector<TriMesh> ms(2, um);
    const double c = std::cos(0.5236), s = std::sin(0.5236);
    for (auto& p : ms[0].x) p = {p[0] * 1e-6, p[1] * 1e-6, p[2] * 1e-6};
    for (auto& p : ms[1].x) p = {(p[0] + 10.0) * 1e-6, (c * p[1] - s * p[2]) * 1e-6, (s * p[1] + c * p[2]) * 1e-6};
    Scene st{build_cells(ms), {}, Positions("x", 2 * n)};
    positions_from_meshes(ms, st.x);
    const double kT = k_boltzmann * 310.0;
    const WlcPow w = wlc_pow_from_shear_modulus(6.3e-6, 1.0 / 2.2, 2.0, st.cells.mean_l0, kT);
    st.mod.kT = kT;
    st.mod.ks = w.ks;
    st.mod.kb = dihedral_constant(2.4e-19);
    st.mod.theta0 = spontaneous_angle(n);
    st.mod.ka = 1.4e-4;
    st.mod.kd = 1.4e-4;
    st.mod.kv = 140.0;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double a = perturb * st.cells.mean_l0;
    for (int i = 0; i < st.cells.nv; ++i)
        for (int k = 0; k < 3; ++k) st.x(i, k) += a * u(rng);
    return st;
}

/// max |F_fd - F| / max |F| over a sample of vertex components.
double fd_error(Scene& st, unsigned terms, int samples)
{
    Workspace w(st.cells, st.mod);
    Positions f("f", st.cells.nv);
    compute_forces(st.cells, st.mod, w, terms, st.x, f);
    const double h = 1e-4 * st.cells.mean_l0;
    double err = 0.0, scale = 0.0;
    for (int s = 0; s < samples; ++s) {
        const int i = int((long(s) * 7919) % st.cells.nv);
        for (int k = 0; k < 3; ++k) {
            const double x0 = st.x(i, k);
            st.x(i, k) = x0 + h;
            const double ep = compute_energy(st.cells, st.mod, w, terms, st.x).total();
            st.x(i, k) = x0 - h;
            const double em = compute_energy(st.cells, st.mod, w, terms, st.x).total();
            st.x(i, k) = x0;
            const double fd = -(ep - em) / (2.0 * h);
            err = std::max(err, std::abs(fd - f(i, k)));
            scale = std::max(scale, std::abs(f(i, k)));
        }
    }
    return scale > 0 ? err / scale : 1.0;
}

} // namespace

TEST(MembraneForces, EachTermIsTheGradientOfItsEnergy)
{
    const std::pair<unsigned, const char*> terms[] = {{InPlane, "in-plane WLC-POW"}, {Bending, "bending"},
                                                      {AreaGlobal, "global area"},   {AreaLocal, "local area"},
                                                      {Volume, "volume"},            {AllTerms, "all terms"}};
    for (int n : {162, 613})
        for (unsigned seed : {1u, 2u}) {
            Scene st = make(n, 0.08, seed); // vertices moved by up to 8 % of the mean link length
            for (const auto& [t, name] : terms) {
                const double e = fd_error(st, t, 60);
                std::printf("[ measured ] Nv = %d, seed %u, %-17s: max |F_fd - F| / max |F| = %.2e\n", n, seed, name, e);
                // Central differences with h = 1e-4 l0: truncation ~ (h/l0)^2 = 1e-8, round-off ~1e-9.
                EXPECT_LT(e, 1e-6) << name << ", Nv = " << n;
            }
        }
}

TEST(MembraneForces, NoNetForceOrTorque)
{
    Scene st = make(613, 0.1, 3);
    Workspace w(st.cells, st.mod);
    Positions f("f", st.cells.nv);
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, f);
    for (int c = 0; c < st.cells.ncells; ++c) {
        double cx[3] = {0, 0, 0};
        const int v0 = st.cells.vert_off[c], v1 = st.cells.vert_off[c + 1];
        for (int i = v0; i < v1; ++i)
            for (int k = 0; k < 3; ++k) cx[k] += st.x(i, k) / (v1 - v0);
        double F[3] = {0, 0, 0}, T[3] = {0, 0, 0}, fabs_sum = 0, tabs_sum = 0;
        for (int i = v0; i < v1; ++i) {
            const double r[3] = {st.x(i, 0) - cx[0], st.x(i, 1) - cx[1], st.x(i, 2) - cx[2]};
            const double fi[3] = {f(i, 0), f(i, 1), f(i, 2)};
            for (int k = 0; k < 3; ++k) F[k] += fi[k];
            T[0] += r[1] * fi[2] - r[2] * fi[1];
            T[1] += r[2] * fi[0] - r[0] * fi[2];
            T[2] += r[0] * fi[1] - r[1] * fi[0];
            const double fn = std::sqrt(fi[0] * fi[0] + fi[1] * fi[1] + fi[2] * fi[2]);
            fabs_sum += fn;
            tabs_sum += fn * std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        }
        const double fnet = std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]) / fabs_sum;
        const double tnet = std::sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]) / tabs_sum;
        std::printf("[ measured ] cell %d: |sum f| / sum |f| = %.1e, |sum r x f| / sum |r||f| = %.1e\n", c, fnet, tnet);
        // Round-off: ~4000 contributions per cell summed in double precision.
        EXPECT_LT(fnet, 1e-13);
        EXPECT_LT(tnet, 1e-13);
    }
}

TEST(MembraneForces, ReferenceMeshIsStressFreeInPlane)
{
    Scene st = make(613, 0.0, 1);
    Workspace w(st.cells, st.mod);
    Positions f("f", st.cells.nv);
    compute_forces(st.cells, st.mod, w, InPlane | AreaGlobal | AreaLocal | Volume, st.x, f);
    double fmax = 0.0;
    for (int i = 0; i < st.cells.nv; ++i)
        for (int k = 0; k < 3; ++k) fmax = std::max(fmax, std::abs(f(i, k)));
    // Scale: a link's WLC tension alone, ks B(x0) ~ 1.9 pN; force balance leaves round-off.
    const double scale = st.mod.ks * wlc_b(st.mod.x0);
    std::printf("[ measured ] reference mesh: max |f| = %.2e N (WLC tension alone %.2e N)\n", fmax, scale);
    EXPECT_LT(fmax, 1e-12 * scale);
    EXPECT_EQ(count_inverted(st.cells, st.x), 0);
}

TEST(MembraneForces, BitwiseAcrossExecutionSpacesAndRuns)
{
    Scene st = make(613, 0.1, 4);
    Workspace w(st.cells, st.mod);
    Positions f1("f1", st.cells.nv), f2("f2", st.cells.nv), f3("f3", st.cells.nv);
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, f1);
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, f2);
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, f3, Positions(), Kokkos::Serial());
    std::printf("[ measured ] default space %s with %d threads vs Serial\n", ExecSpace::name(), ExecSpace::concurrency());
    int differ = 0;
    for (int i = 0; i < st.cells.nv; ++i)
        for (int k = 0; k < 3; ++k)
            if (std::memcmp(&f1(i, k), &f3(i, k), sizeof(double)) != 0 && differ++ < 5)
                ADD_FAILURE() << "vertex " << i << "." << k << ": " << f1(i, k) << " vs " << f3(i, k);
    EXPECT_EQ(differ, 0) << "OpenMP vs Serial";
#else
    GTEST_SKIP() << "needs Kokkos with Serial and OpenMP";
#endif
    EXPECT_EQ(std::memcmp(f1.data(), f2.data(), sizeof(double) * 3 * st.cells.nv), 0) << "repeat";
}

TEST(MembraneForces, MixedMeshesTeamSizesAndExternalForce)
{
    // Cells of 162, 613 and 162 vertices: two connectivity sections, the third cell sharing the
    // first's; per-cell scratch sized for the largest cell.
    GeneratorOptions o;
    std::vector<TriMesh> ms;
    for (int n : {162, 613, 162}) {
        o.vertices = n;
        TriMesh m = generate_rbc(o);
        for (auto& p : m.x) p = {(p[0] + 10.0 * ms.size()) * 1e-6, p[1] * 1e-6, p[2] * 1e-6};
        ms.push_back(m);
    }
    Scene st{build_cells(ms), {}, Positions("x", 0)};
    st.x = Positions("x", st.cells.nv);
    positions_from_meshes(ms, st.x);
    Scene ref = make(162, 0.0, 1); // moduli of a 162-vertex scene
    st.mod = ref.mod;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < st.cells.nv; ++i)
        for (int k = 0; k < 3; ++k) st.x(i, k) += 0.08 * st.cells.mean_l0 * u(rng);

    Workspace w(st.cells, st.mod);
    EXPECT_EQ(w.topologies, 2);
    // Central differences as in EachTermIsTheGradientOfItsEnergy (same tolerance and reason).
    const double e = fd_error(st, AllTerms, 90);
    std::printf("[ measured ] 162 + 613 + 162 vertices, all terms: max |F_fd - F| / max |F| = %.2e\n", e);
    EXPECT_LT(e, 1e-6);

    const int n = st.cells.nv;
    Positions f1("f1", n), f2("f2", n), fs("fs", n), fe("fe", n), ext("ext", n);
    w.team_size = 1;
    const ForceStats s1 = compute_forces(st.cells, st.mod, w, AllTerms, st.x, f1);
    w.team_size = 2;
    const ForceStats s2 = compute_forces(st.cells, st.mod, w, AllTerms, st.x, f2);
    std::printf("[ measured ] threads per cell 1 and %d (of %d)\n", std::min(2, ExecSpace::concurrency()),
                ExecSpace::concurrency());
    EXPECT_EQ(std::memcmp(f1.data(), f2.data(), sizeof(double) * 3 * n), 0) << "1 vs 2 threads per cell";
    EXPECT_EQ(s1.max_extension, s2.max_extension);
    EXPECT_EQ(s1.min_extension, s2.min_extension);
    EXPECT_GT(s1.max_extension, 0.0);
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, fs, Positions(), Kokkos::Serial());
    EXPECT_EQ(std::memcmp(f1.data(), fs.data(), sizeof(double) * 3 * n), 0) << "OpenMP vs Serial";
#endif
    if (ExecSpace::concurrency() < 2) std::printf("[ note     ] one thread: the 2-threads-per-cell run used 1\n");

    // f = f_ext + internal: the difference is f_ext to round-off of the internal sum.
    double fmax = 0.0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            ext(i, k) = 1e-12 * std::sin(0.3 * i + k);
            fmax = std::max(fmax, std::abs(f1(i, k)));
        }
    w.team_size = 0;
    compute_forces(st.cells, st.mod, w, AllTerms, st.x, fe, ext);
    double err = 0.0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(fe(i, k) - f1(i, k) - ext(i, k)));
    // ~40 contributions per vertex of magnitude <= fmax: round-off ~1e-14 fmax.
    EXPECT_LT(err, 1e-13 * (fmax + 1e-12));
    // Negative control: the external force is not ignored.
    double dmax = 0.0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) dmax = std::max(dmax, std::abs(fe(i, k) - f1(i, k)));
    EXPECT_GT(dmax, 0.5e-12);

    // The POW exponent m != 2 (the kernel's std::pow path): still the gradient of the energy.
    st.mod.m = 3.0;
    const double e3 = fd_error(st, InPlane, 60);
    std::printf("[ measured ] POW exponent m = 3, in-plane: max |F_fd - F| / max |F| = %.2e\n", e3);
    EXPECT_LT(e3, 1e-6);
}
