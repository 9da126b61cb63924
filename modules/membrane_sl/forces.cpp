// hemoscale — modules/membrane_sl/forces.cpp
#include "forces.hpp"

#include "model.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hemoscale::membrane_sl {

namespace {

struct V3 {
    double x, y, z;
};
KOKKOS_INLINE_FUNCTION V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
KOKKOS_INLINE_FUNCTION V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
KOKKOS_INLINE_FUNCTION V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
KOKKOS_INLINE_FUNCTION double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KOKKOS_INLINE_FUNCTION V3 cross(const V3& a, const V3& b)
{
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class View>
KOKKOS_INLINE_FUNCTION V3 load(const View& x, int i) { return {x(i, 0), x(i, 1), x(i, 2)}; }

} // namespace

namespace {
/// n rounded up to a multiple of 8 (64-byte sections in the force kernel's scratch).
KOKKOS_INLINE_FUNCTION int pad8(int n) { return (n + 7) / 8 * 8; }

/// Per-cell scratch of the force kernel, in doubles, each array structure-of-arrays with the
/// cell's element count padded to 8 as stride: link (6: both ends), triangle (9: corners) and
/// dihedral (12: roles a, b, c, d) contributions, triangle areas and volumes, the cell's
/// positions (3). Sized for the largest cell.
struct ScratchLayout {
    int tf = 0, df = 0, ta = 0, tv = 0, xs = 0, total = 0;
    ScratchLayout() = default;
    explicit ScratchLayout(const Cells& c)
    {
        int mv = 0, ml = 0, mt = 0, md = 0;
        for (int ci = 0; ci < c.ncells; ++ci) {
            mv = std::max(mv, c.vert_off[ci + 1] - c.vert_off[ci]);
            ml = std::max(ml, c.link_off[ci + 1] - c.link_off[ci]);
            mt = std::max(mt, c.tri_off[ci + 1] - c.tri_off[ci]);
            md = std::max(md, c.dih_off[ci + 1] - c.dih_off[ci]);
        }
        tf = 6 * pad8(ml);
        df = tf + 9 * pad8(mt);
        ta = df + 12 * pad8(md);
        tv = ta + pad8(mt);
        xs = tv + pad8(mt);
        total = xs + 3 * pad8(mv);
    }
};

/// Refuses cells whose force-kernel scratch exceeds what a team may have on a device (on the host
/// the scratch is ordinary memory of any size: 0.4 MB at 613 vertices, 79 doubles per vertex).
template <class Exec>
void check_scratch(const ScratchLayout& sl)
{
    if (Kokkos::SpaceAccessibility<Kokkos::HostSpace, typename Exec::memory_space>::accessible) return;
    const std::size_t bytes = sizeof(double) * std::size_t(sl.total);
    const std::size_t max = std::size_t(Kokkos::TeamPolicy<Exec>::scratch_size_max(1));
    if (bytes > max)
        throw Error("membrane_sl: the largest cell needs " + std::to_string(bytes >> 20) +
                    " MB of force-kernel scratch, more than the " + std::to_string(max >> 20) +
                    " MB a team may have; use meshes of at most about 30 000 vertices (79 doubles per vertex)");
}
} // namespace

void Workspace::build_topologies(const Cells& c)
{
    // Each cell's connectivity in cell-local numbers; cells whose connectivity is the same (the
    // same mesh, placed and perturbed) share one copy, read from cache by all of them.
    auto link = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.link);
    auto tri = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.tri);
    auto dih = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.dih);
    auto vl_off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vl_off);
    auto vl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vl);
    auto vt_off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vt_off);
    auto vt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vt);
    auto vd_off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vd_off);
    auto vd = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.vd);
    std::vector<std::vector<int>> sections;
    std::vector<int> topo(c.ncells);
    for (int ci = 0; ci < c.ncells; ++ci) {
        const int v0 = c.vert_off[ci], nv = c.vert_off[ci + 1] - v0;
        const int l0 = c.link_off[ci], nl = c.link_off[ci + 1] - l0;
        const int t0 = c.tri_off[ci], nt = c.tri_off[ci + 1] - t0;
        const int d0 = c.dih_off[ci], nd = c.dih_off[ci + 1] - d0;
        // Section layout (TopologySection below): sizes, then triangle corners and dihedral roles
        // (a and b: the link's ends) as structure-of-arrays, then the three gather lists (CSR, local
        // offsets, entries as offsets of 3 doubles in the kernel's per-cell scratch).
        // The kernel computes link q and dihedral q (its hinge) in one pass over the edges: one
        // dihedral per link, a and b its ends (as build_cells makes them).
        bool hinged = nd == nl;
        for (int q = 0; hinged && q < nl; ++q)
            hinged = dih(d0 + q, 0) == link(l0 + q, 0) && dih(d0 + q, 1) == link(l0 + q, 1);
        if (!hinged)
            throw Error("membrane_sl: cell " + std::to_string(ci) + " does not have one dihedral per link with the "
                        "link's ends as its edge, in link order (build them with build_cells)");
        std::vector<int> sec = {nv, nl, nt, nd};
        for (int k = 0; k < 3; ++k)
            for (int t = 0; t < nt; ++t) sec.push_back(tri(t0 + t, k) - v0);
        for (int k = 0; k < 4; ++k)
            for (int d = 0; d < nd; ++d) sec.push_back(dih(d0 + d, k) - v0);
        // Entry of end/corner/role q of element e: (3 q) n + e, with n the element count padded to
        // 8, the kernel's structure-of-arrays stride (component k at + k n).
        auto lists = [&](const auto& off, const auto& list, int e0, int ne, int per) {
            for (int v = 0; v <= nv; ++v) sec.push_back(off(v0 + v) - off(v0));
            for (int k = off(v0); k < off(v0 + nv); ++k)
                sec.push_back(3 * (list(k) % per) * pad8(ne) + (list(k) / per - e0));
        };
        lists(vl_off, vl, l0, nl, 2);
        lists(vt_off, vt, t0, nt, 3);
        lists(vd_off, vd, d0, nd, 4);
        int id = 0;
        while (id < int(sections.size()) && sections[id] != sec) ++id;
        if (id == int(sections.size())) sections.push_back(std::move(sec));
        topo[ci] = id;
    }
    std::vector<int> start(sections.size() + 1, 0), flat;
    for (std::size_t t = 0; t < sections.size(); ++t) {
        start[t + 1] = start[t] + int(sections[t].size());
        flat.insert(flat.end(), sections[t].begin(), sections[t].end());
    }
    std::vector<int> cell_start(c.ncells);
    for (int ci = 0; ci < c.ncells; ++ci) cell_start[ci] = start[topo[ci]];
    auto upload = [](const std::vector<int>& v, const char* label) {
        Kokkos::View<int*> d(std::string(label), v.size());
        auto h = Kokkos::create_mirror_view(d);
        for (std::size_t i = 0; i < v.size(); ++i) h(i) = v[i];
        Kokkos::deep_copy(d, h);
        return d;
    };
    topology = upload(flat, "membrane_sl::topology");
    cell_topology = upload(cell_start, "membrane_sl::cell_topology");
    cell_link_off = upload(c.link_off, "membrane_sl::cell_link_off");
    cell_dih_off = upload(c.dih_off, "membrane_sl::cell_dih_off");
    topologies = int(sections.size());
}

