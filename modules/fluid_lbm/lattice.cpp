// hemoscale — modules/fluid_lbm/lattice.cpp
#include "lattice.hpp"
#include "core/hash.hpp"

#include "core/error.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <cstdlib>
#include <cstring>

namespace hemoscale::fluid_lbm {

namespace {

constexpr std::size_t huge_page = std::size_t(2) << 20;

/// Reads, collides and writes the nodes of whole x-rows (eqn:lb1 with Guo forcing).
/// Odd: the AA odd step (pull from neighbours, push to neighbours); else the local even step.
/// Boundary: rows that touch solid nodes take the bounce-back branches; bulk rows never do.
/// Rates: 0 the uniform Collision c; 1 (BGK) or 2 (TRT, Lambda fixed) per node from the viscosity
/// ratio [compact node], scaled_collision (evaluated here: cheaper than a table of rates, which costs
/// 16 B a node per step to read and 40 B a node to rebuild whenever cells move; docs/fluid.md).
template <bool Odd, bool Boundary, bool Field, bool Moving, int Rates = 0>
struct AAStep {
    PopView f;
    Kokkos::View<const std::uint8_t*, Kokkos::HostSpace> mask;
    Kokkos::View<const double*> uw; ///< wall velocity of solid nodes [padded][3] (Moving only)
    Kokkos::View<const long* [2]> rows;
    Kokkos::View<const double* [3]> nf;
    Kokkos::Array<long, Q> off;
    long nx, P, nodes;
    Collision c;
    double bfx, bfy, bfz;
    Kokkos::View<const double*> ratio;
    double tau = 1.0, lambda = 0.0;

    KOKKOS_INLINE_FUNCTION void operator()(const long r) const
    {
        const long base = rows(r, 0), cbase = rows(r, 1);
        double* const __restrict fp = f.data();
        const std::uint8_t* const __restrict m = mask.data();
        const double* const __restrict rp = ratio.data();
#pragma GCC ivdep
        for (long i = 0; i < nx; ++i) {
            const long x = base + i;
            if constexpr (Boundary)
                if (m[x]) continue;
            double fl[Q];
            for_each_q([&](auto qc) {
                constexpr int q = decltype(qc)::value;
                if constexpr (Odd && q != 0) {
                    const long src = x - off[q];
                    if (Boundary && m[src]) {
                        // half-way bounce-back; moving wall (eqn:fsi1): + 6 w_q rho0 e_q.u_w
                        fl[q] = fp[q * P + x];
                        if constexpr (Moving)
                            fl[q] += 6.0 * w[q] * (cx[q] * uw(3 * src) + cy[q] * uw(3 * src + 1) + cz[q] * uw(3 * src + 2));
                    } else {
                        fl[q] = fp[opposite(q) * P + src];
                    }
                } else {
                    fl[q] = fp[q * P + x];
                }
            });
            double fx = bfx, fy = bfy, fz = bfz;
            if constexpr (Field) {
                fx += nf(cbase + i, 0);
                fy += nf(cbase + i, 1);
                fz += nf(cbase + i, 2);
            }
            if constexpr (Rates == 0) {
                collide(fl, fx, fy, fz, c);
            } else if constexpr (Rates == 1) {
                collide(fl, fx, fy, fz, scaled_collision(tau, 0.0, rp[cbase + i]));
            } else {
                collide(fl, fx, fy, fz, scaled_collision(tau, lambda, rp[cbase + i]));
            }
            for_each_q([&](auto qc) {
                constexpr int q = decltype(qc)::value;
                if constexpr (Odd && q != 0) {
                    const long dst = x + off[q];
                    if (Boundary && m[dst]) {
                        // half-way bounce-back; moving wall (eqn:fsi1): - 6 w_q rho0 e_q.u_w
                        double v = fl[q];
                        if constexpr (Moving)
                            v -= 6.0 * w[q] * (cx[q] * uw(3 * dst) + cy[q] * uw(3 * dst + 1) + cz[q] * uw(3 * dst + 2));
                        fp[opposite(q) * P + x] = v;
                    } else {
                        fp[q * P + dst] = fl[q];
                    }
                } else {
                    fp[opposite(q) * P + x] = fl[q];
                }
            });
        }
    }
};

/// Density and half-force velocity of whole rows, for the current parity.
template <bool Odd>
struct AAMoments {
    PopView f;
    Kokkos::View<const std::uint8_t*, Kokkos::HostSpace> mask;
    Kokkos::View<const long* [2]> rows;
    Kokkos::View<const double* [3]> nf;
    Kokkos::Array<long, Q> off;
    long nx, P, nodes;
    bool field;
    double bfx, bfy, bfz;
    Kokkos::View<double*> rho, u;

    KOKKOS_INLINE_FUNCTION void operator()(const long r) const
    {
        const long base = rows(r, 0), cbase = rows(r, 1);
        for (long i = 0; i < nx; ++i) node(base + i, cbase + i);
    }

