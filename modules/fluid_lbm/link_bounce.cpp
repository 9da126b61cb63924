// hemoscale — modules/fluid_lbm/link_bounce.cpp
/// \file
/// \brief Half-way bounce-back on the links of a moving surface between two fluid nodes (the paper's
/// eqn:fsi1) and the momentum exchanged on each link (eqn:fsi2), in both AA parities.
///
/// A link (x, q) is cut by the surface; both x and x + c_q are fluid. Instead of streaming across,
/// the population leaving x along q comes back to x:
///   f_opp(q)(x, t+1) = f*_q(x, t) - 6 w_q rho0 c_q.u_w,   momentum(l) = c_q (f*_q + f_opp(q)(x, t+1)).
/// The fluid loses exactly momentum(l) on each link (what left as c_q f*_q returns as -c_q f_opp(q)),
/// so the surface gains it. With the reverse link (x + c_q, opp q) at the same u_w the pair
/// conserves mass exactly (the two wall terms cancel).
///
/// Where the values sit in the AA layout (see lattice.hpp), applied at the end of the step:
///   after an odd step (natural state): f*_q(x) was pushed to slot q at x + c_q (a ghost node holds
///     it too, as folds only read ghosts); the result goes to slot opp(q) at x (own).
///   after an even step (swapped state): f*_q(x) is in slot opp(q) at x (own); the next odd step at x
///     pulls f_opp(q) from slot q at x + c_q, so the result goes there, or to its periodic image on
///     this rank; an x-ghost of another rank's plane is written after every fill_ghosts until that
///     odd step (pending), since the fill would overwrite it.
/// Every value is read before any is written (two passes): a link's destination is its reverse
/// link's source.
///
/// Interpolated (qd-using) variant, linear BFL (Bouzidi, Firdaouss & Lallemand 2001) with the
/// moving-wall term (Lallemand & Luo 2003), A = f*_q(x), B = f*_q(x - c_q), C = f*_opp(q)(x):
///   qd <  1/2: f_opp(q)(x, t+1) = 2 qd A + (1 - 2 qd) B - 6 w_q c_q.u_w
///   qd >= 1/2: f_opp(q)(x, t+1) = (A + (2 qd - 1) C - 6 w_q c_q.u_w) / (2 qd)
/// B needs x - c_q fluid and on the same side ((x, opp q) not a link); otherwise half-way.
/// Where they sit: after an odd step B is slot q at x and C slot opp(q) at x - c_q (pushed there;
/// slot q at x if x - c_q is solid); after an even step B is slot opp(q) at x - c_q (or its image;
/// on another rank's x-ghost plane after a ghost fill) and C slot q at x. The momentum formula is unchanged:
/// the fluid still loses exactly c_q (A + f_opp(q)(t+1)) on the link.
#include "lattice.hpp"

#include "core/error.hpp"