Workspace::Workspace(const Cells& c, const Moduli& mod, Positions x_ref)
    : tri_area("membrane_sl::tri_area", c.nt), tri_vol("membrane_sl::tri_vol", c.nt),
      e_link("membrane_sl::e_link", c.nl), e_tri("membrane_sl::e_tri", c.nt), e_dih("membrane_sl::e_dih", c.nd),
      theta("membrane_sl::theta", c.nd), cell_area("membrane_sl::cell_area", c.ncells),
      cell_vol("membrane_sl::cell_vol", c.ncells), lm("membrane_sl::lm", c.nl), kp("membrane_sl::kp", c.nl),
      theta0("membrane_sl::theta0", c.nd), cos_theta0("membrane_sl::cos_theta0", c.nd),
      sin_theta0("membrane_sl::sin_theta0", c.nd)
{
    build_topologies(c);
    check_scratch<ExecSpace>(ScratchLayout(c));
    if (mod.theta0_reference) {
        if (x_ref.extent(0) != std::size_t(c.nv)) throw Error("membrane_sl: stress-free bending needs the reference positions");
        Moduli m0 = mod;
        m0.theta0_reference = false;
        Workspace w0(c, m0);
        compute_energy(c, m0, w0, Bending, x_ref);
        Kokkos::deep_copy(theta0, w0.theta);
    } else {
        Kokkos::deep_copy(theta0, mod.theta0);
    }
    auto h0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), theta0);
    auto hc = Kokkos::create_mirror_view(cos_theta0);
    auto hs = Kokkos::create_mirror_view(sin_theta0);
    for (int d = 0; d < c.nd; ++d) {
        hc(d) = std::cos(h0(d));
        hs(d) = std::sin(h0(d));
    }
    Kokkos::deep_copy(cos_theta0, hc);
    Kokkos::deep_copy(sin_theta0, hs);
    uniform_theta0 = !mod.theta0_reference;
    cos_theta0_uniform = std::cos(mod.theta0);
    sin_theta0_uniform = std::sin(mod.theta0);
    // Stress-free links: l_m,i = l0,i/x0 and k_p,i = ks l0,i^m B(x0) (zero tension at l0,i).
    auto hl0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.l0);
    auto hlm = Kokkos::create_mirror_view(lm);
    auto hkp = Kokkos::create_mirror_view(kp);
    for (int l = 0; l < c.nl; ++l) {
        hlm(l) = hl0(l) / mod.x0;
        hkp(l) = pow_coefficient(mod.ks, mod.x0, mod.m, hl0(l));
    }
    Kokkos::deep_copy(lm, hlm);
    Kokkos::deep_copy(kp, hkp);
}

