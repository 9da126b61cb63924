// hemoscale — tests/unit/core/test_lattice_map.cpp
// Requirements (core/lattice_map.hpp): the kernels are partitions of unity with zero first
// moment (Peskin 2002, Roma et al. 1999: the conditions that make interpolation exact for linear
// fields and spreading conserve force and torque); interpolation and spreading are transposes,
// sum_p U(p).F_p = sum_n u(n).f(n), at walls too; the fluid receives sum_p W_p F_p (all of it
// away from walls); spreading is bitwise independent of the order the points come in, of stale
// earlier calls, and (run on 2 ranks by tests/extra.cmake) of the rank count.
#include "core/lattice_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace hemoscale;

namespace {

const MapKernel kernels[3] = {MapKernel::trilinear, MapKernel::peskin3, MapKernel::peskin4};

/// A channel-like lattice: x periodic (slabs), y bounded by solid planes j = 0 and ny - 1, z
/// periodic, plus a few solid nodes inside (a rough wall) so that stencils see staircases.
struct Scene {
    long nxg = 12, ny = 10, nz = 8;
    std::vector<unsigned char> solid_global; // [k][j][i]
    Scene()
    {
        solid_global.assign(nxg * ny * nz, 0);
        std::mt19937_64 g(7);
        for (long k = 0; k < nz; ++k)
            for (long j = 0; j < ny; ++j)
                for (long i = 0; i < nxg; ++i) {
                    const bool wall = j == 0 || j == ny - 1 || (j == 1 && g() % 3 == 0);
                    solid_global[(k * ny + j) * nxg + i] = wall ? 1 : 0;
                }
    }
    bool solid(long i, long j, long k) const { return solid_global[(k * ny + j) * nxg + i] != 0; }
    LatticeLayout layout(const SlabDecomposition& dec) const
    {
        LatticeLayout l;
        l.n = {dec.count(), ny, nz};
        l.nx_global = nxg;
        l.x_offset = dec.offset();
        l.periodic = {true, false, true};
        l.solid = MaskView("test::solid", l.nodes());
        for (long k = 0; k < nz; ++k)
            for (long j = 0; j < ny; ++j)
                for (long i = 0; i < l.n[0]; ++i) l.solid(l.index(i, j, k)) = solid(l.x_offset + i, j, k);
        return l;
    }
    /// A smooth-free random field, the same on every rank for a global node (seeded by it).
    double value(long gi, long j, long k, int d) const
    {
        std::mt19937_64 g(1000003 * ((k * ny + j) * nxg + gi) + d);
        return std::uniform_real_distribution<double>(-1.0, 1.0)(g);
    }
};

struct Points {
    Vec3View x, F;
    IdView id;
    long n = 0;
};

/// Random points over the fluid gap 0.2 <= y <= ny - 1.2 (stencils reach the walls), forces random.
Points make_points(const Scene& s, long n, unsigned seed)
{
    Points p;
    p.x = Vec3View("x", n);
    p.F = Vec3View("F", n);
    p.id = IdView("id", n);
    p.n = n;
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (long q = 0; q < n; ++q) {
        p.x(q, 0) = u(g) * s.nxg;
        p.x(q, 1) = 0.2 + u(g) * (s.ny - 1.4);
        p.x(q, 2) = u(g) * s.nz;
        for (int d = 0; d < 3; ++d) p.F(q, d) = 2.0 * u(g) - 1.0;
        p.id(q) = q;
    }
    return p;
}

/// The points of p whose plane floor(X) this rank owns (ascending id): distributed ownership.
Points owned(const Points& p, const SlabDecomposition& dec)
{
    std::vector<long> keep;
    for (long q = 0; q < p.n; ++q) {
        const long i = long(std::floor(p.x(q, 0)));
        if (i >= dec.offset() && i < dec.offset() + dec.count()) keep.push_back(q);
    }
    Points o;
    o.n = long(keep.size());
    o.x = Vec3View("x", o.n);
    o.F = Vec3View("F", o.n);
    o.id = IdView("id", o.n);
    for (long t = 0; t < o.n; ++t) {
        for (int d = 0; d < 3; ++d) {
            o.x(t, d) = p.x(keep[t], d);
            o.F(t, d) = p.F(keep[t], d);
        }
        o.id(t) = p.id(keep[t]);
    }
    return o;
}

/// sum of the 1-D weights and their first moment about X.
void moments(MapKernel k, double X, double& m0, double& m1, double& m2, double& wmin)
{
    double w[4];
    const long b = kernel1d::weights(k, X, w);
    m0 = m1 = m2 = 0.0;
    wmin = 1.0;
    for (int m = 0; m < kernel1d::support(k); ++m) {
        m0 += w[m];
        m1 += (X - double(b + m)) * w[m];
        m2 += w[m] * w[m];
        wmin = std::min(wmin, w[m]);
    }
}

} // namespace