namespace hemoscale::fluid_lbm {

void AALattice::apply_surface_links(bool after_odd)
{
    pending_dst_ = Kokkos::View<long*>();
    pending_val_ = Kokkos::View<double*>();
    pending_step_ = -1;
    LinkSet* L = surface_links_;
    surface_applied_n_ = L ? L->n : 0;
    surface_applied_step_ = steps_;
    if (!L || L->n == 0) return;
    const long n = L->n;
    if (long(L->node.extent(0)) < n || long(L->q.extent(0)) < n || long(L->uw.extent(0)) < n ||
        long(L->momentum.extent(0)) < n)
        throw Error("fluid_lbm: the surface link set holds fewer entries than its count n = " + std::to_string(n));
    const long n0 = n_[0], n1 = n_[1], n2 = n_[2], nodes = n0 * n1 * n2;
    if (long(surface_val_.extent(0)) < n) {
        surface_val_ = Kokkos::View<double*>("fluid_lbm::surface_val", n);
        surface_dst_ = Kokkos::View<long*>("fluid_lbm::surface_dst", n);
        surface_dm_ = Kokkos::View<double*>("fluid_lbm::surface_dm", n);
        surface_cw_ = Kokkos::View<double*>("fluid_lbm::surface_cw", n);
        surface_pidx_ = Kokkos::View<long*>("fluid_lbm::surface_pidx", n);
        // Per-link addresses, recomputed only for a link whose (node, q) changed: a reused link set
        // (update_interval) then costs no index divisions and no mask lookups per step.
        surface_node_ = Kokkos::View<long*>(Kokkos::view_alloc("fluid_lbm::surface_node", Kokkos::WithoutInitializing), n);
        surface_q_ = Kokkos::View<int*>(Kokkos::view_alloc("fluid_lbm::surface_q", Kokkos::WithoutInitializing), n);
        surface_x_ = Kokkos::View<long*>(Kokkos::view_alloc("fluid_lbm::surface_x", Kokkos::WithoutInitializing), n);
        surface_de_ = Kokkos::View<long*>(Kokkos::view_alloc("fluid_lbm::surface_de", Kokkos::WithoutInitializing), n);
        Kokkos::deep_copy(surface_q_, -1); // no cached link (q = -1 matches none)
    }
    const bool interp = surface_interpolated_ || L->interpolated;
    // After an even step an interpolated link may need B = slot opp(q) at x - c_q on an x-ghost
    // plane (another rank's node): one of the 5 slots fill_ghosts exchanges (cx(opp q) points back
    // into the ghost plane), so a fill now makes it the neighbour's current value, as on one rank.
    if (interp && !after_odd && decomp_.size() > 1) {
        fill_ghosts();
        ghosts_at_ = -1; // the links below write owned slots
    }
    if (interp) {
        if (long(L->qd.extent(0)) < n) throw Error("fluid_lbm: the surface link set has no fractions qd");
        for (long l = 0; l < n; ++l) {
            if (!(L->qd(l) >= 0.0 && L->qd(l) <= 1.0))
                throw Error("fluid_lbm: surface link " + std::to_string(l) + " has fraction qd = " +
                            std::to_string(L->qd(l)) + " outside [0, 1]");
            if (l > 0 && !(L->node(l - 1) < L->node(l) || (L->node(l - 1) == L->node(l) && L->q(l - 1) < L->q(l))))
                throw Error("fluid_lbm: interpolated surface links must be sorted by (node, q), strictly");
        }
    }
    auto f = f_;
    auto node = L->node;
    auto lq = L->q;
    auto uw = L->uw;
    auto mom = L->momentum;
    auto val = surface_val_;
    auto dst = surface_dst_;
    auto dm = surface_dm_;
    auto cw = surface_cw_;
    auto lqd = L->qd;
    auto mask = mask_h_;
    Kokkos::Array<long, Q> off;
    for (int q = 0; q < Q; ++q) off[q] = offset_[q];
    const long P = padded_, px = px_, py = py_;
    const bool one_rank = decomp_.size() == 1;
    const auto cn = surface_node_;
    const auto cq = surface_q_;
    const auto cxv = surface_x_;
    const auto cde = surface_de_;
    long first = n;
    // Validated as the addresses are computed (links come from another module): the first bad link
    // (lowest index) is named below, before anything is written to f (the good links' momentum,
    // values and destinations of this pass are then written, and discarded with the error).
    Kokkos::parallel_reduce(
        "fluid_lbm::surface_links", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long l, long& bad_first) {
            const long c = node(l);
            const int q = lq(l);
            // the range on every link (no division): a bad entry never matches a cached one
            if (c < 0 || c >= nodes || q < 1 || q >= Q) {
                if (l < bad_first) bad_first = l;
                return;
            }
            if (c != cn(l) || q != cq(l)) {
                const long i = c % n0, j = (c / n0) % n1, k = c / (n0 * n1);
                const long xx = (i + 1) + px * ((j + 1) + py * (k + 1));
                if (mask(xx) || mask(xx + off[q])) {
                    if (l < bad_first) bad_first = l;
                    return;
                }
                // after an even step the value goes to slot q at x + c_q, or at its image on this
                // rank; -1 - slot: an x-ghost of a neighbour
                long yi = i + cx[q], yj = j + cy[q], yk = k + cz[q];
                yj = (yj + n1) % n1; // a fluid ghost across y or z is a periodic image
                yk = (yk + n2) % n2;
                bool ghost_x = false;
                if (yi < 0 || yi >= n0) {
                    if (one_rank) yi = (yi + n0) % n0;
                    else ghost_x = true;
                }
                cxv(l) = xx;
                cde(l) = ghost_x ? -1 - (q * P + xx + off[q]) : q * P + ((yi + 1) + px * ((yj + 1) + py * (yk + 1)));
                cn(l) = c;
                cq(l) = q;
            }
            const int o = opposite(q);
            const long x = cxv(l);
            const long y = x + off[q];
            double fs;
            long d;
            if (after_odd) {
                fs = f(q * P + y);
                d = o * P + x;
            } else {
                fs = f(o * P + x);
                d = cde(l);
            }
            const double eu = cx[q] * uw(l, 0) + cy[q] * uw(l, 1) + cz[q] * uw(l, 2);
            const double hw = fs - 6.0 * w[q] * eu; // eqn:fsi1 with rho0 = 1 (half-way)
            double v = hw;
            double cwl = 1.0;
            if (interp) {
                const long i = c % n0, j = (c / n0) % n1, k = c / (n0 * n1);
                const double qd = lqd(l);
                const long b = x - off[q];
                if (qd >= 0.5) {
                    const double C = after_odd ? (mask(b) ? f(q * P + x) : f(o * P + b)) : f(q * P + x);
                    v = (fs + (2.0 * qd - 1.0) * C - 6.0 * w[q] * eu) / (2.0 * qd);
                    cwl = 1.0 / (2.0 * qd);
                } else if (!mask(b)) {
                    // (x, opp q) a link: x - c_q is across the surface (links sorted by node, q)
                    long lo = 0, hi = n;
                    while (lo < hi) {
                        const long mid = (lo + hi) / 2;
                        if (node(mid) < c || (node(mid) == c && lq(mid) < o)) lo = mid + 1;
                        else hi = mid;
                    }
                    const bool across = lo < n && node(lo) == c && lq(lo) == o;
                    long bi = i - cx[q];
                    const bool bx_ghost = bi < 0 || bi >= n0;
                    if (!across) {
                        double B;
                        if (after_odd) {
                            B = f(q * P + x);
                        } else if (bx_ghost && !one_rank) {
                            // the x-ghost plane (with its y/z ghosts), filled just above
                            B = f(o * P + b);
                        } else {
                            bi = (bi + n0) % n0;
                            const long bj = (j - cy[q] + n1) % n1, bk = (k - cz[q] + n2) % n2;
                            B = f(o * P + ((bi + 1) + px * ((bj + 1) + py * (bk + 1))));
                        }
                        v = 2.0 * qd * fs + (1.0 - 2.0 * qd) * B - 6.0 * w[q] * eu;
                    }
                }
            }
            if (interp) { // half-way: cw = 1, dm = 0 (correct_surface_links reads them only when interp)
                dm(l) = v - hw;
                cw(l) = cwl;
            }
            val(l) = v;
            dst(l) = d;
            const double s = fs + v; // eqn:fsi2: 2 e_q (f*_q - 3 w_q rho0 e_q.u_w)
            mom(l, 0) = cx[q] * s;
            mom(l, 1) = cy[q] * s;
            mom(l, 2) = cz[q] * s;
        },
        Kokkos::Min<long>(first));
    Kokkos::fence();
    if (first < n) {
        const long l = first, c = L->node(l);
        const int q = L->q(l);
        if (c < 0 || c >= nodes || q < 1 || q >= Q)
            throw Error("fluid_lbm: surface link " + std::to_string(l) + " has node " + std::to_string(c) +
                        " (bound [0, " + std::to_string(nodes) + ")) or direction " + std::to_string(q) +
                        " (bound [1, 18]); the coupler built a wrong link set");
        throw Error("fluid_lbm: surface link " + std::to_string(l) + " (node " + std::to_string(c) + ", direction " +
                    std::to_string(q) + ") touches a solid node; surface links join two fluid nodes (walls use the mask)");
    }
    Kokkos::parallel_for(
        "fluid_lbm::surface_links_store", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long l) {
            if (dst(l) >= 0) f(dst(l)) = val(l);
        });
    Kokkos::fence();
    if (interp) {
        // mass correction at each link's node (its links are contiguous), summed in link order,
        // taken from the rest population: zero momentum, so the momentum accounting is unchanged
        for (long l = 0; l < n;) {
            const long c = L->node(l);
            double s = 0.0;
            for (; l < n && L->node(l) == c; ++l) s += surface_dm_(l);
            f_(index(c % n0, (c / n0) % n1, c / (n0 * n1))) -= s;
        }
    }
    // Pending destinations (x-ghosts of a neighbour) exist only after an even step on several ranks;
    // correct_surface_links reads pidx only where dst < 0.
    if (after_odd || one_rank) return;
    long np = 0;
    {
        const auto pidx = surface_pidx_;
        Kokkos::parallel_reduce(
            "fluid_lbm::surface_links_pending", Kokkos::RangePolicy<ExecSpace>(0, n),
            KOKKOS_LAMBDA(const long l, long& c) {
                pidx(l) = -1;
                c += dst(l) < 0 ? 1 : 0;
            },
            np);
    }
    if (np == 0) return;
    pending_dst_ = Kokkos::View<long*>("fluid_lbm::pending_dst", np);
    pending_val_ = Kokkos::View<double*>("fluid_lbm::pending_val", np);
    np = 0;
    for (long l = 0; l < n; ++l)
        if (surface_dst_(l) < 0) {
            pending_dst_(np) = -1 - surface_dst_(l);
            surface_pidx_(l) = np;
            pending_val_(np++) = surface_val_(l);
        }
    pending_step_ = steps_ + 1; // the odd step that pulls them
}