    /// Padded index x, compact index c.
    KOKKOS_INLINE_FUNCTION void node(const long x, const long c) const
    {
        {
            if (mask(x)) {
                rho(c) = 0.0;
                u(3 * c) = u(3 * c + 1) = u(3 * c + 2) = 0.0;
                return;
            }
            double fl[Q];
            for_each_q([&](auto qc) {
                constexpr int q = decltype(qc)::value;
                if constexpr (Odd && q != 0) {
                    const long src = x - off[q];
                    fl[q] = mask(src) ? f(q * P + x) : f(opposite(q) * P + src);
                } else {
                    fl[q] = f(q * P + x);
                }
            });
            double fx = bfx, fy = bfy, fz = bfz;
            if (field) {
                fx += nf(c, 0);
                fy += nf(c, 1);
                fz += nf(c, 2);
            }
            double r0, ux, uy, uz;
            moments(fl, fx, fy, fz, r0, ux, uy, uz);
            rho(c) = r0;
            u(3 * c) = ux;
            u(3 * c + 1) = uy;
            u(3 * c + 2) = uz;
        }
    }
};

/// The same values as AAMoments over whole rows, written for the vectoriser like AAStep (raw
/// pointers, the node force and the body force as separate terms, no runtime branch on the field):
/// bulk rows take the branch-free path. Per node the arithmetic is AAMoments::node's (bitwise).
template <bool Odd, bool Boundary, bool Field>
struct AAMomentRows {
    PopView f;
    Kokkos::View<const std::uint8_t*, Kokkos::HostSpace> mask;
    Kokkos::View<const long* [2]> rows;
    Kokkos::View<const double* [3]> nf;
    Kokkos::Array<long, Q> off;
    long nx, P;
    double bfx, bfy, bfz;
    Kokkos::View<double*> rho, u;

