// hemoscale — tests/unit/fluid_lbm/test_layout.cpp
// Requirement: the populations' stride (AALattice::padded) holds the padded slab and is an odd
// number of 64-byte lines, for slabs whose plain size is an even or odd number of lines. An even
// stride maps a node's 19 streams onto a few cache sets: measured 2026-12-18, the 30 um tube on
// 2 ranks (32 x 42 x 42 = 56448 nodes, 7056 lines) stepped in 1.25 ms against 0.75 ms with the odd
// stride (`hemoscale run` of the fluid alone, docs/performance.md). The speed is the bench's to
// show; this test keeps the layout rule from being lost. The state does not depend on the stride
// (tools/state_hashes.sh gave the same hashes for every bitwise deck before and after).
#include "modules/fluid_lbm/fluid_lbm.hpp"

#include <gtest/gtest.h>

using namespace hemoscale;
using namespace hemoscale::fluid_lbm;

TEST(LatticeLayout, PopulationStrideIsAnOddNumberOfCacheLines)
{
    // (nx, ny, nz) -> padded slab (nx + 2)(ny + 2)(nz + 2): 56448 nodes (7056 lines, even: padded),
    // 109368 (13671 lines, odd: kept), 130^3 (274625 lines, odd: kept), and an odd node count.
    const long sizes[][3] = {{30, 40, 40}, {60, 40, 40}, {128, 128, 128}, {9, 11, 13}};
    for (const auto& s : sizes) {
        const Domain d = Domain::make(Shape::Box, 1.0, s[0], s[1], s[2]);
        AALattice lat(d, 1.0);
        const long plain = (s[0] + 2) * (s[1] + 2) * (s[2] + 2);
        EXPECT_GE(lat.padded(), plain);
        EXPECT_LT(lat.padded(), plain + 16) << "at most a line to round up and one to make the count odd";
        EXPECT_EQ(lat.padded() % 8, 0) << "whole 64-byte lines";
        EXPECT_EQ((lat.padded() / 8) % 2, 1) << s[0] << " x " << s[1] << " x " << s[2] << ": an even count of lines";
    }
}