void AALattice::correct_surface_links()
{
    LinkSet* L = surface_links_;
    if (!L || L->uw_new_step < 0 || L->uw_new_step != L->step) return;
    const long n = L->n;
    if (n == 0) return;
    if (n != surface_applied_n_ || surface_applied_step_ + 1 != steps_)
        throw Error("fluid_lbm: a surface-link correction for links that were not applied in the last step");
    if (long(L->uw_new.extent(0)) < n) throw Error("fluid_lbm: the surface link set's uw_new holds fewer than n entries");
    auto f = f_;
    auto node = L->node;
    auto lq = L->q;
    auto uw = L->uw;
    auto un = L->uw_new;
    auto mom = L->momentum;
    auto dst = surface_dst_;
    auto cw = surface_cw_;
    auto pidx = surface_pidx_;
    auto pval = pending_val_;
    auto dmv = surface_dm_;
    const bool interp = surface_interpolated_ || L->interpolated;
    // Each link writes its own slot (the destinations of distinct links are distinct).
    Kokkos::parallel_for(
        "fluid_lbm::surface_links_correct", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long l) {
            const int q = lq(l);
            const double de = cx[q] * (un(l, 0) - uw(l, 0)) + cy[q] * (un(l, 1) - uw(l, 1)) + cz[q] * (un(l, 2) - uw(l, 2));
            const double dh = -6.0 * w[q] * de;   // change of the half-way value
            const double dv = interp ? cw(l) * dh : dh; // change of the value written
            if (dst(l) >= 0) f(dst(l)) += dv;
            else if (pidx(l) >= 0) pval(pidx(l)) += dv;
            if (interp) dmv(l) = dv - dh;         // change of the interpolation's mass term
            mom(l, 0) += cx[q] * dv;
            mom(l, 1) += cy[q] * dv;
            mom(l, 2) += cz[q] * dv;
            for (int k = 0; k < 3; ++k) uw(l, k) = un(l, k);
        });
    Kokkos::fence();
    // Owned slots changed after a fill (the Interpolate phase's moments fill the ghosts): the next
    // fill must run, or a destination whose reader pulls it from a periodic image's ghost (one rank
    // across x, any rank count across y/z) reads the uncorrected value.
    ghosts_at_ = -1;
    if (interp) {
        const long n0 = n_[0], n1 = n_[1];
        for (long l = 0; l < n;) {
            const long c = L->node(l);
            double s = 0.0;
            for (; l < n && L->node(l) == c; ++l) s += surface_dm_(l);
            f_(index(c % n0, (c / n0) % n1, c / (n0 * n1))) -= s;
        }
    }
}

