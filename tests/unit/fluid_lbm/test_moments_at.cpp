// hemoscale — tests/unit/fluid_lbm/test_moments_at.cpp
// Requirement: the fluid's refresh at listed nodes (AALattice::macroscopic_at, used when the
// consumers of the velocity declare their nodes, core/lattice_map.hpp NodeList) gives bitwise the
// values of the full moments pass, after even and after odd steps, with a node force and at walls,
// and leaves the other nodes alone.
#include "modules/fluid_lbm/d3q19.hpp"
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;

TEST(MomentsAt, ListedNodesEqualTheFullPassBitwiseAtBothParities)
{
    const Domain d = Domain::make(Shape::Tube, 1.0, 12, 14, 14); // staircase wall: boundary rows too
    AALattice lat(d, 1.0);
    const auto n = lat.n();
    const long nodes = n[0] * n[1] * n[2];
    Kokkos::View<double* [3]> nf("nf", nodes);
    for (long c = 0; c < nodes; ++c) {
        nf(c, 0) = 1e-4 * std::sin(0.3 * c);
        nf(c, 1) = 2e-4 * std::cos(0.7 * c);
        nf(c, 2) = -1e-4;
    }
    Kokkos::View<long*> list("list", nodes);
    long m = 0;
    for (long c = 0; c < nodes; c += 3) list(m++) = c; // every third node, solid ones included
    const std::array<double, 3> bf{1e-5, 0, 0};
    double last = 0.0;
    for (int s = 0; s < 7; ++s) {
        lat.step(Collision::trt(0.9, 3.0 / 16.0), bf, nf);
        Kokkos::View<double*> rho("rho", nodes), u("u", 3 * nodes), rho2("rho2", nodes), u2("u2", 3 * nodes);
        Kokkos::deep_copy(rho2, -7.0);
        Kokkos::deep_copy(u2, -7.0);
        lat.macroscopic_at(bf, nf, rho2, u2, list, m);
        lat.macroscopic(bf, nf, rho, u);
        long diff = 0, untouched = 0;
        for (long t = 0; t < m; ++t) {
            const long c = list(t);
            diff += rho2(c) != rho(c);
            for (int dd = 0; dd < 3; ++dd) diff += u2(3 * c + dd) != u(3 * c + dd);
        }
        for (long c = 1; c < nodes; c += 3) untouched += rho2(c) == -7.0;
        EXPECT_EQ(diff, 0) << "after step " << s + 1 << (lat.steps() % 2 ? " (odd)" : " (even)");
        EXPECT_EQ(untouched, (nodes - 1) / 3 + ((nodes - 1) % 3 ? 1 : 0)) << "unlisted nodes were written";
        // Negative control: the flow accelerates, so a stale copy of the moments would differ.
        const long centre = (n[2] / 2 * n[1] + n[1] / 2) * n[0] + n[0] / 2;
        EXPECT_NE(u(3 * centre), last) << "the velocity did not change: the comparison is vacuous";
        last = u(3 * centre);
    }
}