TEST(LatticeMap, KernelsArePartitionsOfUnityWithZeroFirstMoment)
{
    std::mt19937_64 g(3);
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    for (const MapKernel k : kernels) {
        double worst0 = 0.0, worst1 = 0.0, s2min = 1.0, s2max = 0.0;
        for (int t = 0; t < 20000; ++t) {
            const double X = t < 4 ? 0.5 * t : u(g); // nodes and midpoints exactly, then random
            double m0, m1, m2, wmin;
            moments(k, X, m0, m1, m2, wmin);
            worst0 = std::max(worst0, std::abs(m0 - 1.0));
            worst1 = std::max(worst1, std::abs(m1));
            s2min = std::min(s2min, m2);
            s2max = std::max(s2max, m2);
            ASSERT_GE(wmin, -1e-15) << to_string(k) << " weight negative at X = " << X;
        }
        // Round-off of a few square roots and sums of O(1) terms.
        EXPECT_LT(worst0, 1e-14) << to_string(k);
        EXPECT_LT(worst1, 1e-14) << to_string(k);
        // Peskin's 4-point and Roma's 3-point kernels also have a constant sum of squares (3/8, 1/2):
        // the property that separates them from other kernels of the same support. The hat does not.
        if (k == MapKernel::peskin4) {
            EXPECT_NEAR(s2min, 3.0 / 8.0, 1e-14);
            EXPECT_NEAR(s2max, 3.0 / 8.0, 1e-14);
        }
        if (k == MapKernel::peskin3) {
            EXPECT_NEAR(s2min, 0.5, 1e-14);
            EXPECT_NEAR(s2max, 0.5, 1e-14);
        }
        if (k == MapKernel::trilinear) EXPECT_GT(s2max - s2min, 0.4); // 1/2 at a midpoint, 1 on a node
        std::printf("[ measured ] %s: |sum w - 1| <= %.1e, |sum (X - m) w| <= %.1e\n", to_string(k).c_str(), worst0,
                    worst1);
    }
    // Negative control: the 4-point kernel evaluated one node off (base + 1) has a first moment of -1.
    double w[4];
    const double X = 0.3;
    const long b = kernel1d::weights(MapKernel::peskin4, X, w) + 1;
    double m1 = 0.0;
    for (int m = 0; m < 4; ++m) m1 += (X - double(b + m)) * w[m];
    EXPECT_NEAR(m1, -1.0, 1e-14);
}