    KOKKOS_INLINE_FUNCTION void operator()(const long r) const
    {
        const long base = rows(r, 0), cbase = rows(r, 1);
        const double* const __restrict fp = f.data();
        const std::uint8_t* const __restrict m = mask.data();
        double* const __restrict rp = rho.data();
        double* const __restrict up = u.data();
#pragma GCC ivdep
        for (long i = 0; i < nx; ++i) {
            const long x = base + i, c = cbase + i;
            if constexpr (Boundary) {
                if (m[x]) {
                    rp[c] = 0.0;
                    up[3 * c] = up[3 * c + 1] = up[3 * c + 2] = 0.0;
                    continue;
                }
            }
            double fl[Q];
            for_each_q([&](auto qc) {
                constexpr int q = decltype(qc)::value;
                if constexpr (Odd && q != 0) {
                    const long src = x - off[q];
                    fl[q] = (Boundary && m[src]) ? fp[q * P + x] : fp[opposite(q) * P + src];
                } else {
                    fl[q] = fp[q * P + x];
                }
            });
            double fx = bfx, fy = bfy, fz = bfz;
            if constexpr (Field) {
                fx += nf(c, 0);
                fy += nf(c, 1);
                fz += nf(c, 2);
            }
            double r0, ux, uy, uz;
            moments(fl, fx, fy, fz, r0, ux, uy, uz);
            rp[c] = r0;
            up[3 * c] = ux;
            up[3 * c + 1] = uy;
            up[3 * c + 2] = uz;
        }
    }
};

} // namespace

AALattice::AALattice(const Domain& domain, double rho0, std::array<double, 3> u0, const SlabDecomposition* decomp)
    : n_(domain.nodes())
{
    decomp_ = decomp ? *decomp : SlabDecomposition(MPI_COMM_SELF, n_[0], 1);
    x0_ = decomp_.offset();
    n_[0] = decomp_.count();
    px_ = n_[0] + 2;
    py_ = n_[1] + 2;
    pz_ = n_[2] + 2;
    // The populations' stride: at least px py pz nodes, rounded to an odd number of 64-byte lines.
    // A stride of an even number of lines maps the 19 streams of a node onto few cache sets (2 or 4
    // of the L1's 64 when it is a multiple of 16 or 32 lines): measured, the 30 um tube on 2 ranks
    // (32 x 42 x 42 nodes per slab, 7056 lines) ran 1.25 ms per step, 0.78 ms with the odd stride.
    padded_ = (px_ * py_ * pz_ + 7) / 8 * 8;
    if ((padded_ / 8) % 2 == 0) padded_ += 8;
    for (int q = 0; q < Q; ++q) offset_[q] = cx[q] + px_ * (cy[q] + py_ * cz[q]);

    // 2 MiB-aligned, huge-page-advised population storage (38 streams strain the TLB).
    mem_bytes_ = (sizeof(double) * Q * padded_ + huge_page - 1) / huge_page * huge_page;
    mem_ = static_cast<double*>(std::aligned_alloc(huge_page, mem_bytes_));
    if (!mem_)
        throw Error("cannot allocate " + std::to_string(mem_bytes_ >> 20) +
                    " MiB for the lattice populations; reduce the domain or increase dx");
#ifdef MADV_HUGEPAGE
    madvise(mem_, mem_bytes_, MADV_HUGEPAGE);
#endif
    f_ = PopView(mem_, Q * padded_);

    // Mask over the padded slab from the global geometry: x wraps (the flow axis is periodic, and
    // the x-ghost planes are real planes of the neighbouring ranks); y and z wrap where periodic,
    // and are solid beyond a non-periodic face.
    mask_h_ = Kokkos::View<std::uint8_t*, Kokkos::HostSpace>("fluid_lbm::mask", padded_);
    const auto periodic = domain.periodic();
    const long NX = decomp_.nx_global();
    const std::array<long, 3> ng{NX, n_[1], n_[2]};
    auto global_solid = [&](long gi, long j, long k) {
        long c[3] = {(gi % NX + NX) % NX, j, k};
        for (int d = 1; d < 3; ++d)
            if (c[d] < 0 || c[d] >= ng[d]) {
                if (!periodic[d]) return true;
                c[d] = (c[d] + ng[d]) % ng[d];
            }
        return domain.solid(c[0], c[1], c[2]);
    };
    for (long k = -1; k <= n_[2]; ++k)
        for (long j = -1; j <= n_[1]; ++j)
            for (long i = -1; i <= n_[0]; ++i) {
                const bool sol = global_solid(x0_ + i, j, k);
                mask_h_(index(i, j, k)) = sol ? 1 : 0;
                if (!sol && i >= 0 && i < n_[0] && j >= 0 && j < n_[1] && k >= 0 && k < n_[2]) ++fluid_nodes_;
            }
    auto yz_inside = [&](long j, long k) { return j >= 0 && j < n_[1] && k >= 0 && k < n_[2]; };

    // y/z ghosts of the owned planes: (ghost, image) pairs for the fill, (ghost, image, slot)
    // triples for the fold; the writer of a folded slot may sit on an x-ghost plane (another rank).
    std::vector<std::array<long, 2>> pairs;
    std::vector<std::array<long, 3>> triples;
    for (long k = -1; k <= n_[2]; ++k)
        for (long j = -1; j <= n_[1]; ++j) {
            if (yz_inside(j, k)) continue;
            long c[2] = {j, k};
            bool imaged = true;
            for (int d = 0; d < 2; ++d)
                if (c[d] < 0 || c[d] >= n_[d + 1]) {
                    if (periodic[d + 1]) c[d] = (c[d] + n_[d + 1]) % n_[d + 1];
                    else imaged = false;
                }
            if (!imaged) continue;
            for (long i = 0; i < n_[0]; ++i) {
                const long g = index(i, j, k), p = index(i, c[0], c[1]);
                if (mask_h_(g)) continue;
                pairs.push_back({g, p});
                for (int q = 1; q < Q; ++q) {
                    const long wj = j - cy[q], wk = k - cz[q];
                    if (yz_inside(wj, wk) && !mask_h_(index(i - cx[q], wj, wk))) triples.push_back({g, p, q});
                }
            }
        }
    // x-ghost planes of solid nodes take their wall velocity from the owned plane at the same (j, k)
    // of a straight geometry; set_wall_velocity handles y/z images only (planar moving walls).
    ghost_pairs_ = Kokkos::View<long* [2]>("fluid_lbm::ghost_pairs", pairs.size());
    fold_triples_ = Kokkos::View<long* [3]>("fluid_lbm::fold_triples", triples.size());
    for (std::size_t t = 0; t < pairs.size(); ++t) {
        ghost_pairs_(t, 0) = pairs[t][0];
        ghost_pairs_(t, 1) = pairs[t][1];
    }
    for (std::size_t t = 0; t < triples.size(); ++t)
        for (int d = 0; d < 3; ++d) fold_triples_(t, d) = triples[t][d];

    // x-plane fold: slot q (with cx = -1 on the left ghost plane, +1 on the right one) of padded
    // node (j, k) of a ghost plane was written by the fluid node one plane inwards; the receiving
    // rank copies it into its own outermost plane where that node is fluid.
    const long plane = py_ * pz_;
    constexpr int slots_plus_list[5] = {1, 4, 5, 6, 7}, slots_minus_list[5] = {10, 13, 14, 15, 16};
    std::vector<std::array<long, 3>> xfold;
    for (long k = -1; k <= n_[2]; ++k)
        for (long j = -1; j <= n_[1]; ++j)
            for (int q = 1; q < Q; ++q) {
                if (cx[q] == 0) continue;
                const long wj = j - cy[q], wk = k - cz[q];
                if (!yz_inside(wj, wk)) continue;
                // Received on my last plane from the right rank's ghost plane -1 (cx = -1): the
                // writer is the right rank's plane 0, my ghost plane n; target my plane n-1.
                // Received on my plane 0 from the left rank's ghost plane n (cx = +1): writer at my ghost -1.
                const long wi = cx[q] < 0 ? n_[0] : -1, ti = cx[q] < 0 ? n_[0] - 1 : 0;
                if (mask_h_(index(wi, wj, wk)) || mask_h_(index(ti, j, k))) continue;
                long slot = 0; // position of q in the 5 packed slots of its sign
                const int* list = cx[q] < 0 ? slots_minus_list : slots_plus_list;
                while (list[slot] != q) ++slot;
                xfold.push_back({(j + 1) + py_ * (k + 1), long(q), slot});
            }
    xfold_ = Kokkos::View<long* [3]>("fluid_lbm::xfold", xfold.size());
    for (std::size_t t = 0; t < xfold.size(); ++t)
        for (int d = 0; d < 3; ++d) xfold_(t, d) = xfold[t][d];

    // Rows: bulk rows (every node fluid, no solid neighbour) take the branch-free path.
    std::vector<std::array<long, 2>> bulk, boundary;
    for (long k = 0; k < n_[2]; ++k)
        for (long j = 0; j < n_[1]; ++j) {
            bool any_fluid = false, clean = true;
            for (long i = 0; i < n_[0]; ++i) {
                const long x = index(i, j, k);
                if (mask_h_(x)) { clean = false; continue; }
                any_fluid = true;
                for (int q = 1; q < Q; ++q)
                    if (mask_h_(x + offset_[q])) clean = false;
            }
            if (!any_fluid) continue;
            (clean ? bulk : boundary).push_back({index(0, j, k), n_[0] * (j + n_[1] * k)});
        }
    auto to_view = [](const std::vector<std::array<long, 2>>& v, const char* label) {
        Kokkos::View<long* [2]> out(std::string(label), v.size());
        for (std::size_t t = 0; t < v.size(); ++t) {
            out(t, 0) = v[t][0];
            out(t, 1) = v[t][1];
        }
        return out;
    };
    rows_bulk_ = to_view(bulk, "fluid_lbm::bulk_rows");
    rows_boundary_ = to_view(boundary, "fluid_lbm::boundary_rows");
    xbuf_.assign(4 * 5 * std::size_t(plane), 0.0);
    initialise(rho0, u0);
}

AALattice::~AALattice() { std::free(mem_); }

double AALattice::bytes() const
{
    return double(mem_bytes_) + double(padded_) + 16.0 * double(rows_total()) + 16.0 * ghost_pairs_.extent(0) +
           24.0 * fold_triples_.extent(0);
}

std::vector<double> AALattice::pack_state() const
{
    std::vector<double> b(std::size_t(Q) * n_[0] * n_[1] * n_[2]);
    std::size_t t = 0;
    for (int q = 0; q < Q; ++q)
        for (long k = 0; k < n_[2]; ++k)
            for (long j = 0; j < n_[1]; ++j)
                for (long i = 0; i < n_[0]; ++i) b[t++] = f_(q * padded_ + index(i, j, k));
    return b;
}

void AALattice::unpack_state(const std::vector<double>& b)
{
    if (b.size() != std::size_t(Q) * n_[0] * n_[1] * n_[2]) throw Error("AALattice::unpack_state: wrong block size");
    ghosts_at_ = -1;
    std::size_t t = 0;
    for (int q = 0; q < Q; ++q)
        for (long k = 0; k < n_[2]; ++k)
            for (long j = 0; j < n_[1]; ++j)
                for (long i = 0; i < n_[0]; ++i) f_(q * padded_ + index(i, j, k)) = b[t++];
}

std::uint64_t AALattice::hash() const
{
    // One FNV-1a hash per owned x-plane, then a hash of the plane hashes in global plane order:
    // the same value for any number of ranks.
    std::vector<unsigned long long> planes(n_[0]);
    for (long i = 0; i < n_[0]; ++i) {
        Fnv1a h;
        for (long k = 0; k < n_[2]; ++k)
            for (long j = 0; j < n_[1]; ++j) {
                const long x = index(i, j, k);
                if (mask_h_(x)) continue;
                for (int q = 0; q < Q; ++q) h.add_bits(f_(q * padded_ + x));
            }
        planes[i] = h.value();
    }
    const auto all = decomp_.gather(planes);
    Fnv1a h;
    h.add(static_cast<std::uint64_t>(steps_));
    for (auto v : all) h.add(v);
    return h.value(); // meaningful on rank 0
}

void AALattice::initialise(double rho, std::array<double, 3> u)
{
    auto f = f_;
    auto mask = mask_h_;
    const long P = padded_;
    double feq[Q];
    for (int q = 0; q < Q; ++q) feq[q] = equilibrium(q, rho, u[0], u[1], u[2]);
    Kokkos::Array<double, Q> fe;
    for (int q = 0; q < Q; ++q) fe[q] = feq[q];
    // First touch with the compute loop's iteration order and schedule (rows, static).
    const long nx = n_[0];
    auto touch = [&](Kokkos::View<long* [2]> rows) {
        Kokkos::parallel_for(
            "fluid_lbm::AALattice::initialise", Kokkos::RangePolicy<ExecSpace>(0, rows.extent(0)),
            KOKKOS_LAMBDA(const long r) {
                const long base = rows(r, 0);
                for (long i = 0; i < nx; ++i)
                    for (int q = 0; q < Q; ++q) f(q * P + base + i) = mask(base + i) ? 0.0 : fe[q];
            });
    };
    touch(rows_bulk_);
    touch(rows_boundary_);
    // Everything else (solid nodes, every ghost): zero, then ghosts from their images. Ghost slots
    // that no exchange fills are never read, but they must not hold uninitialised memory.
    for (long x = 0; x < P; ++x) {
        const long i = x % px_ - 1, j = (x / px_) % py_ - 1, k = x / (px_ * py_) - 1;
        const bool owned = i >= 0 && i < n_[0] && j >= 0 && j < n_[1] && k >= 0 && k < n_[2];
        if (mask(x) || !owned)
            for (int q = 0; q < Q; ++q) f(q * P + x) = 0.0;
    }
    fill_ghosts();
    Kokkos::fence();
    steps_ = 0;
    ghosts_at_ = -1;
    links_ready_ = -1;
}

void AALattice::set_populations(long i, long j, long k, const double (&fin)[Q])
{
    if (steps_ % 2 != 0) throw Error("AALattice::set_populations needs the natural state (an even step count)");
    const long x = index(i, j, k);
    for (int q = 0; q < Q; ++q) f_(q * padded_ + x) = fin[q];
    ghosts_at_ = -1;
}

void AALattice::fill_ghosts()
{
    // 1. y/z ghosts of the owned planes from their images (local).
    auto f = f_;
    auto pairs = ghost_pairs_;
    const long P = padded_;
    Kokkos::parallel_for(
        "fluid_lbm::AALattice::fill_ghosts", Kokkos::RangePolicy<ExecSpace>(0, pairs.extent(0)),
        KOKKOS_LAMBDA(const long t) {
            const long g = pairs(t, 0), p = pairs(t, 1);
            for (int q = 0; q < Q; ++q) f(q * P + g) = f(q * P + p);
        });
    Kokkos::fence();
    // 2. x-ghost planes (with their y/z ghosts) from the neighbouring slabs: only the 5 slots the
    // outermost planes read from them (slots with cx = -1 on the left ghost plane, +1 on the right).
    const long plane = py_ * pz_, n = 5 * plane;
    double* to_left = xbuf_.data();
    double* to_right = to_left + n;
    double* from_left = to_right + n;
    double* from_right = from_left + n;
    pack_plane(0, +1, to_left);
    pack_plane(n_[0] - 1, -1, to_right);
    decomp_.exchange(to_left, to_right, from_left, from_right, n);
    unpack_plane(-1, -1, from_left);
    unpack_plane(n_[0], +1, from_right);
}

namespace {
constexpr int slots_plus[5] = {1, 4, 5, 6, 7};       // cx = +1
constexpr int slots_minus[5] = {10, 13, 14, 15, 16}; // cx = -1
} // namespace

void AALattice::pack_plane(long i, int sign, double* buf) const
{
    const long P = padded_, plane = py_ * pz_, px = px_;
    PopView f = f_;
    Kokkos::View<double*, Kokkos::HostSpace, Unmanaged> b(buf, 5 * plane);
    Kokkos::Array<int, 5> sl;
    for (int t = 0; t < 5; ++t) sl[t] = sign > 0 ? slots_plus[t] : slots_minus[t];
    Kokkos::parallel_for(
        "fluid_lbm::pack_plane", Kokkos::RangePolicy<ExecSpace>(0, plane), KOKKOS_LAMBDA(const long jk) {
            for (int t = 0; t < 5; ++t) b(t * plane + jk) = f(sl[t] * P + (i + 1) + px * jk);
        });
    Kokkos::fence();
}

void AALattice::unpack_plane(long i, int sign, const double* buf)
{
    const long P = padded_, plane = py_ * pz_, px = px_;
    PopView f = f_;
    Kokkos::View<const double*, Kokkos::HostSpace, Unmanaged> b(buf, 5 * plane);
    Kokkos::Array<int, 5> sl;
    for (int t = 0; t < 5; ++t) sl[t] = sign > 0 ? slots_plus[t] : slots_minus[t];
    Kokkos::parallel_for(
        "fluid_lbm::unpack_plane", Kokkos::RangePolicy<ExecSpace>(0, plane), KOKKOS_LAMBDA(const long jk) {
            for (int t = 0; t < 5; ++t) f(sl[t] * P + (i + 1) + px * jk) = b(t * plane + jk);
        });
    Kokkos::fence();
}

void AALattice::fold_ghosts()
{
    // 1. x: what streamed into my ghost planes goes to the neighbours' outermost planes
    // (slots with cx = -1 from the left ghost plane, +1 from the right one).
    const long P = padded_, plane = py_ * pz_, n = 5 * plane;
    double* to_left = xbuf_.data();
    double* to_right = to_left + n;
    double* from_left = to_right + n;
    double* from_right = from_left + n;
    pack_plane(-1, -1, to_left);
    pack_plane(n_[0], +1, to_right);
    decomp_.exchange(to_left, to_right, from_left, from_right, n);
    {
        auto f = f_;
        auto xf = xfold_;
        const long nx = n_[0], px = px_;
        Kokkos::View<const double*, Kokkos::HostSpace, Unmanaged> fl(from_left, n), fr(from_right, n);
        Kokkos::parallel_for(
            "fluid_lbm::xfold", Kokkos::RangePolicy<ExecSpace>(0, xf.extent(0)), KOKKOS_LAMBDA(const long t) {
                const long jk = xf(t, 0);
                const int q = int(xf(t, 1)), slot = int(xf(t, 2));
                // cx < 0: from the right rank's ghost plane -1 into my last plane; cx > 0: from the left one.
                const long i = cx[q] < 0 ? nx - 1 : 0;
                f(q * P + (i + 1) + px * jk) = cx[q] < 0 ? fr(slot * plane + jk) : fl(slot * plane + jk);
            });
        Kokkos::fence();
    }
    // 2. y/z: what streamed into the y/z ghosts of the owned planes goes to their images.
    auto f = f_;
    auto tr = fold_triples_;
    Kokkos::parallel_for(
        "fluid_lbm::AALattice::fold_ghosts", Kokkos::RangePolicy<ExecSpace>(0, tr.extent(0)),
        KOKKOS_LAMBDA(const long t) {
            const long q = tr(t, 2);
            f(q * P + tr(t, 1)) = f(q * P + tr(t, 0));
        });
}

namespace {
template <bool Odd, bool Boundary, bool Field, bool Moving, int Rates>
void launch(const char* label, const AAStep<Odd, Boundary, Field, Moving, Rates>& k)
{
    if (k.rows.extent(0) > 0) Kokkos::parallel_for(label, Kokkos::RangePolicy<ExecSpace>(0, k.rows.extent(0)), k);
}

struct StepArgs {
    PopView f;
    Kokkos::View<const std::uint8_t*, Kokkos::HostSpace> mask;
    Kokkos::View<const double*> uw;
    Kokkos::View<const long* [2]> bulk, boundary;
    Kokkos::View<const double* [3]> nf;
    Kokkos::Array<long, Q> off;
    long nx, P, nodes;
    Collision c;
    std::array<double, 3> bf;
    Kokkos::View<const double*> ratio;
    double tau, lambda;
};

template <bool Odd, bool Field, bool Moving, int Rates>
void launch_rows(const StepArgs& a)
{
    AAStep<Odd, false, Field, false, Rates> bulk{a.f,   a.mask,  {},      a.bulk,  a.nf, a.off, a.nx,    a.P,
                                                 a.nodes, a.c,   a.bf[0], a.bf[1], a.bf[2], a.ratio,
                                                 a.tau, a.lambda};
    launch(Odd ? "fluid_lbm::aa_odd_bulk" : "fluid_lbm::aa_even_bulk", bulk);
    AAStep<Odd, true, Field, Moving, Rates> bnd{a.f,   a.mask,  a.uw,    a.boundary, a.nf, a.off, a.nx,    a.P,
                                                a.nodes, a.c,   a.bf[0], a.bf[1],    a.bf[2], a.ratio,
                                                a.tau, a.lambda};
    launch(Odd ? "fluid_lbm::aa_odd_boundary" : "fluid_lbm::aa_even_boundary", bnd);
}

template <bool Odd, int Rates>
void launch_rates(const StepArgs& a, bool field, bool moving)
{
    if (field && moving) launch_rows<Odd, true, true, Rates>(a);
    else if (field) launch_rows<Odd, true, false, Rates>(a);
    else if (moving) launch_rows<Odd, false, true, Rates>(a);
    else launch_rows<Odd, false, false, Rates>(a);
}

template <bool Odd>
void launch_parity(const StepArgs& a, bool field, bool moving, int rates)
{
    if (rates == 1) launch_rates<Odd, 1>(a, field, moving);
    else if (rates == 2) launch_rates<Odd, 2>(a, field, moving);
    else launch_rates<Odd, 0>(a, field, moving);
}
} // namespace

void AALattice::step(const Collision& c, std::array<double, 3> bf, const Kokkos::View<double* [3]>& nf)
{
    const bool odd = steps_ % 2 != 0;
    Kokkos::Array<long, Q> off;
    for (int q = 0; q < Q; ++q) off[q] = offset_[q];
    int rates = 0; // uniform: exactly the code path without a viscosity field
    if (viscosity_) {
        check_viscosity(c);
        rates = visc_lambda_ > 0.0 ? 2 : 1;
    }
    const StepArgs a{f_, mask_h_, wall_u_, rows_bulk_, rows_boundary_, nf, off, n_[0], padded_,
                     n_[0] * n_[1] * n_[2], c, bf,
                     viscosity_ ? Kokkos::View<const double*>(viscosity_->ratio) : Kokkos::View<const double*>(),
                     visc_tau_, visc_lambda_};
    if (odd) fill_ghosts_once();
    prepare_links();
    apply_pending_surface();
    if (odd) launch_parity<true>(a, nf.extent(0) > 0, wall_u_.extent(0) > 0, rates);
    else launch_parity<false>(a, nf.extent(0) > 0, wall_u_.extent(0) > 0, rates);
    if (odd) fold_ghosts();
    apply_surface_links(odd);
    ++steps_;
}

namespace {
std::string num(double v)
{
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}
} // namespace

std::array<double, 2> AALattice::tau_bounds(double lambda)
{
    // Lower: omega_plus = 1/tau <= 1/0.51 = 1.96; closer to 2 the viscous (symmetric) modes are
    // damped by under 4 % a step and the collision loses stability at small Mach numbers.
    // Upper, TRT: the same bound on omega_minus, tau_minus - 1/2 = Lambda/(tau - 1/2) >= 0.01.
    // Upper, BGK: its half-way wall slip (16 Lambda - 3)/24 F/nu with Lambda = (tau - 1/2)^2 is
    // 4 F/nu at tau = 3, a hundred times that at tau = 1 (validation-data.md, half-way bounce-back).
    return {0.51, lambda > 0.0 ? 0.5 + lambda / 0.01 : 3.0};
}

void AALattice::set_viscosity(const NodeViscosity* v, double tau, double lambda)
{
    if (v && !(tau > 0.5)) throw Error("AALattice::set_viscosity: tau must exceed 1/2 (got " + std::to_string(tau) + ")");
    viscosity_ = v;
    visc_tau_ = tau;
    visc_lambda_ = lambda > 0.0 ? lambda : 0.0;
    visc_data_ = nullptr; // check at the next step
}

namespace {
/// The count of fluid nodes of whole rows whose ratio != 1 gives tau_n outside [lo, hi] (NaN fails
/// both comparisons, so it counts): branch-free, vectorised, reads the ratio only.
template <bool Boundary>
struct RatioCheck {
    Kokkos::View<const long* [2]> rows;
    Kokkos::View<const double*> ratio;
    Kokkos::View<const std::uint8_t*, Kokkos::HostSpace> mask;
    long nx;
    double tau, lo, hi;
    KOKKOS_INLINE_FUNCTION void operator()(const long r, long& bad) const
    {
        const long base = rows(r, 0), cbase = rows(r, 1);
        const double* const __restrict q = ratio.data() + cbase;
        const std::uint8_t* const __restrict s = mask.data() + base;
        long b = 0;
        for (long i = 0; i < nx; ++i) {
            const double t = scaled_tau(tau, q[i]);
            b += (q[i] != 1.0 && (!Boundary || s[i] == 0) && !(t >= lo && t <= hi)) ? 1 : 0;
        }
        bad += b;
    }
};
} // namespace

void AALattice::check_viscosity(const Collision& c)
{
    const Collision base = scaled_collision(visc_tau_, visc_lambda_, 1.0);
    if (base.omega_plus != c.omega_plus || base.omega_minus != c.omega_minus)
        throw Error("AALattice::step: the collision (omega_plus " + num(c.omega_plus) + ", omega_minus " +
                    num(c.omega_minus) + ") is not the one set_viscosity was given (tau " +
                    num(visc_tau_) + ", Lambda " + num(visc_lambda_) + ")");
    const NodeViscosity& v = *viscosity_;
    if (v.ratio.data() == visc_data_ && v.version == visc_version_) return;
    const long nodes = n_[0] * n_[1] * n_[2];
    if (long(v.ratio.extent(0)) != nodes)
        throw Error("per-node viscosity: the ratio view has " + std::to_string(v.ratio.extent(0)) +
                    " entries, the fluid's slab " + std::to_string(nodes) + " nodes (one per owned node, compact index)");
    const double tau = visc_tau_, lambda = visc_lambda_;
    const auto b = tau_bounds(lambda);
    long bad = 0;
    auto run = [&](auto kernel) {
        long n = 0;
        if (kernel.rows.extent(0) > 0)
            Kokkos::parallel_reduce("fluid_lbm::viscosity_check", Kokkos::RangePolicy<ExecSpace>(0, kernel.rows.extent(0)),
                                    kernel, n);
        bad += n;
    };
    run(RatioCheck<false>{rows_bulk_, v.ratio, mask_h_, n_[0], tau, b[0], b[1]});
    run(RatioCheck<true>{rows_boundary_, v.ratio, mask_h_, n_[0], tau, b[0], b[1]});
    if (bad > 0) {
        // The first offending fluid node in compact order (x fastest): the same on any thread count.
        const long nx = n_[0], ny = n_[1];
        for (long cc = 0; cc < nodes; ++cc) {
            const long i = cc % nx, j = (cc / nx) % ny, k = cc / (nx * ny);
            const double r = v.ratio(cc), t = scaled_tau(tau, r);
            if (r == 1.0 || mask_h_(index(i, j, k)) || (t >= b[0] && t <= b[1])) continue;
            const std::string where = "ratio " + num(r) + " at node (" + std::to_string(x0_ + i) + ", " +
                                      std::to_string(j) + ", " + std::to_string(k) + ") gives tau_n = " + num(t) +
                                      " (tau_n = 1/2 + ratio (tau - 1/2), fluid tau = " + num(tau) + "), ";
            if (!(t <= b[1]) && t == t)
                throw Error("per-node viscosity: " + where + "above the bound " + num(b[1]) +
                            (lambda > 0.0
                                 ? ": with Lambda fixed, omega_minus = 1/(1/2 + Lambda/(tau_n - 1/2)) would exceed 1.96 "
                                   "(the antisymmetric modes barely damped); lower the ratio or the fluid's tau"
                                 : ": BGK's half-way wall slip (16 Lambda - 3)/24 F/nu, Lambda = (tau_n - 1/2)^2, "
                                   "exceeds 4 F/nu; lower the ratio or the fluid's tau, or use collision: trt"));
            throw Error("per-node viscosity: " + where + "below the bound " + num(b[0]) +
                        ": omega_plus = 1/tau_n above 1.96 leaves the viscous modes damped by under 4 % a step and "
                        "the collision unstable; the ratio must be positive and finite, raise it or the fluid's tau");
        }
    }
    visc_data_ = v.ratio.data();
    visc_version_ = v.version;
}

void AALattice::set_wall_velocity(const std::function<std::array<double, 3>(long, long, long)>& u)
{
    wall_u_ = Kokkos::View<double*>("fluid_lbm::wall_velocity", 3 * padded_);
    const long NX = decomp_.nx_global();
    for (long k = -1; k <= n_[2]; ++k)
        for (long j = -1; j <= n_[1]; ++j)
            for (long i = -1; i <= n_[0]; ++i) {
                const long x = index(i, j, k);
                if (!mask_h_(x)) continue;
                const auto v = u(((x0_ + i) % NX + NX) % NX, j, k);
                for (int d = 0; d < 3; ++d) wall_u_(3 * x + d) = v[d];
            }
}

void AALattice::set_wall_links(const std::vector<WallLink>& links_in, bool mass_correction)
{
    mass_correction_ = mass_correction;
    // Group the links by node (stable), so each node's links are stored by one work item in order.
    std::vector<WallLink> links = links_in;
    std::stable_sort(links.begin(), links.end(), [](const WallLink& a, const WallLink& b) { return a.x < b.x; });
    const long n = static_cast<long>(links.size());
    link_x_ = Kokkos::View<long*>("fluid_lbm::link_x", n);
    link_q_ = Kokkos::View<int*>("fluid_lbm::link_q", n);
    link_qd_ = Kokkos::View<double*>("fluid_lbm::link_qd", n);
    link_tmp_ = Kokkos::View<double*>("fluid_lbm::link_tmp", n);
    long fallbacks = 0;
    for (long t = 0; t < n; ++t) {
        const auto& l = links[t];
        if (l.q < 1 || l.q >= Q || !(l.qd > 0.0 && l.qd <= 1.0))
            throw Error("AALattice::set_wall_links: bad link (direction " + std::to_string(l.q) + ", fraction " +
                        std::to_string(l.qd) + ")");
        if (mask_h_(l.x) || !mask_h_(l.x + offset_[l.q]))
            throw Error("AALattice::set_wall_links: a link must go from a fluid node to a solid node");
        link_x_(t) = l.x;
        link_q_(t) = l.q;
        // q < 1/2 needs the fluid node behind x; where it is solid, fall back to half-way (q = 1/2):
        // counted (wall_link_fallbacks(), reported by the module), not silent.
        const bool fallback = l.qd < 0.5 && mask_h_(l.x - offset_[l.q]);
        link_qd_(t) = fallback ? 0.5 : l.qd;
        if (fallback) ++fallbacks;
    }
    wall_link_fallbacks_ = fallbacks;
    std::vector<std::array<long, 2>> groups;
    for (long t = 0; t < n; ++t)
        if (t == 0 || links[t].x != links[t - 1].x) groups.push_back({t, t + 1});
        else groups.back()[1] = t + 1;
    link_nodes_ = Kokkos::View<long* [2]>("fluid_lbm::link_nodes", groups.size());
    for (std::size_t g = 0; g < groups.size(); ++g) {
        link_nodes_(g, 0) = groups[g][0];
        link_nodes_(g, 1) = groups[g][1];
    }
}

void AALattice::prepare_links()
{
    // The interpolated wall values replace the half-way ones once per step, before the step or
    // before moments are read, whichever comes first (not at step 0: nothing has streamed yet).
    if (link_x_.extent(0) == 0 || links_ready_ == steps_ || steps_ == 0) return;
    interpolate_links(steps_ % 2 != 0);
    links_ready_ = steps_;
    ghosts_at_ = -1; // owned populations changed after the last fill
}

void AALattice::interpolate_links(bool before_odd)
{
    // Bouzidi-Firdaouss-Lallemand linear interpolation for a link x -> x + e_q cut at fraction qd:
    //   qd < 1/2:  f_-q(x) = 2 qd f*_q(x) + (1 - 2 qd) f*_q(x - e_q)
    //   qd >= 1/2: f_-q(x) = f*_q(x)/(2 qd) + (2 qd - 1)/(2 qd) f*_-q(x)
    // A = f*_q(x) sits at (x, slot -q), where the result goes; B and C swap places with the parity.
    auto f = f_;
    auto lx = link_x_;
    auto lq = link_q_;
    auto lqd = link_qd_;
    auto tmp = link_tmp_;
    auto mask = mask_h_;
    Kokkos::Array<long, Q> off;
    for (int q = 0; q < Q; ++q) off[q] = offset_[q];
    const long P = padded_;
    const long n = lx.extent(0);
    Kokkos::parallel_for(
        "fluid_lbm::bouzidi", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long t) {
            const long x = lx(t);
            const int q = lq(t), o = opposite(q);
            const double qd = lqd(t);
            const double A = f(o * P + x);
            const long behind = x - off[q];
            // With a solid node behind x, the odd step bounced f*_-q(x) back into x's own slot q.
            const bool solid_behind = mask(behind) != 0;
            const double B = before_odd ? f(o * P + behind) : f(q * P + x);
            const double C = (before_odd || solid_behind) ? f(q * P + x) : f(o * P + behind);
            tmp(t) = qd < 0.5 ? 2.0 * qd * A + (1.0 - 2.0 * qd) * B : (A + (2.0 * qd - 1.0) * C) / (2.0 * qd);
        });
    // Store per node (links of a node are contiguous): the interpolated values, and, with the mass
    // correction, the mass they add or remove (value - half-way value) taken back from the node's
    // rest population, so the wall conserves mass exactly while momentum is interpolated.
    auto nodes = link_nodes_;
    const bool correct = mass_correction_;
    Kokkos::parallel_for(
        "fluid_lbm::bouzidi_store", Kokkos::RangePolicy<ExecSpace>(0, nodes.extent(0)),
        KOKKOS_LAMBDA(const long g) {
            const long first = nodes(g, 0), last = nodes(g, 1);
            const long x = lx(first);
            double dm = 0.0;
            for (long t = first; t < last; ++t) {
                const long slot = opposite(lq(t)) * P + x;
                dm += tmp(t) - f(slot);
                f(slot) = tmp(t);
            }
            if (correct) f(x) -= dm;
        });
}