template <class Exec>
void cell_area_volume(const Cells& c, Workspace& w, Positions x, const Exec& exec)
{
    auto tri = c.tri;
    auto tri_cell = c.tri_cell;
    auto cvo = c.cell_vert_off;
    auto cto = c.cell_tri_off;
    auto ta = w.tri_area, tv = w.tri_vol, ca = w.cell_area, cv = w.cell_vol;
    Kokkos::parallel_for(
        "membrane_sl::triangle_geometry", Kokkos::RangePolicy<Exec>(exec, 0, c.nt), KOKKOS_LAMBDA(const int t) {
            const V3 r = load(x, cvo(tri_cell(t))); // volume origin: the cell's first vertex
            const V3 p0 = load(x, tri(t, 0)) - r, p1 = load(x, tri(t, 1)) - r, p2 = load(x, tri(t, 2)) - r;
            const V3 n = cross(p1 - p0, p2 - p0);
            ta(t) = 0.5 * std::sqrt(dot(n, n));
            tv(t) = dot(p0, cross(p1, p2)) / 6.0;
        });
    Kokkos::parallel_for(
        "membrane_sl::cell_geometry", Kokkos::RangePolicy<Exec>(exec, 0, c.ncells), KOKKOS_LAMBDA(const int ci) {
            double a = 0.0, v = 0.0;
            for (int t = cto(ci); t < cto(ci + 1); ++t) { a += ta(t); v += tv(t); }
            ca(ci) = a;
            cv(ci) = v;
        });
}

namespace {

/// Lanes per block: each element pass works on W elements at a time in local arrays, in straight
/// loops that the compiler turns into SIMD (16 doubles: two AVX-512 registers per quantity, whose
/// independent divisions and square roots overlap; measured 10-15 % faster than 8, 32 slower).
/// Every element goes through the same lane code (a short last block repeats its last element and
/// stores only the valid lanes), so an element's result does not depend on the block or the
/// thread it falls in.
constexpr int W = 16;

KOKKOS_INLINE_FUNCTION int imin(int a, int b) { return a < b ? a : b; }

#ifndef HEMOSCALE_FORCES_INLINE // profiling: -DHEMOSCALE_FORCES_INLINE="__attribute__((noinline))"
#define HEMOSCALE_FORCES_INLINE KOKKOS_INLINE_FUNCTION
#endif

/// Element ids of the block [b0, b0 + W) of a range ending at `end`: a short last block repeats
/// its last element (computed, not stored). Returns the number of valid lanes.
KOKKOS_INLINE_FUNCTION int block_ids(int b0, int end, int (&id)[W])
{
    const int n = imin(W, end - b0);
    if (n == W)
        for (int j = 0; j < W; ++j) id[j] = b0 + j;
    else
        for (int j = 0; j < W; ++j) id[j] = imin(b0 + j, end - 1);
    return n;
}

/// Stores rows o[k][0..n) of a block at dst[k st + q0 + j]: whole blocks as vector stores (a
/// loop of variable length would be turned into a slow byte copy), the last one lane by lane.
template <int K>
KOKKOS_INLINE_FUNCTION void store_rows(double* dst, int st, int q0, const double (&o)[K][W], int n, double sign = 1.0)
{
    if (n == W)
        for (int k = 0; k < K; ++k)
            for (int j = 0; j < W; ++j) dst[k * st + q0 + j] = sign * o[k][j];
    else
        for (int k = 0; k < K; ++k)
            for (int j = 0; j < n; ++j) dst[k * st + q0 + j] = sign * o[k][j];
}

/// A cell's section of Workspace::topology (built in Workspace::build_topologies).
struct TopologySection {
    int nv = 0, nl = 0, nt = 0, nd = 0;
    const int *t[3] = {nullptr, nullptr, nullptr};          // triangle corners (cell-local vertex ids)
    const int *d[4] = {nullptr, nullptr, nullptr, nullptr}; // dihedral roles a, b (= link q's ends), c, d
    const int *vlo = nullptr, *gl = nullptr, *vto = nullptr, *gt = nullptr, *vdo = nullptr, *gd = nullptr;
    KOKKOS_INLINE_FUNCTION explicit TopologySection(const int* s)
    {
        nv = s[0];
        nl = s[1];
        nt = s[2];
        nd = s[3];
        t[0] = s + 4;
        t[1] = t[0] + nt;
        t[2] = t[1] + nt;
        d[0] = t[2] + nt;
        d[1] = d[0] + nd;
        d[2] = d[1] + nd;
        d[3] = d[2] + nd;
        vlo = d[3] + nd;
        gl = vlo + nv + 1;
        vto = gl + vlo[nv];
        gt = vto + nv + 1;
        vdo = gt + vto[nv];
        gd = vdo + nv + 1;
    }
};

/// compute_forces as one kernel, one team of threads per cell:
///   (0) the cell's positions into the team's scratch (structure of arrays),
///   (1) links, dihedrals and triangle areas/volumes of the cell into the scratch,
///   (2) the cell's area and volume summed in triangle order (one thread),
///   (3) triangle forces (global + local area, volume),
///   (4) each vertex of the cell gathers its contributions in incidence-list order.
/// The scratch of one cell (0.4 MB at 613 vertices) stays in cache from (0) to (4), the
/// connectivity is shared by the cells of one mesh, and only positions, per-element constants and
/// forces travel from and to memory. The arithmetic of every element and the order of every
/// vertex sum are those of the per-element kernels this replaced (the forces are bitwise the same).
template <class Exec, bool M2>
struct ForceKernel {
    using Member = typename Kokkos::TeamPolicy<Exec>::member_type;
    Positions x, f, f_ext;
    Kokkos::View<int*> topo, ctopo;        // Workspace::topology, cell_topology
    Kokkos::View<int*> cvo, cto, clo, cdo; // per-cell offsets: vertices, triangles, links, dihedrals
    Kokkos::View<double*> lm, kp, cos0, sin0, A0, A0c, V0c, ca, cv;
    ScratchLayout sl;
    double ks = 0, m = 2, kb = 0, ka = 0, kd = 0, kv = 0, cos0u = 1, sin0u = 0;
    bool do_links = false, do_dih = false, do_tri = false, has_ext = false, uniform0 = true;
    int c0 = 0; ///< the first cell of the range (team t evaluates cell c0 + t)

