// hemoscale — drivers/bench.hpp
#pragma once
#include <mpi.h>

#include <string>

namespace hemoscale {

struct BenchOptions {
    std::string what;
    bool json = false;
    long box = 128;
    int repeats = 5;
    int steps = 20;
};

/// `hemoscale bench fluid`: STREAM-like triad bandwidth, then MLUPS of the fluid on a periodic
/// box and on the 20 um tube, best of `repeats`, with the roofline fraction at 304 B per node update.
int run_bench(const BenchOptions& o, MPI_Comm comm);

} // namespace hemoscale