TEST(LatticeMap, InterpolationIsExactForLinearFieldsAwayFromWalls)
{
    // Partition of unity + zero first moment: a linear field u = a + B X is interpolated exactly.
    const Scene s;
    const SlabDecomposition dec(MPI_COMM_SELF, s.nxg, 1);
    LatticeLayout l = s.layout(dec);
    for (long c = 0; c < l.nodes(); ++c) l.solid(c) = 0; // no walls; y not periodic, so stay inside
    for (const MapKernel k : kernels) {
        LatticeMap map(l, dec, k);
        Vec3View u("u", l.nodes());
        for (long kk = 0; kk < s.nz; ++kk)
            for (long j = 0; j < s.ny; ++j)
                for (long i = 0; i < s.nxg; ++i) {
                    const long c = l.index(i, j, kk);
                    u(c, 0) = 0.5 + 0.1 * j;  // linear in y (not periodic)
                    u(c, 1) = -0.3 + 0.05 * j;
                    u(c, 2) = 1.0;
                }
        Vec3View x("x", 50), out("out", 50);
        std::mt19937_64 g(11);
        std::uniform_real_distribution<double> r(0.0, 1.0);
        for (long q = 0; q < 50; ++q) {
            x(q, 0) = r(g) * s.nxg;
            x(q, 1) = 2.0 + r(g) * (s.ny - 5.0); // the support stays inside 0 .. ny - 1
            x(q, 2) = r(g) * s.nz;
        }
        map.interpolate(u, x, 50, out, false);
        for (long q = 0; q < 50; ++q) {
            EXPECT_NEAR(out(q, 0), 0.5 + 0.1 * x(q, 1), 1e-13) << to_string(k);
            EXPECT_NEAR(out(q, 1), -0.3 + 0.05 * x(q, 1), 1e-13) << to_string(k);
            EXPECT_NEAR(out(q, 2), 1.0, 1e-13) << to_string(k);
        }
    }
}

