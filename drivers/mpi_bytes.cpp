// hemoscale — drivers/mpi_bytes.cpp
// PMPI wrappers (the MPI standard's profiling interface): the executable's MPI_X count the payload
// and call PMPI_X. Linked into the hemoscale executable only; the tests call MPI directly.
#include "mpi_bytes.hpp"

#include <mpi.h>

namespace {

long long g_sent = 0;

void add(int count, MPI_Datatype type)
{
    int size = 0;
    if (count > 0 && type != MPI_DATATYPE_NULL && PMPI_Type_size(type, &size) == MPI_SUCCESS)
        g_sent += (long long)(count) * size;
}

bool alone(MPI_Comm comm)
{
    int n = 1;
    PMPI_Comm_size(comm, &n);
    return n <= 1;
}

int rank_of(MPI_Comm comm)
{
    int r = 0;
    PMPI_Comm_rank(comm, &r);
    return r;
}

} // namespace

namespace hemoscale::mpi_bytes {
long long sent() { return g_sent; }
} // namespace hemoscale::mpi_bytes

extern "C" {

int MPI_Send(const void* buf, int count, MPI_Datatype type, int dest, int tag, MPI_Comm comm)
{
    if (dest != MPI_PROC_NULL && dest != rank_of(comm)) add(count, type);
    return PMPI_Send(buf, count, type, dest, tag, comm);
}

int MPI_Isend(const void* buf, int count, MPI_Datatype type, int dest, int tag, MPI_Comm comm, MPI_Request* req)
{
    if (dest != MPI_PROC_NULL && dest != rank_of(comm)) add(count, type);
    return PMPI_Isend(buf, count, type, dest, tag, comm, req);
}

int MPI_Sendrecv(const void* sbuf, int scount, MPI_Datatype stype, int dest, int stag, void* rbuf, int rcount,
                 MPI_Datatype rtype, int source, int rtag, MPI_Comm comm, MPI_Status* status)
{
    if (dest != MPI_PROC_NULL && dest != rank_of(comm)) add(scount, stype);
    return PMPI_Sendrecv(sbuf, scount, stype, dest, stag, rbuf, rcount, rtype, source, rtag, comm, status);
}

int MPI_Allreduce(const void* sbuf, void* rbuf, int count, MPI_Datatype type, MPI_Op op, MPI_Comm comm)
{
    if (!alone(comm)) add(count, type);
    return PMPI_Allreduce(sbuf, rbuf, count, type, op, comm);
}

int MPI_Reduce(const void* sbuf, void* rbuf, int count, MPI_Datatype type, MPI_Op op, int root, MPI_Comm comm)
{
    if (!alone(comm) && rank_of(comm) != root) add(count, type);
    return PMPI_Reduce(sbuf, rbuf, count, type, op, root, comm);
}

int MPI_Bcast(void* buf, int count, MPI_Datatype type, int root, MPI_Comm comm)
{
    if (!alone(comm) && rank_of(comm) == root) add(count, type);
    return PMPI_Bcast(buf, count, type, root, comm);
}

int MPI_Allgather(const void* sbuf, int scount, MPI_Datatype stype, void* rbuf, int rcount, MPI_Datatype rtype,
                  MPI_Comm comm)
{
    if (!alone(comm)) {
        if (sbuf == MPI_IN_PLACE) add(rcount, rtype);
        else add(scount, stype);
    }
    return PMPI_Allgather(sbuf, scount, stype, rbuf, rcount, rtype, comm);
}

int MPI_Allgatherv(const void* sbuf, int scount, MPI_Datatype stype, void* rbuf, const int* rcounts,
                   const int* displs, MPI_Datatype rtype, MPI_Comm comm)
{
    if (!alone(comm)) {
        if (sbuf == MPI_IN_PLACE) add(rcounts[rank_of(comm)], rtype);
        else add(scount, stype);
    }
    return PMPI_Allgatherv(sbuf, scount, stype, rbuf, rcounts, displs, rtype, comm);
}

int MPI_Gather(const void* sbuf, int scount, MPI_Datatype stype, void* rbuf, int rcount, MPI_Datatype rtype, int root,
               MPI_Comm comm)
{
    if (!alone(comm) && rank_of(comm) != root) add(scount, stype);
    return PMPI_Gather(sbuf, scount, stype, rbuf, rcount, rtype, root, comm);
}

int MPI_Gatherv(const void* sbuf, int scount, MPI_Datatype stype, void* rbuf, const int* rcounts, const int* displs,
                MPI_Datatype rtype, int root, MPI_Comm comm)
{
    if (!alone(comm) && rank_of(comm) != root) add(scount, stype);
    return PMPI_Gatherv(sbuf, scount, stype, rbuf, rcounts, displs, rtype, root, comm);
}

int MPI_Alltoallv(const void* sbuf, const int* scounts, const int* sdispls, MPI_Datatype stype, void* rbuf,
                  const int* rcounts, const int* rdispls, MPI_Datatype rtype, MPI_Comm comm)
{
    if (!alone(comm)) {
        int n = 1;
        PMPI_Comm_size(comm, &n);
        const int me = rank_of(comm);
        for (int r = 0; r < n; ++r)
            if (r != me) add(scounts[r], stype);
    }
    return PMPI_Alltoallv(sbuf, scounts, sdispls, stype, rbuf, rcounts, rdispls, rtype, comm);
}

} // extern "C"
