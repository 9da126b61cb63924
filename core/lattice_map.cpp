// hemoscale — core/lattice_map.cpp
// Compiled with -ffp-contract=off (core/CMakeLists.txt): the weights and sums must round the same
// in every build, so that interpolation and spreading are bitwise reproducible.
#include "lattice_map.hpp"

#include "error.hpp"

#include <algorithm>
#include <type_traits>
#include <utility>

namespace hemoscale {

MapKernel map_kernel_from_string(const std::string& s)
{
    if (s == "trilinear") return MapKernel::trilinear;
    if (s == "peskin3") return MapKernel::peskin3;
    if (s == "peskin4") return MapKernel::peskin4;
    throw Error("unknown interpolation kernel '" + s + "'; use trilinear, peskin3 or peskin4");
}

std::string to_string(MapKernel k)
{
    return k == MapKernel::trilinear ? "trilinear" : (k == MapKernel::peskin3 ? "peskin3" : "peskin4");
}

namespace {

constexpr int max_support = 4;

/// The stencil of one point: per axis the first node (global, unwrapped) and the S weights.
struct Stencil {
    long base[3];
    double w[3][max_support];
};

KOKKOS_INLINE_FUNCTION Stencil make_stencil(MapKernel k, double X, double Y, double Z)
{
    Stencil s;
    s.base[0] = kernel1d::weights(k, X, s.w[0]);
    s.base[1] = kernel1d::weights(k, Y, s.w[1]);
    s.base[2] = kernel1d::weights(k, Z, s.w[2]);
    return s;
}

/// y or z index of a stencil node: wrapped where periodic, -1 beyond a non-periodic face.
KOKKOS_INLINE_FUNCTION long wrap_yz(long a, long n, bool periodic)
{
    if (periodic) return ((a % n) + n) % n;
    return (a < 0 || a >= n) ? -1 : a;
}

} // namespace

LatticeMap::LatticeMap(const LatticeLayout& layout, const SlabDecomposition& dec, MapKernel kernel)
    : layout_(layout), dec_(dec), kernel_(kernel)
{
    gl_ = kernel == MapKernel::trilinear ? 0 : 1;
    gr_ = kernel == MapKernel::trilinear ? 1 : 2;
    const long thinnest = dec.nx_global() / dec.size();
    if (thinnest < std::max(gl_, gr_))
        throw Error("the " + to_string(kernel) + " kernel reaches " + std::to_string(std::max(gl_, gr_)) +
                    " planes into the neighbouring slab, but a slab has only " + std::to_string(thinnest) +
                    " planes; run on fewer ranks or lengthen the domain");
    if (long(layout.solid.extent(0)) != layout.nodes())
        throw Error("LatticeMap: the layout's solid mask has " + std::to_string(layout.solid.extent(0)) +
                    " entries for " + std::to_string(layout.nodes()) + " nodes");
    // The solid flags of the ghost planes, by the same exchange as any node field.
    Vec3View m("lattice_map::mask", layout.nodes());
    const auto solid = layout.solid;
    Kokkos::parallel_for("lattice_map::mask", Kokkos::RangePolicy<ExecSpace>(0, layout.nodes()),
                         KOKKOS_LAMBDA(const long c) { m(c, 0) = solid(c) ? 1.0 : 0.0; });
    Kokkos::fence();
    exchange_ghosts(m, gl_, gr_, mask_left_, mask_right_);
}

void LatticeMap::exchange_ghosts(const Vec3View& field, int wl, int wr, Kokkos::View<double*>& left,
                                 Kokkos::View<double*>& right) const
{
    const long nx = layout_.n[0], plane = layout_.n[1] * layout_.n[2];
    if (wl > nx || wr > nx)
        throw Error("LatticeMap::exchange_ghosts: a ghost width of " + std::to_string(std::max(wl, wr)) +
                    " planes exceeds the slab's " + std::to_string(nx));
    // Planes are strided in the [node][3] layout (x fastest): pack [plane][k][j][3].
    std::vector<double> to_left(std::size_t(3 * plane * wr)), to_right(std::size_t(3 * plane * wl)), from_left,
        from_right;
    {
        Kokkos::View<double*, HostSpace, Unmanaged> tl(to_left.data(), to_left.size()),
            tr(to_right.data(), to_right.size());
        Kokkos::parallel_for("lattice_map::pack_ghosts", Kokkos::RangePolicy<ExecSpace>(0, plane),
                             KOKKOS_LAMBDA(const long jk) {
                                 for (int g = 0; g < wr; ++g)
                                     for (int d = 0; d < 3; ++d) tl(3 * (g * plane + jk) + d) = field(jk * nx + g, d);
                                 for (int g = 0; g < wl; ++g)
                                     for (int d = 0; d < 3; ++d)
                                         tr(3 * (g * plane + jk) + d) = field(jk * nx + nx - wl + g, d);
                             });
        Kokkos::fence();
    }
    dec_.exchange(to_left, to_right, from_left, from_right);
    if (long(left.extent(0)) != long(from_left.size())) left = Kokkos::View<double*>("lattice_map::ghost_left", from_left.size());
    if (long(right.extent(0)) != long(from_right.size()))
        right = Kokkos::View<double*>("lattice_map::ghost_right", from_right.size());
    std::copy(from_left.begin(), from_left.end(), left.data());
    std::copy(from_right.begin(), from_right.end(), right.data());
}

void LatticeMap::interpolate(const Vec3View& u, const Vec3View& x, long np, const Vec3View& out, bool replicated)
{
    exchange_ghosts(u, gl_, gr_, ghost_left_, ghost_right_);
    const auto gl = ghost_left_, gr = ghost_right_, ml = mask_left_, mr = mask_right_;
    const auto solid = layout_.solid;
    const MapKernel k = kernel_;
    const int S = support(), wl = gl_;
    const long nx = layout_.n[0], ny = layout_.n[1], nz = layout_.n[2], plane = ny * nz, off = layout_.x_offset;
    const bool py = layout_.periodic[1], pz = layout_.periodic[2];
    // eqn:fsi3's u(r_p, t) = sum_n w(n, p) u(n); solid nodes and nodes beyond a face carry the
    // wall velocity 0 (no slip). Corner order z, y, x (x fastest), weight (wx wy) wz.
    Kokkos::parallel_for("lattice_map::interpolate", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(const long q) {
        double acc[3] = {0.0, 0.0, 0.0};
        const double X = x(q, 0);
        const long own = long(std::floor(X)) - off;
        if (X >= 0.0 && own >= 0 && own < nx) {
            const Stencil s = make_stencil(k, X, x(q, 1), x(q, 2));
            for (int e = 0; e < S; ++e) {
                const long kk = wrap_yz(s.base[2] + e, nz, pz);
                if (kk < 0) continue;
                for (int b = 0; b < S; ++b) {
                    const long jj = wrap_yz(s.base[1] + b, ny, py);
                    if (jj < 0) continue;
                    const long jk = kk * ny + jj;
                    for (int a = 0; a < S; ++a) {
                        const long li = s.base[0] + a - off;
                        double v0, v1, v2;
                        if (li >= 0 && li < nx) {
                            const long c = jk * nx + li;
                            if (solid(c)) continue;
                            v0 = u(c, 0);
                            v1 = u(c, 1);
                            v2 = u(c, 2);
                        } else if (li < 0) {
                            const long t = 3 * ((li + wl) * plane + jk);
                            if (ml(t) != 0.0) continue;
                            v0 = gl(t);
                            v1 = gl(t + 1);
                            v2 = gl(t + 2);
                        } else {
                            const long t = 3 * ((li - nx) * plane + jk);
                            if (mr(t) != 0.0) continue;
                            v0 = gr(t);
                            v1 = gr(t + 1);
                            v2 = gr(t + 2);
                        }
                        const double w = s.w[0][a] * s.w[1][b] * s.w[2][e];
                        acc[0] += w * v0;
                        acc[1] += w * v1;
                        acc[2] += w * v2;
                    }
                }
            }
        }
        for (int d = 0; d < 3; ++d) out(q, d) = acc[d];
    });
    Kokkos::fence();
    // Replicated points: exactly one rank holds a point's value, the others 0: exact in any order.
    if (replicated) dec_.sum(out.data(), 3 * np);
}

namespace {

/// Where an entry goes: a local node (>= 0), or encoded -2 - (2 g + side) for global node g on the
/// left (side 0) or right (side 1) neighbour; -1 dropped (replicated points: the owner adds it).
KOKKOS_INLINE_FUNCTION long encode_remote(long g, int side) { return -2 - (2 * g + side); }

} // namespace

void LatticeMap::spread(const Vec3View& x, const Vec3View& F, const IdView& id, long np, bool distributed,
                        const Vec3View& f)
{
    const auto solid = layout_.solid;
    const auto ml = mask_left_, mr = mask_right_;
    const MapKernel k = kernel_;
    const int S = support(), S3 = S * S * S, wl = gl_;
    const long nx = layout_.n[0], ny = layout_.n[1], nz = layout_.n[2], plane = ny * nz, off = layout_.x_offset;
    const long nxg = layout_.nx_global;
    const bool py = layout_.periodic[1], pz = layout_.periodic[2];
    const bool single = dec_.size() == 1, route = distributed && !single;

    // 0. Clear what the previous call wrote (only those nodes: f is zero everywhere else).
    {
        const auto t = touched_;
        Kokkos::parallel_for("lattice_map::clear", Kokkos::RangePolicy<ExecSpace>(0, ntouched_), KOKKOS_LAMBDA(const long h) {
            const long c = t(h);
            f(c, 0) = f(c, 1) = f(c, 2) = 0.0;
        });
        Kokkos::fence();
    }

    // Where corner (a, b, e) of a point goes (see encode_remote), for points with a force.
    auto target = KOKKOS_LAMBDA(const Stencil& s, int a, int b, int e)->long {
        const long kk = wrap_yz(s.base[2] + e, nz, pz), jj = wrap_yz(s.base[1] + b, ny, py);
        if (kk < 0 || jj < 0) return -1; // beyond a wall face: the wall's share
        const long jk = kk * ny + jj;
        long li = s.base[0] + a - off;
        if (li >= 0 && li < nx) return solid(jk * nx + li) ? -1 : jk * nx + li;
        if (single) {
            li = ((li % nx) + nx) % nx;
            return solid(jk * nx + li) ? -1 : jk * nx + li;
        }
        if (!route) { // replicated: this rank adds what lands on its planes (periodic images included)
            li = (((s.base[0] + a) % nxg) + nxg) % nxg - off;
            if (li < 0 || li >= nx) return -1; // the owning rank adds it
            return solid(jk * nx + li) ? -1 : jk * nx + li;
        }
        const bool left = li < 0;
        const long t = left ? 3 * ((li + wl) * plane + jk) : 3 * ((li - nx) * plane + jk);
        if ((left ? ml(t) : mr(t)) != 0.0) return -1;
        const long gi = (((s.base[0] + a) % nxg) + nxg) % nxg;
        return encode_remote(jk * nxg + gi, left ? 0 : 1);
    };

    // 1. Entries per point, and their offsets (a scan: the order is the points' order).
    if (long(count_.extent(0)) < np + 1) count_ = Kokkos::View<long*>("lattice_map::count", np + 1);
    const auto count = count_;
    long ne = 0;
    Kokkos::parallel_scan("lattice_map::count", Kokkos::RangePolicy<ExecSpace>(0, np),
                          KOKKOS_LAMBDA(const long q, long& acc, const bool final) {
        long c = 0;
        if (F(q, 0) != 0.0 || F(q, 1) != 0.0 || F(q, 2) != 0.0) { // a free overdamped particle gives nothing
            const Stencil s = make_stencil(k, x(q, 0), x(q, 1), x(q, 2));
            for (int e = 0; e < S; ++e)
                for (int b = 0; b < S; ++b)
                    for (int a = 0; a < S; ++a)
                        if (target(s, a, b, e) != -1) ++c;
        }
        if (final) count(q) = acc;
        acc += c;
    }, ne);
    Kokkos::fence();

    // 2. The entries (node, key = S^3 id + corner, w F / sum w), in point order and corner order.
    if (long(enode_.extent(0)) < ne) {
        const long cap = ne + ne / 4 + 64;
        enode_ = Kokkos::View<long*>("lattice_map::entry_node", cap);
        ekey_ = Kokkos::View<std::int64_t*>("lattice_map::entry_key", cap);
        eval_ = Kokkos::View<double* [3]>("lattice_map::entry_value", cap);
    }
    const auto enode = enode_;
    const auto ekey = ekey_;
    const auto eval = eval_;
    Kokkos::parallel_for("lattice_map::entries", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(const long q) {
        if (F(q, 0) == 0.0 && F(q, 1) == 0.0 && F(q, 2) == 0.0) return;
        const Stencil s = make_stencil(k, x(q, 0), x(q, 1), x(q, 2));
        // The kernel's computed total (1 to round-off) over every corner, solid or not.
        double wsum = 0.0;
        for (int e = 0; e < S; ++e)
            for (int b = 0; b < S; ++b)
                for (int a = 0; a < S; ++a) wsum += s.w[0][a] * s.w[1][b] * s.w[2][e];
        long t = count(q);
        const std::int64_t key0 = std::int64_t(S3) * id(q);
        for (int e = 0; e < S; ++e)
            for (int b = 0; b < S; ++b)
                for (int a = 0; a < S; ++a) {
                    const long g = target(s, a, b, e);
                    if (g == -1) continue;
                    const double w = s.w[0][a] * s.w[1][b] * s.w[2][e];
                    enode(t) = g;
                    ekey(t) = key0 + a + S * (b + S * e);
                    for (int d = 0; d < 3; ++d) eval(t, d) = F(q, d) * (w / wsum);
                    ++t;
                }
    });
    Kokkos::fence();

    // 3. Entries on a neighbour's planes go to it (5 doubles: global node, key, value); received
    // ones are appended after the local ones.
    long nloc = ne;
    nreceived_ = 0;
    if (route) {
        std::vector<double> to_left, to_right, from_left, from_right;
        long nrem = 0;
        Kokkos::parallel_reduce("lattice_map::count_remote", Kokkos::RangePolicy<ExecSpace>(0, ne),
                                KOKKOS_LAMBDA(const long e, long& c) { if (enode(e) < 0) ++c; }, nrem);
        if (nrem > 0) {
            // Compact in place: local entries keep their order; remote ones are packed in order.
            for (long e = 0; e < ne; ++e) {
                if (enode(e) >= 0) continue;
                const long v = -2 - enode(e);
                auto& buf = (v & 1) ? to_right : to_left;
                buf.insert(buf.end(), {double(v >> 1), double(ekey(e)), eval(e, 0), eval(e, 1), eval(e, 2)});
            }
            nloc = 0;
            for (long e = 0; e < ne; ++e) // serial and order-preserving; remote entries are rare
                if (enode(e) >= 0) {
                    if (nloc != e) {
                        enode(nloc) = enode(e);
                        ekey(nloc) = ekey(e);
                        for (int d = 0; d < 3; ++d) eval(nloc, d) = eval(e, d);
                    }
                    ++nloc;
                }
        }
        dec_.exchange(to_left, to_right, from_left, from_right);
        from_left.insert(from_left.end(), from_right.begin(), from_right.end());
        const long nr = long(from_left.size()) / 5;
        if (long(enode_.extent(0)) < nloc + nr) {
            Kokkos::resize(enode_, nloc + nr);
            Kokkos::resize(ekey_, nloc + nr);
            Kokkos::resize(eval_, nloc + nr);
        }
        bool bad = false;
        for (long r = 0; r < nr; ++r) {
            const long g = long(from_left[5 * r]);
            const long li = g % nxg - off, jk = g / nxg;
            if (li < 0 || li >= nx) bad = true;
            enode_(nloc + r) = jk * nx + li;
            ekey_(nloc + r) = std::int64_t(from_left[5 * r + 1]);
            for (int d = 0; d < 3; ++d) eval_(nloc + r, d) = from_left[5 * r + 2 + d];
        }
        if (bad) throw Error("LatticeMap::spread: received a contribution for a node outside this slab");
        nreceived_ = nr;
        nloc += nr;
    }

    // 4. Sort by (local node, key) and sum each node's run in key order.
    const auto en = enode_;
    const auto ek = ekey_;
    const auto ev = eval_;
    long unsorted = 0;
    Kokkos::parallel_reduce("lattice_map::key_order", Kokkos::RangePolicy<ExecSpace>(1, std::max(1L, nloc)),
                            KOKKOS_LAMBDA(const long e, long& c) { if (ek(e) <= ek(e - 1)) ++c; }, unsorted);
    sort_by_node_key(en, ek, nloc, sorted_, tmp_, unsorted == 0);
    const auto perm = sorted_;
    if (long(touched_.extent(0)) < nloc + 1) touched_ = Kokkos::View<long*>("lattice_map::touched", nloc + nloc / 4 + 64);
    if (long(head_.extent(0)) < nloc + 1)
        head_ = Kokkos::View<long*>(Kokkos::view_alloc(std::string("lattice_map::head"), Kokkos::WithoutInitializing), nloc + nloc / 4 + 64);
    const auto head = head_;
    const auto touched = touched_;
    long nh = 0;
    Kokkos::parallel_scan("lattice_map::heads", Kokkos::RangePolicy<ExecSpace>(0, nloc),
                          KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
        const bool first = i == 0 || en(perm(i)) != en(perm(i - 1));
        if (!first) return;
        if (final) {
            head(acc) = i;
            touched(acc) = en(perm(i));
        }
        ++acc;
    }, nh);
    head(nh) = nloc;
    Kokkos::parallel_for("lattice_map::sums", Kokkos::RangePolicy<ExecSpace>(0, nh), KOKKOS_LAMBDA(const long h) {
        double acc[3] = {0.0, 0.0, 0.0};
        for (long i = head(h); i < head(h + 1); ++i)
            for (int d = 0; d < 3; ++d) acc[d] += ev(perm(i), d);
        const long c = touched(h);
        for (int d = 0; d < 3; ++d) f(c, d) = acc[d];
    });
    Kokkos::fence();
    ntouched_ = nh;
}