    /// Positions of the cell's vertices in scratch: x at X[v], y at X[n + v], z at X[2n + v].
    struct CellX {
        const double* X;
        int n;
        KOKKOS_INLINE_FUNCTION double operator()(int v, int k) const { return X[k * n + v]; }
    };

    /// Edges [q0, q0 + W) of the cell: the WLC-POW link (eqn:sl1 in-plane term) into LF and the
    /// dihedral (eqn:sl1 bending, k_b [1 - cos(theta - theta0)]) into DF, one pass (dihedral q is
    /// the hinge of link q, checked in build_topologies). LF: component k of the force on the
    /// link's first vertex at k n + q, on its second at (3 + k) n + q; DF: role r at (3 r + k) n + q.
    /// e0: the cell's first link (= dihedral) global id.
    HEMOSCALE_FORCES_INLINE void edges(int q0, const TopologySection& S, const CellX& xc, int e0, double* LF,
                                       double* DF, double& mx, double& mn) const
    {
        int id[W], v[4][W];
        double p[4][3][W];
        const int n = block_ids(q0, S.nl, id);
        const int nr = do_dih ? 4 : 2;
        for (int r = 0; r < nr; ++r)
            for (int j = 0; j < W; ++j) v[r][j] = S.d[r][id[j]];
        for (int r = 0; r < nr; ++r)
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < W; ++j) p[r][k][j] = xc(v[r][j], k);
        const int st = pad8(S.nl);
        if (do_links) {
            double dx[W], dy[W], dz[W], len[W], lp[W], lmv[W], kpv[W], e[W], o[3][W];
            for (int j = 0; j < W; ++j) {
                lmv[j] = lm(e0 + id[j]);
                kpv[j] = kp(e0 + id[j]);
            }
            for (int j = 0; j < W; ++j) {
                dx[j] = p[1][0][j] - p[0][0][j];
                dy[j] = p[1][1][j] - p[0][1][j];
                dz[j] = p[1][2][j] - p[0][2][j];
                len[j] = std::sqrt(dx[j] * dx[j] + dy[j] * dy[j] + dz[j] * dz[j]);
            }
            if (M2)
                for (int j = 0; j < W; ++j) lp[j] = len[j] * len[j];
            else
                for (int j = 0; j < W; ++j) lp[j] = std::pow(len[j], m);
            for (int j = 0; j < W; ++j) {
                // wlc_pow (forces.hpp), the tension only.
                double xx = len[j] / lmv[j];
                e[j] = xx;
                xx = xx > 1.0 - 1e-9 ? 1.0 - 1e-9 : xx;
                const double q = 1.0 - xx;
                const double t = ks * (0.25 / (q * q) - 0.25 + xx) - kpv[j] / lp[j];
                const double s = t / len[j];
                o[0][j] = s * dx[j]; // force on the first vertex
                o[1][j] = s * dy[j];
                o[2][j] = s * dz[j];
            }
            for (int j = 0; j < n; ++j) {
                if (e[j] > mx) mx = e[j];
                if (e[j] < mn) mn = e[j];
            }
            store_rows(LF, st, q0, o, n);
            store_rows(LF + 3 * st, st, q0, o, n, -1.0); // on the second: -f exactly
        }
        if (do_dih) {
            double c0[W], s0[W], o[12][W];
            if (uniform0)
                for (int j = 0; j < W; ++j) {
                    c0[j] = cos0u;
                    s0[j] = sin0u;
                }
            else
                for (int j = 0; j < W; ++j) {
                    c0[j] = cos0(e0 + id[j]);
                    s0[j] = sin0(e0 + id[j]);
                }
            for (int j = 0; j < W; ++j) {
                const V3 a{p[0][0][j], p[0][1][j], p[0][2][j]}, b{p[1][0][j], p[1][1][j], p[1][2][j]},
                    cc{p[2][0][j], p[2][1][j], p[2][2][j]}, dd{p[3][0][j], p[3][1][j], p[3][2][j]};
                const V3 ed = b - a;
                const double el2 = dot(ed, ed), el = std::sqrt(el2);
                const V3 N1 = cross(ed, cc - a), N2 = cross(a - b, dd - b);
                const double n1s = dot(N1, N1), n2s = dot(N2, N2);
                const V3 n1 = (1.0 / std::sqrt(n1s)) * N1, n2 = (1.0 / std::sqrt(n2s)) * N2;
                // cos and sin of theta (> 0 convex) from the normals: no atan2/sin in the hot loop,
                // dE/dtheta = kb sin(theta - theta0) = kb (sin cos0 - cos sin0).
                const double cth = dot(n1, n2), sth = dot(cross(n1, n2), ed) / el;
                const double dEdth = kb * (sth * c0[j] - cth * s0[j]);
                // Gradients of theta (the hinge formulas): c and d move along their normals,
                // a and b share the opposite, split by where c and d project onto the edge.
                const V3 gc = (-el / n1s) * N1, gd = (-el / n2s) * N2;
                const double ac = dot(cc - a, ed) / el2, ad = dot(dd - a, ed) / el2;
                const V3 ga = (-(1.0 - ac)) * gc + (-(1.0 - ad)) * gd;
                const V3 gb = (-ac) * gc + (-ad) * gd;
                const V3 g[4] = {ga, gb, gc, gd};
                for (int r = 0; r < 4; ++r) {
                    o[3 * r + 0][j] = -dEdth * g[r].x;
                    o[3 * r + 1][j] = -dEdth * g[r].y;
                    o[3 * r + 2][j] = -dEdth * g[r].z;
                }
            }
            store_rows(DF, st, q0, o, n);
        }
    }

