// hemoscale — core/work_split.hpp
/// \file
/// \brief The even split by index of replicated items (cells) over the ranks: each rank evaluates
/// its share and the results are gathered in index order, so a result does not depend on the
/// rank count. One formula for every module that splits the same cells (membrane forces, contact
/// queries), so that their shares coincide.
#pragma once

#include <utility>

namespace hemoscale {

/// Items [first, second) of n that rank r of `ranks` takes: n r / ranks to n (r + 1) / ranks
/// (shares differ by at most one item; empty when n < ranks for some r).
inline std::pair<long, long> even_share(long n, int r, int ranks)
{
    return {n * r / ranks, n * (r + 1) / ranks};
}

} // namespace hemoscale