void LatticeMap::stencil_nodes(const Vec3View& x, long np, NodeList& list)
{
    const auto solid = layout_.solid;
    const MapKernel k = kernel_;
    const int S = support(), S3 = S * S * S;
    const long nx = layout_.n[0], ny = layout_.n[1], nz = layout_.n[2], plane = ny * nz, off = layout_.x_offset;
    const bool py = layout_.periodic[1], pz = layout_.periodic[2], single = dec_.size() == 1;
    const long faces = plane * std::min<long>(nx, gl_ + gr_);
    const long cap = S3 * np + faces;
    // Scratch reused between calls (fresh allocations of this size cost page faults every step).
    auto grow = [](auto& v, long n, const char* label) {
        if (long(v.extent(0)) < n) v = std::decay_t<decltype(v)>(Kokkos::view_alloc(std::string(label), Kokkos::WithoutInitializing), n + n / 4 + 64);
    };
    grow(sn_all_, cap, "lattice_map::stencil_nodes");
    grow(sn_valid_, cap, "lattice_map::stencil_valid");
    const auto all = sn_all_;
    const int gl = gl_, gr = gr_;
    // Face planes: first gr, last gl (each plane once even when the slab is thin).
    Kokkos::parallel_for("lattice_map::face_nodes", Kokkos::RangePolicy<ExecSpace>(0, faces), KOKKOS_LAMBDA(const long t) {
        const long g = t / plane, jk = t % plane;
        const long i = g < gr ? g : nx - gl + (g - gr);
        all(t) = jk * nx + i;
    });
    Kokkos::parallel_for("lattice_map::point_nodes", Kokkos::RangePolicy<ExecSpace>(0, np), KOKKOS_LAMBDA(const long q) {
        long t = faces + S3 * q;
        for (int c = 0; c < S3; ++c) all(t + c) = -1;
        const double X = x(q, 0);
        const long own = long(std::floor(X)) - off;
        if (!(X >= 0.0 && own >= 0 && own < nx)) return;
        const Stencil s = make_stencil(k, X, x(q, 1), x(q, 2));
        for (int e = 0; e < S; ++e)
            for (int b = 0; b < S; ++b)
                for (int a = 0; a < S; ++a, ++t) {
                    const long kk = wrap_yz(s.base[2] + e, nz, pz), jj = wrap_yz(s.base[1] + b, ny, py);
                    if (kk < 0 || jj < 0) continue;
                    long li = s.base[0] + a - off;
                    if (single) li = ((li % nx) + nx) % nx;
                    if (li < 0 || li >= nx) continue; // a ghost: the neighbour's face planes
                    const long c = (kk * ny + jj) * nx + li;
                    if (!solid(c)) all(t) = c;
                }
    });
    Kokkos::fence();
    // Sort and keep each node once (the radix sort by node with all keys equal).
    long valid = 0;
    const auto nodes = sn_valid_;
    Kokkos::parallel_scan("lattice_map::stencil_compact", Kokkos::RangePolicy<ExecSpace>(0, cap),
                          KOKKOS_LAMBDA(const long t, long& acc, const bool final) {
        if (all(t) < 0) return;
        if (final) nodes(acc) = all(t);
        ++acc;
    }, valid);
    if (long(sn_zero_.extent(0)) < valid) sn_zero_ = Kokkos::View<std::int64_t*>("lattice_map::zero_keys", valid + valid / 4 + 64);
    sort_by_node_key(nodes, sn_zero_, valid, sn_perm_, sn_tmp_, true);
    const auto perm = sn_perm_;
    if (long(list.nodes.extent(0)) < valid) list.nodes = Kokkos::View<long*>("lattice_map::node_list", valid + valid / 4 + 64);
    const auto out = list.nodes;
    long nu = 0;
    Kokkos::parallel_scan("lattice_map::stencil_unique", Kokkos::RangePolicy<ExecSpace>(0, valid),
                          KOKKOS_LAMBDA(const long i, long& acc, const bool final) {
        if (i > 0 && nodes(perm(i)) == nodes(perm(i - 1))) return;
        if (final) out(acc) = nodes(perm(i));
        ++acc;
    }, nu);
    Kokkos::fence();
    list.n = nu;
    ++list.version;
}