    /// Triangles [q0, q0 + W) of the cell: area and volume contribution (origin: the cell's
    /// first vertex r) into TA, TV.
    HEMOSCALE_FORCES_INLINE void triangle_geometry(int q0, const TopologySection& S, const CellX& xc, const V3& r,
                                                   double* TA, double* TV) const
    {
        int id[W], v[3][W];
        double p[3][3][W], oa[1][W], ov[1][W];
        const int n = block_ids(q0, S.nt, id);
        for (int c = 0; c < 3; ++c)
            for (int j = 0; j < W; ++j) v[c][j] = S.t[c][id[j]];
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < W; ++j) p[c][k][j] = xc(v[c][j], k);
        for (int j = 0; j < W; ++j) {
            const V3 p0 = V3{p[0][0][j], p[0][1][j], p[0][2][j]} - r, p1 = V3{p[1][0][j], p[1][1][j], p[1][2][j]} - r,
                     p2 = V3{p[2][0][j], p[2][1][j], p[2][2][j]} - r;
            const V3 nn = cross(p1 - p0, p2 - p0);
            oa[0][j] = 0.5 * std::sqrt(dot(nn, nn));
            ov[0][j] = dot(p0, cross(p1, p2)) / 6.0;
        }
        store_rows(TA, 0, q0, oa, n);
        store_rows(TV, 0, q0, ov, n);
    }

    /// Triangle forces [q0, q0 + W) of cell ci into TF (component k of corner c at (3 c + k) n + q):
    /// -(dE/dA_j dA_j/dx_c + dE/dV dV_j/dx_c) (eqn:sl1 area and volume terms). The positions are
    /// loaded again (cheaper than keeping 18 gradients per triangle from the geometry pass).
    HEMOSCALE_FORCES_INLINE void triangle_forces(int q0, const TopologySection& S, const CellX& xc, int t0, int ci,
                                                 const V3& r, const double* TA, double* TF) const
    {
        int id[W], v[3][W];
        double p[3][3][W], o[9][W], tav[W], a0v[W];
        const int n = block_ids(q0, S.nt, id);
        for (int c = 0; c < 3; ++c)
            for (int j = 0; j < W; ++j) v[c][j] = S.t[c][id[j]];
        for (int j = 0; j < W; ++j) {
            tav[j] = TA[id[j]];
            a0v[j] = A0(t0 + id[j]);
        }
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < W; ++j) p[c][k][j] = xc(v[c][j], k);
        const double cAg = ka * (ca(ci) - A0c(ci)) / A0c(ci);
        const double cV = kv * (cv(ci) - V0c(ci)) / V0c(ci);
        for (int j = 0; j < W; ++j) {
            const V3 q[3] = {{p[0][0][j], p[0][1][j], p[0][2][j]},
                             {p[1][0][j], p[1][1][j], p[1][2][j]},
                             {p[2][0][j], p[2][1][j], p[2][2][j]}};
            const V3 nn = cross(q[1] - q[0], q[2] - q[0]);
            const V3 nh = (1.0 / std::sqrt(dot(nn, nn))) * nn;
            // dE/dA_j and dE/dV (area: global + local; volume: global).
            const double cA = cAg + kd * (tav[j] - a0v[j]) / a0v[j];
            for (int c = 0; c < 3; ++c) {
                const V3& pj = q[(c + 1) % 3];
                const V3& pl = q[(c + 2) % 3];
                const V3 dA = 0.5 * cross(nh, pl - pj);            // dA_j/dx_c
                const V3 dV = (1.0 / 6.0) * cross(pj - r, pl - r); // dV_j/dx_c
                o[3 * c + 0][j] = -cA * dA.x - cV * dV.x;
                o[3 * c + 1][j] = -cA * dA.y - cV * dV.y;
                o[3 * c + 2][j] = -cA * dA.z - cV * dV.z;
            }
        }
        store_rows(TF, pad8(S.nt), q0, o, n);
    }

    /// (4) Local vertex v (global i) sums f_ext, its links, triangles and dihedrals, each in
    /// incidence-list order: s = (f_ext + links) + triangles + dihedrals, one term per pass over the
    /// cell's vertices (partial sums through f, the same additions in the same order), so that
    /// the dependent additions of many vertices overlap.
    HEMOSCALE_FORCES_INLINE void gather_term(int v, int i, const int* off, const int* list, const double* F, int st,
                                             bool first) const
    {
        double s0, s1, s2;
        if (first) {
            s0 = has_ext ? f_ext(i, 0) : 0.0;
            s1 = has_ext ? f_ext(i, 1) : 0.0;
            s2 = has_ext ? f_ext(i, 2) : 0.0;
        } else {
            s0 = f(i, 0);
            s1 = f(i, 1);
            s2 = f(i, 2);
        }
        for (int k = off[v]; k < off[v + 1]; ++k) {
            const double* q = F + list[k];
            s0 += q[0];
            s1 += q[st];
            s2 += q[2 * st];
        }
        f(i, 0) = s0;
        f(i, 1) = s1;
        f(i, 2) = s2;
    }

    KOKKOS_INLINE_FUNCTION void operator()(const Member& team, Kokkos::MinMaxScalar<double>& mm) const
    {
        const int ci = c0 + team.league_rank();
        double* scr = static_cast<double*>(team.team_scratch(1).get_shmem(sizeof(double) * sl.total));
        double *LF = scr, *TF = scr + sl.tf, *DF = scr + sl.df, *TA = scr + sl.ta, *TV = scr + sl.tv, *XS = scr + sl.xs;
        const TopologySection S(topo.data() + ctopo(ci));
        const int v0 = cvo(ci);
        // (0) Positions, structure of arrays.
        const CellX xc{XS, pad8(S.nv)};
        Kokkos::parallel_for(Kokkos::TeamThreadRange(team, S.nv), [&](const int v) {
            for (int k = 0; k < 3; ++k) XS[k * xc.n + v] = x(v0 + v, k);
        });
        team.team_barrier();
        const V3 r{xc(0, 0), xc(0, 1), xc(0, 2)}; // volume origin: the cell's first vertex
        // (1) Elements in blocks of W; each thread takes a contiguous run of blocks.
        if (do_links || do_dih) {
            const int e0 = clo(ci);
            double mx = mm.max_val, mn = mm.min_val;
            Kokkos::parallel_for(Kokkos::TeamThreadRange(team, (S.nl + W - 1) / W),
                                 [&](const int b) { edges(W * b, S, xc, e0, LF, DF, mx, mn); });
            // Min and max are exact in any order: the extensions do not depend on the threads.
            mm.max_val = mx;
            mm.min_val = mn;
        }
        if (do_tri) {
            const int t0 = cto(ci);
            Kokkos::parallel_for(Kokkos::TeamThreadRange(team, (S.nt + W - 1) / W),
                                 [&](const int b) { triangle_geometry(W * b, S, xc, r, TA, TV); });
            team.team_barrier();
            // (2) The cell's area and volume, in triangle order, by one thread.
            Kokkos::single(Kokkos::PerTeam(team), [&]() {
                double a = 0.0, v = 0.0;
                for (int t = 0; t < S.nt; ++t) {
                    a += TA[t];
                    v += TV[t];
                }
                ca(ci) = a;
                cv(ci) = v;
            });
            team.team_barrier();
            // (3) Triangle forces.
            Kokkos::parallel_for(Kokkos::TeamThreadRange(team, (S.nt + W - 1) / W),
                                 [&](const int b) { triangle_forces(W * b, S, xc, t0, ci, r, TA, TF); });
        }
        team.team_barrier();
        // (4) Gather (without any term: f = f_ext or 0). The passes split the vertices over the
        // team identically (contiguous ranges), so each f(i) is carried on by the thread that
        // wrote it: no barrier between them.
        const int no_entries[2] = {0, 0};
        const bool t1 = do_links, t2 = do_tri, t3 = do_dih;
        Kokkos::parallel_for(Kokkos::TeamThreadRange(team, S.nv), [&](const int v) {
            if (t1)
                gather_term(v, v0 + v, S.vlo, S.gl, LF, pad8(S.nl), true);
            else if (t2)
                gather_term(v, v0 + v, S.vto, S.gt, TF, pad8(S.nt), true);
            else if (t3)
                gather_term(v, v0 + v, S.vdo, S.gd, DF, pad8(S.nd), true);
            else
                gather_term(0, v0 + v, no_entries, no_entries, LF, 0, true);
        });
        if (t1 && t2)
            Kokkos::parallel_for(Kokkos::TeamThreadRange(team, S.nv),
                                 [&](const int v) { gather_term(v, v0 + v, S.vto, S.gt, TF, pad8(S.nt), false); });
        if ((t1 || t2) && t3)
            Kokkos::parallel_for(Kokkos::TeamThreadRange(team, S.nv),
                                 [&](const int v) { gather_term(v, v0 + v, S.vdo, S.gd, DF, pad8(S.nd), false); });
        team.team_barrier(); // the scratch is the next cell's
    }
};

