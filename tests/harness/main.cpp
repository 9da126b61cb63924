// hemoscale — tests/harness/main.cpp: one GoogleTest main for every test binary (MPI + Kokkos).
#include "core/environment.hpp"
#include "core/log.hpp"

#include <gtest/gtest.h>

int main(int argc, char** argv)
{
    hemoscale::Environment env(argc, argv);
    hemoscale::log::set_quiet(true);
    ::testing::InitGoogleTest(&argc, argv);
    if (env.rank() != 0) {
        auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
        delete listeners.Release(listeners.default_result_printer());
    }
    const int rc = RUN_ALL_TESTS();
    int global = 0;
    MPI_Allreduce(&rc, &global, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return global;
}