void sort_by_node_key(const Kokkos::View<long*>& node, const Kokkos::View<std::int64_t*>& key, long n,
                      Kokkos::View<long*>& perm, Kokkos::View<long*>& scratch, bool key_sorted)
{
    if (long(perm.extent(0)) < n || long(scratch.extent(0)) < n) {
        perm = Kokkos::View<long*>(Kokkos::view_alloc(std::string("lattice_map::perm"), Kokkos::WithoutInitializing), n + n / 4 + 64);
        scratch = Kokkos::View<long*>(Kokkos::view_alloc(std::string("lattice_map::perm_scratch"), Kokkos::WithoutInitializing), perm.extent(0));
    }
    {
        const auto p = perm;
        Kokkos::parallel_for("lattice_map::iota", Kokkos::RangePolicy<ExecSpace>(0, n), KOKKOS_LAMBDA(const long i) { p(i) = i; });
    }
    if (n < 2) {
        Kokkos::fence();
        return;
    }
    long maxn = 0, maxk = 0;
    Kokkos::parallel_reduce("lattice_map::max_node", Kokkos::RangePolicy<ExecSpace>(0, n),
                            KOKKOS_LAMBDA(const long i, long& m) { if (node(i) > m) m = node(i); }, Kokkos::Max<long>(maxn));
    if (!key_sorted)
        Kokkos::parallel_reduce("lattice_map::max_key", Kokkos::RangePolicy<ExecSpace>(0, n),
                                KOKKOS_LAMBDA(const long i, long& m) { if (long(key(i)) > m) m = long(key(i)); },
                                Kokkos::Max<long>(maxk));
    auto bits = [](long v) {
        int b = 0;
        while (b < 63 && (v >> b) != 0) ++b;
        return b;
    };
    constexpr int B = 11, R = 1 << B;
    // A fixed chunking (not the thread count): each chunk histograms and scatters its range in
    // order, so the sort is stable and its result unique.
    const long chunks = std::max(1L, std::min(64L, n / 16384));
    Kokkos::View<long**> hist("lattice_map::hist", chunks, R);
    auto pass = [&](bool by_key, int shift) {
        const auto in = perm, out = scratch;
        Kokkos::deep_copy(hist, 0L);
        const auto h = hist;
        Kokkos::parallel_for("lattice_map::radix_count", Kokkos::RangePolicy<ExecSpace>(0, chunks), KOKKOS_LAMBDA(const long c) {
            const long b = c * n / chunks, e = (c + 1) * n / chunks;
            for (long i = b; i < e; ++i) {
                const long v = by_key ? long(key(in(i))) : node(in(i));
                ++h(c, (v >> shift) & (R - 1));
            }
        });
        Kokkos::fence();
        long acc = 0;
        for (int d = 0; d < R; ++d)
            for (long c = 0; c < chunks; ++c) {
                const long t = h(c, d);
                h(c, d) = acc;
                acc += t;
            }
        Kokkos::parallel_for("lattice_map::radix_scatter", Kokkos::RangePolicy<ExecSpace>(0, chunks), KOKKOS_LAMBDA(const long c) {
            const long b = c * n / chunks, e = (c + 1) * n / chunks;
            for (long i = b; i < e; ++i) {
                const long v = by_key ? long(key(in(i))) : node(in(i));
                out(h(c, (v >> shift) & (R - 1))++) = in(i);
            }
        });
        Kokkos::fence();
        std::swap(perm, scratch);
    };
    if (!key_sorted)
        for (int s = 0; s < bits(maxk); s += B) pass(true, s);
    for (int s = 0; s < std::max(1, bits(maxn)); s += B) pass(false, s);
}

} // namespace hemoscale
