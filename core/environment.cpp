// hemoscale — core/environment.cpp
#include "environment.hpp"

#include "log.hpp"

#include <Kokkos_Core.hpp>

#include <cstdlib>
#include <string>

namespace hemoscale {

Environment::Environment(int& argc, char**& argv, int threads)
{
    // Before any OpenMP runtime starts: without these Kokkos 3.x warns on every run.
    setenv("OMP_PROC_BIND", "spread", 0);
    setenv("OMP_PLACES", "threads", 0);
    int provided = 0;
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    log::set_rank(rank_);
#if KOKKOS_VERSION >= 30700
    Kokkos::InitializationSettings settings;
    if (threads > 0) settings.set_num_threads(threads);
    Kokkos::initialize(settings);
#else
    Kokkos::InitArguments args;
    if (threads > 0) args.num_threads = threads;
    Kokkos::initialize(args);
#endif
}

Environment::~Environment()
{
    Kokkos::finalize();
    int finalised = 0;
    MPI_Finalized(&finalised);
    if (!finalised) MPI_Finalize();
}

int Environment::threads() { return Kokkos::DefaultExecutionSpace::concurrency(); }

std::string Environment::backend()
{
#if defined(KOKKOS_ENABLE_OPENMP)
    if (std::is_same<Kokkos::DefaultExecutionSpace, Kokkos::OpenMP>::value) return "OpenMP";
#endif
    return "Serial";
}

std::string Environment::kokkos_version()
{
    const int v = KOKKOS_VERSION;
    return std::to_string(v / 10000) + "." + std::to_string((v / 100) % 100) + "." + std::to_string(v % 100);
}

} // namespace hemoscale
