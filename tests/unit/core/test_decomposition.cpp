// hemoscale — tests/unit/core/test_decomposition.cpp
// Requirement: SlabDecomposition's vector helpers (used by the particles and their coupler) give
// every rank the same concatenation in rank order, exchange variable-length buffers with the
// periodic neighbours, and sum vectors element-wise; on one rank they are plain copies. Runs on 1
// and (tests/extra.cmake) 2 ranks.
#include "core/decomposition.hpp"
#include "core/error.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

using namespace hemoscale;

TEST(Decomposition, GatherConcatenatesInRankOrder)
{
    const SlabDecomposition dec(MPI_COMM_WORLD, 16);
    // Rank r contributes r + 1 values r * 100 + k (different lengths per rank).
    std::vector<double> mine;
    std::vector<std::int64_t> ids;
    for (int k = 0; k <= dec.rank(); ++k) {
        mine.push_back(dec.rank() * 100.0 + k);
        ids.push_back(std::int64_t(dec.rank()) * 1000000000000LL + k); // beyond 32 bits
    }
    std::vector<double> expect;
    std::vector<std::int64_t> expect_ids;
    for (int r = 0; r < dec.size(); ++r)
        for (int k = 0; k <= r; ++k) {
            expect.push_back(r * 100.0 + k);
            expect_ids.push_back(std::int64_t(r) * 1000000000000LL + k);
        }
    EXPECT_EQ(dec.gather(mine, true), expect);
    EXPECT_EQ(dec.gather(ids, true), expect_ids);
    const auto root = dec.gather(mine, false);
    if (dec.rank() == 0)
        EXPECT_EQ(root, expect);
    else
        EXPECT_TRUE(root.empty());
}

TEST(Decomposition, VariableExchangeReachesThePeriodicNeighbours)
{
    const SlabDecomposition dec(MPI_COMM_WORLD, 16);
    // To the left: rank + 0.5 (one value); to the right: three values rank + 0.25.
    const std::vector<double> to_left{dec.rank() + 0.5}, to_right(3, dec.rank() + 0.25);
    std::vector<double> from_left, from_right;
    dec.exchange(to_left, to_right, from_left, from_right);
    // What comes from the right is what the right neighbour sent to its left, and vice versa.
    ASSERT_EQ(from_right.size(), 1u);
    EXPECT_EQ(from_right[0], dec.right() + 0.5);
    ASSERT_EQ(from_left.size(), 3u);
    for (double v : from_left) EXPECT_EQ(v, dec.left() + 0.25);
    // Empty buffers are allowed.
    std::vector<double> a, b;
    dec.exchange({}, {}, a, b);
    EXPECT_TRUE(a.empty());
    EXPECT_TRUE(b.empty());
}

TEST(Decomposition, VectorSumIsElementWise)
{
    const SlabDecomposition dec(MPI_COMM_WORLD, 16);
    std::vector<double> v{1.0, double(dec.rank()), 0.0};
    if (dec.rank() == 0) v[2] = 7.0; // one contributor: exact
    dec.sum(v.data(), long(v.size()));
    EXPECT_EQ(v[0], double(dec.size()));
    EXPECT_EQ(v[1], dec.size() * (dec.size() - 1) / 2.0);
    EXPECT_EQ(v[2], 7.0);
}

TEST(Decomposition, GatherByIdOrdersRecordsFromAllRanksById)
{
    // Rank r holds ids r, r + size, r + 2 size, ... in descending order, two contacts each with
    // the second key descending too: the gather returns ids ascending, then contacts ascending.
    const SlabDecomposition dec(MPI_COMM_WORLD, 16);
    const int W = 3;
    std::vector<double> mine;
    for (int t = 4; t >= 0; --t)
        for (int c = 1; c >= 0; --c) {
            const double id = dec.rank() + t * dec.size();
            mine.insert(mine.end(), {id, double(c), 10.0 * id + c});
        }
    for (const bool all : {true, false}) {
        const auto got = dec.gather_by_id(mine, W, all, 2);
        if (!all && dec.rank() != 0) {
            EXPECT_TRUE(got.empty());
            continue;
        }
        ASSERT_EQ(got.size(), std::size_t(W * 2 * 5 * dec.size()));
        for (std::size_t r = 0; r < got.size() / W; ++r) {
            EXPECT_EQ(got[W * r], double(r / 2)) << "record " << r;
            EXPECT_EQ(got[W * r + 1], double(r % 2)) << "record " << r;
            EXPECT_EQ(got[W * r + 2], 10.0 * double(r / 2) + double(r % 2)) << "record " << r; // payload travels along
        }
    }
    // A communicator-only caller gets the same.
    EXPECT_EQ(gather_by_id(MPI_COMM_WORLD, mine, W, true, 2), dec.gather_by_id(mine, W, true, 2));
    EXPECT_THROW(sort_records({1.0, 2.0}, 3), Error);
}