TEST(LatticeMap, InterpolationAndSpreadingAreTransposesAtWalls)
{
    const Scene s;
    const SlabDecomposition dec(MPI_COMM_WORLD, s.nxg, 1);
    const LatticeLayout l = s.layout(dec);
    const Points all = make_points(s, 400, 5);
    const Points p = owned(all, dec);
    for (const MapKernel k : kernels) {
        LatticeMap map(l, dec, k);
        // u random on every node, solid ones included: the wall rule must ignore them.
        Vec3View u("u", l.nodes()), f("f", l.nodes()), U("U", p.n);
        for (long kk = 0; kk < s.nz; ++kk)
            for (long j = 0; j < s.ny; ++j)
                for (long i = 0; i < l.n[0]; ++i)
                    for (int d = 0; d < 3; ++d) u(l.index(i, j, kk), d) = s.value(l.x_offset + i, j, kk, d);
        map.interpolate(u, p.x, p.n, U, false);
        map.spread(p.x, p.F, p.id, p.n, true, f);
        double lhs = 0.0, rhs = 0.0, scale = 0.0, fsum[3] = {0, 0, 0}, solid_f = 0.0;
        for (long q = 0; q < p.n; ++q)
            for (int d = 0; d < 3; ++d) {
                lhs += U(q, d) * p.F(q, d);
                scale += std::abs(U(q, d) * p.F(q, d));
            }
        for (long c = 0; c < l.nodes(); ++c)
            for (int d = 0; d < 3; ++d) {
                rhs += u(c, d) * f(c, d);
                fsum[d] += f(c, d);
                if (l.solid(c)) solid_f += std::abs(f(c, d));
            }
        lhs = dec.sum(lhs);
        rhs = dec.sum(rhs);
        scale = dec.sum(scale);
        for (int d = 0; d < 3; ++d) fsum[d] = dec.sum(fsum[d]);
        EXPECT_EQ(dec.sum(solid_f), 0.0) << "solid nodes receive nothing";
        // Round-off: the same ~1e4 products summed in two orders.
        EXPECT_LT(std::abs(lhs - rhs), 1e-13 * scale) << to_string(k);
        // The fluid receives sum_p W_p F_p, W_p from the geometry (computed here, not by the map).
        double expect[3] = {0, 0, 0}, applied[3] = {0, 0, 0}, Wmin = 1.0;
        const int S = kernel1d::support(k);
        for (long q = 0; q < all.n; ++q) {
            double w[3][4];
            long b[3];
            for (int a = 0; a < 3; ++a) b[a] = kernel1d::weights(k, all.x(q, a), w[a]);
            double W = 0.0;
            for (int e = 0; e < S; ++e)
                for (int bb = 0; bb < S; ++bb)
                    for (int a = 0; a < S; ++a) {
                        const long i = ((b[0] + a) % s.nxg + s.nxg) % s.nxg, j = b[1] + bb,
                                   kk = ((b[2] + e) % s.nz + s.nz) % s.nz;
                        if (j < 0 || j >= s.ny || s.solid(i, j, kk)) continue;
                        W += w[0][a] * w[1][bb] * w[2][e];
                    }
            Wmin = std::min(Wmin, W);
            for (int d = 0; d < 3; ++d) {
                expect[d] += W * all.F(q, d);
                applied[d] += all.F(q, d);
            }
        }
        for (int d = 0; d < 3; ++d) EXPECT_NEAR(fsum[d], expect[d], 1e-12 * 400) << to_string(k);
        EXPECT_LT(Wmin, 0.9) << "the points must reach the walls";
        // Negative control: spreading renormalised over the fluid corners (F / W_p), the old rule,
        // breaks the identity by far more than round-off.
        Points pn = p;
        pn.F = Vec3View("Fn", p.n);
        for (long q = 0; q < p.n; ++q) {
            double w[3][4];
            long b[3];
            for (int a = 0; a < 3; ++a) b[a] = kernel1d::weights(k, p.x(q, a), w[a]);
            double W = 0.0;
            for (int e = 0; e < S; ++e)
                for (int bb = 0; bb < S; ++bb)
                    for (int a = 0; a < S; ++a) {
                        const long i = ((b[0] + a) % s.nxg + s.nxg) % s.nxg, j = b[1] + bb,
                                   kk = ((b[2] + e) % s.nz + s.nz) % s.nz;
                        if (j < 0 || j >= s.ny || s.solid(i, j, kk)) continue;
                        W += w[0][a] * w[1][bb] * w[2][e];
                    }
            for (int d = 0; d < 3; ++d) pn.F(q, d) = p.F(q, d) / W;
        }
        Vec3View fn("fn", l.nodes());
        LatticeMap map2(l, dec, k);
        map2.spread(pn.x, pn.F, pn.id, pn.n, true, fn);
        double rhs_n = 0.0;
        for (long c = 0; c < l.nodes(); ++c)
            for (int d = 0; d < 3; ++d) rhs_n += u(c, d) * fn(c, d);
        rhs_n = dec.sum(rhs_n);
        EXPECT_GT(std::abs(lhs - rhs_n), 1e-3 * scale) << to_string(k);
        if (dec.rank() == 0)
            std::printf("[ measured ] %s: |sum U.F - sum u.f| / sum |U.F| = %.1e (renormalised: %.1e); fluid gets "
                        "%.4f of the applied force\n",
                        to_string(k).c_str(), std::abs(lhs - rhs) / scale, std::abs(lhs - rhs_n) / scale,
                        expect[0] / applied[0]);
    }
}

