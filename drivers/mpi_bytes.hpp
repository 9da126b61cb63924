// hemoscale — drivers/mpi_bytes.hpp
// Bytes this rank hands to MPI to send (the benchmarks' "bytes each rank sends per step", issue 15),
// counted by PMPI wrappers in mpi_bytes.cpp: point-to-point and collective payloads, never the
// messages to itself. A collective counts the rank's own contribution (Allreduce: its vector;
// Allgather(v): its block; Bcast: the root's buffer once), not the algorithm's internal traffic.
#pragma once

namespace hemoscale::mpi_bytes {

/// Payload bytes sent by this rank since the start.
long long sent();

} // namespace hemoscale::mpi_bytes