void AALattice::macroscopic(std::array<double, 3> bf, const Kokkos::View<double* [3]>& nf, Kokkos::View<double*> rho,
                            Kokkos::View<double*> u, bool clear)
{
    const bool odd = steps_ % 2 != 0;
    if (odd) fill_ghosts_once();
    prepare_links();
    apply_pending_surface();
    Kokkos::Array<long, Q> off;
    for (int q = 0; q < Q; ++q) off[q] = offset_[q];
    // Solid rows are not in the row lists: clear everything first (unless the caller's views
    // already hold zeros there).
    if (clear) {
        Kokkos::deep_copy(rho, 0.0);
        Kokkos::deep_copy(u, 0.0);
    }
    auto launch_rows = [&](auto kernel) {
        if (kernel.rows.extent(0) > 0)
            Kokkos::parallel_for("fluid_lbm::moments", Kokkos::RangePolicy<ExecSpace>(0, kernel.rows.extent(0)), kernel);
    };
    auto both = [&](auto odd_c, auto field_c) {
        constexpr bool O = decltype(odd_c)::value, F = decltype(field_c)::value;
        launch_rows(AAMomentRows<O, false, F>{f_, mask_h_, rows_bulk_, nf, off, n_[0], padded_, bf[0], bf[1], bf[2], rho, u});
        launch_rows(AAMomentRows<O, true, F>{f_, mask_h_, rows_boundary_, nf, off, n_[0], padded_, bf[0], bf[1], bf[2], rho, u});
    };
    using T = std::true_type;
    using N = std::false_type;
    const bool field = nf.extent(0) > 0;
    if (odd && field) both(T{}, T{});
    else if (odd) both(T{}, N{});
    else if (field) both(N{}, T{});
    else both(N{}, N{});
    Kokkos::fence();
}

