// hemoscale — tests/verification/fluid/test_tube_convergence.cpp
/*! Tube Poiseuille flow at 10, 20 and 40 nodes across, under diffusive scaling (the CI part; the
 *  80-node point is test_tube_convergence_80, its own CTest entry, because it costs 16 times the
 *  other three together).
 *
 *  Requirement: with TRT (Lambda = 3/16, tau = 1 fixed, u_max ~ 1/N) the interpolated (Bouzidi) wall
 *  is second order. Its local orders are irregular (2.4, 1.6, then 3.6 to 80 nodes): the error's
 *  constant depends on how the circle cuts the lattice (the distribution of the wall distances q),
 *  which changes irregularly with N, and 10-80 nodes is not an asymptotic range in that sense. So
 *  the test asserts an envelope instead of a fitted order: e(N) (N/10)^2 stays within a factor 2
 *  over N = 10..40 (measured 1.31), which bounds the order between 10 and 40 nodes to 2 +- 0.5. The
 *  staircase (half-way) wall is first order in the wall position: its e(N) N/10 stays within a
 *  factor 2 (measured 1.5), and the second-order envelope rejects it (spread measured 2.8 > 2: the
 *  negative control of the envelope). Its flow-rate error at 40 nodes stays below 1 % (measured
 *  0.17 %; validation-data.md suggests 2 % for N >= 40; the staircase error is irregular in N,
 *  2, 1.6, 0.17, 0.7 % at 10, 20, 40, 80).
 */
#include "tube_poiseuille.hpp"

#include <gtest/gtest.h>

#include <cstdio>

using namespace hemoscale;
using namespace hemoscale::test;

namespace {

struct Errors {
    std::vector<double> bouzidi, staircase, flow_staircase;
};

Errors measure(const std::vector<double>& Ns, const char* csv_name)
{
    Errors e;
    FILE* csv = std::fopen(csv_name, "w"); // for tools/plot_convergence.py
    if (csv) std::fprintf(csv, "N,l2_bouzidi,l2_staircase,flow_bouzidi,flow_staircase\n");
    for (double N : Ns) {
        const TubeError b = tube_error(long(N), true), s = tube_error(long(N), false);
        e.bouzidi.push_back(b.l2);
        e.staircase.push_back(s.l2);
        e.flow_staircase.push_back(s.flow);
        std::printf("[ measured ] N = %3.0f  L2 error: bouzidi %.3e  staircase %.3e   flow-rate error: bouzidi %.3e  "
                    "staircase %.3e\n",
                    N, b.l2, s.l2, b.flow, s.flow);
        if (csv) std::fprintf(csv, "%.0f,%.6e,%.6e,%.6e,%.6e\n", N, b.l2, s.l2, b.flow, s.flow);
    }
    if (csv) std::fclose(csv);
    for (std::size_t i = 1; i < Ns.size(); ++i)
        std::printf("[ measured ] local order %.0f -> %.0f: bouzidi %.2f  staircase %.2f\n", Ns[i - 1], Ns[i],
                    std::log(e.bouzidi[i - 1] / e.bouzidi[i]) / std::log(Ns[i] / Ns[i - 1]),
                    std::log(e.staircase[i - 1] / e.staircase[i]) / std::log(Ns[i] / Ns[i - 1]));
    return e;
}

} // namespace

TEST(TubeConvergence, InterpolatedWallIsSecondOrderStaircaseFirstOrder)
{
    const std::vector<double> Ns{10, 20, 40};
    const Errors e = measure(Ns, "tube_convergence_coarse.csv");
    const double b2 = envelope_spread(Ns, e.bouzidi, 2.0), s1 = envelope_spread(Ns, e.staircase, 1.0),
                 s2 = envelope_spread(Ns, e.staircase, 2.0);
    std::printf("[ measured ] envelope spreads over N = 10..40: bouzidi (order 2) %.2f, staircase (order 1) %.2f, "
                "staircase (order 2) %.2f\n",
                b2, s1, s2);
    EXPECT_LT(b2, 2.0);  // second order within 2 +- 0.5 between 10 and 40 nodes
    EXPECT_LT(s1, 2.0);  // the staircase is first order
    EXPECT_GT(s2, 2.0);  // negative control: the second-order envelope rejects a first-order wall
    EXPECT_LT(e.flow_staircase[2], 0.01); // staircase flow rate at 40 nodes (bound in the header)
}