/// Threads per cell: one when there are enough cells to keep every thread busy with whole cells
/// (no barriers, a cell's scratch in its thread's cache), otherwise all of them on each cell.
template <class Exec>
int threads_per_cell(const Cells& c, const Workspace& w, const Exec& exec)
{
    const int conc = exec.concurrency();
    const int ts = w.team_size > 0 ? w.team_size : (c.ncells >= 4 * conc ? 1 : conc);
    return ts < 1 ? 1 : (ts > conc ? conc : ts);
}

template <class Exec, bool M2>
ForceStats run_force_kernel(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x, Positions f,
                            Positions f_ext, const Exec& exec)
{
    if (x.extent(0) != std::size_t(c.nv) || f.extent(0) != std::size_t(c.nv) ||
        (f_ext.extent(0) != 0 && f_ext.extent(0) != std::size_t(c.nv)) ||
        w.cell_topology.extent(0) != std::size_t(c.ncells))
        throw Error("membrane_sl::compute_forces: positions (" + std::to_string(x.extent(0)) + "), forces (" +
                    std::to_string(f.extent(0)) + ") or workspace not sized for these " + std::to_string(c.nv) +
                    " vertices and " + std::to_string(c.ncells) + " cells");
    ForceKernel<Exec, M2> k;
    k.x = x;
    k.f = f;
    k.f_ext = f_ext;
    k.topo = w.topology;
    k.ctopo = w.cell_topology;
    k.cvo = c.cell_vert_off;
    k.cto = c.cell_tri_off;
    k.clo = w.cell_link_off;
    k.cdo = w.cell_dih_off;
    k.lm = w.lm;
    k.kp = w.kp;
    k.cos0 = w.cos_theta0;
    k.sin0 = w.sin_theta0;
    k.uniform0 = w.uniform_theta0;
    k.cos0u = w.cos_theta0_uniform;
    k.sin0u = w.sin_theta0_uniform;
    k.A0 = c.A0;
    k.A0c = c.A0_cell;
    k.V0c = c.V0_cell;
    k.ca = w.cell_area;
    k.cv = w.cell_vol;
    k.sl = ScratchLayout(c);
    k.ks = mod.ks;
    k.m = mod.m;
    k.kb = mod.kb;
    k.ka = (terms & AreaGlobal) ? mod.ka : 0.0;
    k.kd = (terms & AreaLocal) ? mod.kd : 0.0;
    k.kv = (terms & Volume) ? mod.kv : 0.0;
    k.do_links = terms & InPlane;
    k.do_dih = terms & Bending;
    k.do_tri = terms & (AreaGlobal | AreaLocal | Volume);
    k.has_ext = f_ext.extent(0) > 0;
    const int cb = std::max(0, w.cell_begin), ce = w.cell_end < 0 ? c.ncells : std::min(w.cell_end, c.ncells);
    k.c0 = cb;
    if (ce <= cb) return ForceStats{};
    Kokkos::TeamPolicy<Exec> policy(exec, ce - cb, threads_per_cell(c, w, exec));
    check_scratch<Exec>(k.sl);
    const std::size_t bytes = sizeof(double) * std::size_t(k.sl.total);
    policy.set_scratch_size(1, Kokkos::PerTeam(bytes));
    Kokkos::MinMaxScalar<double> ext;
    Kokkos::parallel_reduce("membrane_sl::forces", policy, k, Kokkos::MinMax<double>(ext));
    ForceStats stats;
    if (k.do_links) {
        stats.max_extension = ext.max_val;
        stats.min_extension = ext.min_val;
    }
    exec.fence();
    return stats;
}

} // namespace

