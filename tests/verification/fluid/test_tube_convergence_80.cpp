// hemoscale — tests/verification/fluid/test_tube_convergence_80.cpp
/*! Tube Poiseuille flow at 10, 20, 40 and 80 nodes across (the 80-node point costs 16 times the
 *  other three together: 25-290 s on the shared 2-core machine; its own CTest entry with its own
 *  timeout, tests/extra.cmake). Same set-up as test_tube_convergence.
 *
 *  Requirements over N = 10..80 (a factor 8): the interpolated wall's e(N) (N/10)^2 within a factor 4
 *  (measured 3.0; bounds the order between any two resolutions N1 < N2 to 2 +- ln 4/ln(N2/N1),
 *  end to end 2 +- 0.67; its local orders are irregular, 2.4, 1.6, 3.6, for the reason in
 *  test_tube_convergence), and its least-squares order >= 1.8 (the bound; 2.44); the
 *  staircase's e(N) N/10 within a factor 4 (1.75) and its least-squares order in (0.6, 1.4)
 *  (first order in the wall position; 0.96), its second-order envelope spread > 4 (10: the negative
 *  control); at 80 nodes the interpolated wall is the more accurate.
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

TEST(TubeConvergence, To80NodesInterpolatedSecondOrderStaircaseFirstOrder)
{
    const std::vector<double> Ns{10, 20, 40, 80};
    const Errors e = measure(Ns, "tube_convergence.csv");
    const double b2 = envelope_spread(Ns, e.bouzidi, 2.0), s1 = envelope_spread(Ns, e.staircase, 1.0),
                 s2 = envelope_spread(Ns, e.staircase, 2.0);
    const double ob = observed_order(Ns, e.bouzidi), os = observed_order(Ns, e.staircase);
    std::printf("[ measured ] envelope spreads over N = 10..80: bouzidi (order 2) %.2f, staircase (order 1) %.2f, "
                "staircase (order 2) %.2f; least-squares orders: bouzidi %.2f, staircase %.2f\n",
                b2, s1, s2, ob, os);
    EXPECT_LT(b2, 4.0);
    EXPECT_GE(ob, 1.8);
    EXPECT_LT(s1, 4.0);
    EXPECT_GT(os, 0.6);
    EXPECT_LT(os, 1.4);
    EXPECT_GT(s2, 4.0); // negative control
    EXPECT_LT(e.bouzidi.back(), e.staircase.back());
}