void AALattice::flush_pending_to_owners()
{
    if (decomp_.size() == 1) return;
    // Records (q, j, k, value) of each pending destination, by the ghost plane it lies on: the left
    // ghost (padded i = 0) is the left neighbour's last owned plane, the right ghost its right
    // neighbour's first one. On one rank the same write goes straight into the owned slot.
    std::vector<double> to_left, to_right, from_left, from_right;
    const bool live = pending_step_ == steps_ && pending_dst_.extent(0) > 0;
    const long P = padded_;
    for (long t = 0; live && t < long(pending_dst_.extent(0)); ++t) {
        const long d = pending_dst_(t), q = d / P, x = d % P;
        const long ii = x % px_, jj = (x / px_) % py_, kk = x / (px_ * py_);
        auto& out = ii == 0 ? to_left : to_right;
        out.insert(out.end(), {double(q), double(jj), double(kk), pending_val_(t)});
    }
    decomp_.exchange(to_left, to_right, from_left, from_right);
    // What the right neighbour sent lies on my last owned plane, the left neighbour's on my first.
    for (std::size_t r = 0; r + 3 < from_right.size(); r += 4)
        f_(long(from_right[r]) * P + (n_[0] + px_ * (long(from_right[r + 1]) + py_ * long(from_right[r + 2])))) =
            from_right[r + 3];
    for (std::size_t r = 0; r + 3 < from_left.size(); r += 4)
        f_(long(from_left[r]) * P + (1 + px_ * (long(from_left[r + 1]) + py_ * long(from_left[r + 2])))) =
            from_left[r + 3];
}

void AALattice::apply_pending_surface()
{
    if (pending_step_ != steps_ || pending_dst_.extent(0) == 0) return;
    auto f = f_;
    auto d = pending_dst_;
    auto v = pending_val_;
    Kokkos::parallel_for(
        "fluid_lbm::surface_pending", Kokkos::RangePolicy<ExecSpace>(0, d.extent(0)),
        KOKKOS_LAMBDA(const long t) { f(d(t)) = v(t); });
    Kokkos::fence();
}

} // namespace hemoscale::fluid_lbm