template <class Exec>
ForceStats compute_forces(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x, Positions f,
                          Positions f_ext, const Exec& exec)
{
    if (c.ncells == 0) return ForceStats();
    return mod.m == 2.0 ? run_force_kernel<Exec, true>(c, mod, w, terms, x, f, f_ext, exec)
                        : run_force_kernel<Exec, false>(c, mod, w, terms, x, f, f_ext, exec);
}

template <class Exec>
Energy compute_energy(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x, const Exec& exec)
{
    Energy E;
    if (terms & InPlane) {
        auto link = c.link;
        auto lm = w.lm, kp = w.kp, el = w.e_link;
        const double ks = mod.ks, m = mod.m;
        const bool m2 = mod.m == 2.0;
        Kokkos::parallel_for(
            "membrane_sl::link_energy", Kokkos::RangePolicy<Exec>(exec, 0, c.nl), KOKKOS_LAMBDA(const int l) {
                const V3 d = load(x, link(l, 1)) - load(x, link(l, 0));
                double t, e;
                wlc_pow(std::sqrt(dot(d, d)), lm(l), kp(l), ks, m, m2, t, e);
                el(l) = e;
            });
    }
    if (terms & Bending) {
        auto dih = c.dih;
        auto ed = w.e_dih, th = w.theta;
        auto th0v = w.theta0;
        const double kb = mod.kb;
        Kokkos::parallel_for(
            "membrane_sl::dihedral_energy", Kokkos::RangePolicy<Exec>(exec, 0, c.nd), KOKKOS_LAMBDA(const int d) {
                const V3 a = load(x, dih(d, 0)), b = load(x, dih(d, 1)), cc = load(x, dih(d, 2)), dd = load(x, dih(d, 3));
                const V3 e = b - a;
                const V3 N1 = cross(e, cc - a), N2 = cross(a - b, dd - b);
                const V3 n1 = (1.0 / std::sqrt(dot(N1, N1))) * N1, n2 = (1.0 / std::sqrt(dot(N2, N2))) * N2;
                const double t = std::atan2(dot(cross(n1, n2), e) / std::sqrt(dot(e, e)), dot(n1, n2));
                th(d) = t;
                ed(d) = kb * (1.0 - std::cos(t - th0v(d)));
            });
    }
    cell_area_volume(c, w, x, exec);
    exec.fence();
    // Fixed-order sums on the host.
    auto hl = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w.e_link);
    auto hd = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w.e_dih);
    auto ha = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w.tri_area);
    auto hA0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.A0);
    auto hca = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w.cell_area);
    auto hcv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), w.cell_vol);
    auto hA0c = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.A0_cell);
    auto hV0c = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.V0_cell);
    if (terms & InPlane)
        for (int l = 0; l < c.nl; ++l) E.in_plane += hl(l);
    if (terms & Bending)
        for (int d = 0; d < c.nd; ++d) E.bending += hd(d);
    if (terms & AreaLocal)
        for (int t = 0; t < c.nt; ++t) E.area_local += mod.kd * (ha(t) - hA0(t)) * (ha(t) - hA0(t)) / (2.0 * hA0(t));
    for (int ci = 0; ci < c.ncells; ++ci) {
        if (terms & AreaGlobal) E.area_global += mod.ka * (hca(ci) - hA0c(ci)) * (hca(ci) - hA0c(ci)) / (2.0 * hA0c(ci));
        if (terms & Volume) E.volume += mod.kv * (hcv(ci) - hV0c(ci)) * (hcv(ci) - hV0c(ci)) / (2.0 * hV0c(ci));
    }
    return E;
}

