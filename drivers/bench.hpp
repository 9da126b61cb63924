// hemoscale — drivers/bench.hpp
#pragma once
#include <mpi.h>

#include <string>
#include <vector>

namespace hemoscale {

struct BenchOptions {
    std::string what;
    bool json = false;
    bool single = false;           ///< measure in this process only (at its thread count)
    std::vector<int> threads{1, 2}; ///< thread counts of the table (one child process each)
    long box = 128;
    int repeats = 5;
    int steps = 20;
    long particles = 0;            ///< bench particles: count (0: 1e4 and 1e5)
    std::vector<std::string> args; ///< bench membrane / contact: their positional numbers
};

/// A positional count of `hemoscale bench membrane|contact`: a whole number in [lo, hi], else an
/// Error naming the argument, the bound and an example.
long bench_count(const std::string& text, const std::string& what, long lo, long hi);

/// `hemoscale bench membrane [cells] [vertices] [evaluations] --threads n`: membrane force
/// evaluations per second in this process (docs/membrane.md).
int run_bench_membrane(const std::vector<std::string>& args);

/// `hemoscale bench membrane ...` without --threads: rounds of child processes
/// `<hemoscale> bench membrane ... --threads 1|2`, the 2-over-1 speed-up of each round.
int run_bench_membrane_table(const std::vector<std::string>& args, const std::string& hemoscale);

/// `hemoscale bench contact [evaluations] | hard [steps] [depth_kT]` (docs/contact.md).
int run_bench_contact(const std::vector<std::string>& args, MPI_Comm comm);

/// `hemoscale bench particles`: two-way coupled particles (1e4 and 1e5, or `particles`) on a box^3
/// fluid (--size), in this process: per-phase times, spreading and interpolation per particle, and
/// the coupled fluid step against the same fluid without particles, all in one run.
int run_bench_particles(const BenchOptions& o, MPI_Comm comm);

/// `hemoscale bench cells [both|hct20|tube25] [vertices]`: red blood cells coupled to the fluid by
/// the link bounce-back in a tube, per-phase times beside the same lattice without cells, in this
/// process (docs/performance.md, "Coupled cells").
int run_bench_cells(const BenchOptions& o, MPI_Comm comm);

/// STREAM triad a = b + s c over 3 x 2^26 doubles per rank, every rank of `comm` at once (barrier
/// before each repeat, the time of the slowest rank): the memory bandwidth they share, in B/s, best
/// of `repeats`; bytes counted the STREAM way (24 per element).
double triad_bandwidth(MPI_Comm comm, int repeats);

/// `hemoscale bench fluid`: STREAM-like triad bandwidth, then MLUPS of the fluid on a periodic
/// box and on the 20 um tube, best of `repeats`, with the roofline fraction at 304 B per node update.
int run_bench(const BenchOptions& o, MPI_Comm comm);

/// The table over thread counts: runs `exe bench <what> --single --json --threads N` for each N
/// (before MPI and Kokkos start in this process) and prints the figures side by side.
int run_bench_table(const BenchOptions& o, const std::string& exe);

} // namespace hemoscale