TEST(LatticeMap, SpreadingIsBitwiseIndependentOfPointOrderRanksAndStaleCalls)
{
    const Scene s;
    const SlabDecomposition dec(MPI_COMM_WORLD, s.nxg, 1), self(MPI_COMM_SELF, s.nxg, 1);
    const Points all = make_points(s, 3000, 9); // ~60 entries per node: long runs to sort
    for (const MapKernel k : kernels) {
        // Reference: one rank, the whole lattice, points in id order.
        const LatticeLayout lref = s.layout(self);
        LatticeMap ref(lref, self, k);
        Vec3View fref("fref", lref.nodes());
        ref.spread(all.x, all.F, all.id, all.n, true, fref);
        // 1. Points in reverse order (ids descending): the key passes of the sort must restore the order.
        Points rev = make_points(s, 3000, 9);
        for (long q = 0; q < all.n; ++q) {
            for (int d = 0; d < 3; ++d) {
                rev.x(q, d) = all.x(all.n - 1 - q, d);
                rev.F(q, d) = all.F(all.n - 1 - q, d);
            }
            rev.id(q) = all.id(all.n - 1 - q);
        }
        LatticeMap m1(lref, self, k);
        Vec3View f1("f1", lref.nodes());
        // 2. A stale earlier call with other points on the same f: only its nodes are cleared.
        const Points other = make_points(s, 40, 77);
        m1.spread(other.x, other.F, other.id, other.n, true, f1);
        m1.spread(rev.x, rev.F, rev.id, rev.n, true, f1);
        long diff = 0;
        for (long c = 0; c < lref.nodes(); ++c)
            for (int d = 0; d < 3; ++d) diff += f1(c, d) != fref(c, d);
        EXPECT_EQ(diff, 0) << to_string(k) << ": reversed order / stale call changed the bits";
        EXPECT_LE(m1.touched(), lref.nodes());
        // 3. Distributed over this run's ranks: each rank's nodes equal the one-rank reference.
        const LatticeLayout l = s.layout(dec);
        LatticeMap md(l, dec, k);
        Vec3View fd("fd", l.nodes());
        const Points p = owned(all, dec);
        md.spread(p.x, p.F, p.id, p.n, true, fd);
        long rdiff = 0;
        for (long kk = 0; kk < s.nz; ++kk)
            for (long j = 0; j < s.ny; ++j)
                for (long i = 0; i < l.n[0]; ++i)
                    for (int d = 0; d < 3; ++d)
                        rdiff += fd(l.index(i, j, kk), d) != fref(lref.index(l.x_offset + i, j, kk), d);
        EXPECT_EQ(dec.sum(rdiff), 0L) << to_string(k) << ": " << dec.size() << " ranks differ from one";
        if (dec.size() > 1) EXPECT_GT(dec.sum(md.received()), 0L) << "nothing was routed: the test is vacuous";
        // 4. Replicated points (every rank holds all): the same bits.
        LatticeMap mr(l, dec, k);
        Vec3View fr("fr", l.nodes());
        mr.spread(all.x, all.F, all.id, all.n, false, fr);
        long pdiff = 0;
        for (long c = 0; c < l.nodes(); ++c)
            for (int d = 0; d < 3; ++d) pdiff += fr(c, d) != fd(c, d);
        EXPECT_EQ(dec.sum(pdiff), 0L) << to_string(k) << ": replicated differs from distributed";
    }
}

TEST(LatticeMap, GhostExchangeGivesTheNeighboursPlanes)
{
    const Scene s;
    const SlabDecomposition dec(MPI_COMM_WORLD, s.nxg, 2);
    const LatticeLayout l = s.layout(dec);
    LatticeMap map(l, dec, MapKernel::peskin4);
    Vec3View u("u", l.nodes());
    for (long kk = 0; kk < s.nz; ++kk)
        for (long j = 0; j < s.ny; ++j)
            for (long i = 0; i < l.n[0]; ++i)
                for (int d = 0; d < 3; ++d) u(l.index(i, j, kk), d) = s.value(l.x_offset + i, j, kk, d);
    Kokkos::View<double*> left, right;
    map.exchange_ghosts(u, 2, 2, left, right);
    const long plane = s.ny * s.nz;
    long bad = 0;
    for (int g = 0; g < 2; ++g)
        for (long kk = 0; kk < s.nz; ++kk)
            for (long j = 0; j < s.ny; ++j)
                for (int d = 0; d < 3; ++d) {
                    const long t = 3 * (g * plane + kk * s.ny + j) + d;
                    const long gl = ((l.x_offset - 2 + g) % s.nxg + s.nxg) % s.nxg;
                    const long gr = (l.x_offset + l.n[0] + g) % s.nxg;
                    bad += left(t) != s.value(gl, j, kk, d);
                    bad += right(t) != s.value(gr, j, kk, d);
                }
    EXPECT_EQ(dec.sum(bad), 0L);
}