void AALattice::macroscopic_at(std::array<double, 3> bf, const Kokkos::View<double* [3]>& nf, Kokkos::View<double*> rho,
                               Kokkos::View<double*> u, const Kokkos::View<long*>& nodes, long count)
{
    const bool odd = steps_ % 2 != 0;
    if (odd) fill_ghosts_once();
    prepare_links();
    apply_pending_surface(); // as macroscopic(): the two must agree (the fluid switches between them)
    Kokkos::Array<long, Q> off;
    for (int q = 0; q < Q; ++q) off[q] = offset_[q];
    const long nc = n_[0] * n_[1] * n_[2], nx = n_[0], ny = n_[1], px = px_, py = py_;
    const Kokkos::View<const long* [2]> none;
    auto run = [&](auto kernel) {
        Kokkos::parallel_for("fluid_lbm::moments_at", Kokkos::RangePolicy<ExecSpace>(0, count), KOKKOS_LAMBDA(const long t) {
            // (Divisions here cost nothing measurable: a listed node waits on ~19 cache misses.)
            const long c = nodes(t), i = c % nx, j = (c / nx) % ny, k = c / (nx * ny);
            kernel.node((i + 1) + px * ((j + 1) + py * (k + 1)), c);
        });
    };
    if (odd)
        run(AAMoments<true>{f_, mask_h_, none, nf, off, nx, padded_, nc, nf.extent(0) > 0, bf[0], bf[1], bf[2], rho, u});
    else
        run(AAMoments<false>{f_, mask_h_, none, nf, off, nx, padded_, nc, nf.extent(0) > 0, bf[0], bf[1], bf[2], rho, u});
    Kokkos::fence();
}

} // namespace hemoscale::fluid_lbm
