// hemoscale — core/environment.hpp
/// \file
/// \brief MPI and Kokkos start-up and shut-down (RAII), one per process.
#pragma once
#include <mpi.h>

#include <string>

namespace hemoscale {

class Environment {
public:
    /// Initialises MPI (threads: funneled) and Kokkos. `threads` <= 0 keeps Kokkos' default
    /// (OMP_NUM_THREADS or all cores). Sets OMP_PROC_BIND=spread and OMP_PLACES=threads when
    /// unset, which silences Kokkos 3.x's start-up warning and pins threads for stable timings.
    Environment(int& argc, char**& argv, int threads = -1);
    ~Environment();
    Environment(const Environment&) = delete;
    Environment& operator=(const Environment&) = delete;

    MPI_Comm comm() const { return MPI_COMM_WORLD; }
    int rank() const { return rank_; }
    int size() const { return size_; }
    static int threads();              ///< Kokkos' concurrency of the default execution space
    static std::string backend();      ///< "OpenMP" or "Serial"
    static std::string kokkos_version();

private:
    int rank_ = 0, size_ = 1;
};

} // namespace hemoscale