double max_frequency_squared(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x,
                             const std::vector<double>& cell_vertex_mass, int iterations)
{
    static_assert(Kokkos::SpaceAccessibility<Kokkos::HostSpace, Positions::memory_space>::accessible,
                  "the power iteration runs on host-accessible views");
    const int n = c.nv;
    std::vector<double> inv_mass(n);
    for (int ci = 0; ci < c.ncells; ++ci)
        for (int v = c.vert_off[ci]; v < c.vert_off[ci + 1]; ++v) inv_mass[v] = 1.0 / cell_vertex_mass[ci];
    Positions v("membrane_sl::pi_v", n), xp("membrane_sl::pi_xp", n), fp("membrane_sl::pi_fp", n),
        fm("membrane_sl::pi_fm", n);
    // Deterministic start vector (hash of the index).
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) {
            unsigned h = unsigned(3 * i + k) * 2654435761u;
            h ^= h >> 13;
            h *= 0x5bd1e995u;
            h ^= h >> 15;
            v(i, k) = double(h % 2000u) / 1000.0 - 1.0;
        }
    auto normalise = [&] {
        double s = 0.0;
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) s += v(i, k) * v(i, k);
        s = 1.0 / std::sqrt(s);
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) v(i, k) *= s;
    };
    normalise();
    const double eps = 1e-5 * c.mean_l0 * std::sqrt(double(n)); // max |eps v_i| ~ 1e-5 l0
    double lambda = 0.0;
    for (int it = 0; it < iterations; ++it) {
        // y = M^-1 H v with H v = -(f(x + eps v) - f(x - eps v)) / (2 eps)
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) xp(i, k) = x(i, k) + eps * v(i, k);
        compute_forces(c, mod, w, terms, xp, fp);
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) xp(i, k) = x(i, k) - eps * v(i, k);
        compute_forces(c, mod, w, terms, xp, fm);
        double rq = 0.0;
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) {
                const double y = -(fp(i, k) - fm(i, k)) / (2.0 * eps) * inv_mass[i];
                rq += y * v(i, k);
                fp(i, k) = y;
            }
        lambda = rq; // Rayleigh quotient (M^-1 H is similar to a symmetric matrix for uniform cell masses)
        for (int i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k) v(i, k) = fp(i, k);
        normalise();
    }
    return lambda;
}

int count_inverted(const Cells& c, Positions x)
{
    auto tri = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.tri);
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
    std::vector<V3> tn(c.nt), vn(c.nv, V3{0, 0, 0});
    for (int t = 0; t < c.nt; ++t) {
        const V3 p0 = load(hx, tri(t, 0)), p1 = load(hx, tri(t, 1)), p2 = load(hx, tri(t, 2));
        tn[t] = cross(p1 - p0, p2 - p0);
        for (int k = 0; k < 3; ++k) vn[tri(t, k)] = vn[tri(t, k)] + tn[t];
    }
    int bad = 0;
    for (int t = 0; t < c.nt; ++t) {
        const V3 around = vn[tri(t, 0)] + vn[tri(t, 1)] + vn[tri(t, 2)];
        if (!(dot(tn[t], around) > 0.0)) ++bad;
    }
    return bad;
}

// Instantiations: the default space (the module) and Serial (the bitwise test's reference).
#define HEMOSCALE_MEMBRANE_INSTANTIATE(E)                                                                    \
    template ForceStats compute_forces<E>(const Cells&, const Moduli&, Workspace&, unsigned, Positions,       \
                                          Positions, Positions, const E&);                                   \
    template void cell_area_volume<E>(const Cells&, Workspace&, Positions, const E&);                        \
    template Energy compute_energy<E>(const Cells&, const Moduli&, Workspace&, unsigned, Positions, const E&);
HEMOSCALE_MEMBRANE_INSTANTIATE(Kokkos::DefaultExecutionSpace)
#if defined(KOKKOS_ENABLE_SERIAL) && defined(KOKKOS_ENABLE_OPENMP)
HEMOSCALE_MEMBRANE_INSTANTIATE(Kokkos::Serial)
#endif
#undef HEMOSCALE_MEMBRANE_INSTANTIATE

} // namespace hemoscale::membrane_sl
