// hemoscale — modules/membrane_sl/forces.cpp
#include "forces.hpp"

#include "model.hpp"

#include "core/error.hpp"

#include <cmath>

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

Workspace::Workspace(const Cells& c, const Moduli& mod, Positions x_ref)
    : link_f("membrane_sl::link_f", c.nl), tri_f("membrane_sl::tri_f", c.nt), dih_f("membrane_sl::dih_f", c.nd),
      tri_area("membrane_sl::tri_area", c.nt), tri_vol("membrane_sl::tri_vol", c.nt),
      e_link("membrane_sl::e_link", c.nl), e_tri("membrane_sl::e_tri", c.nt), e_dih("membrane_sl::e_dih", c.nd),
      theta("membrane_sl::theta", c.nd), cell_area("membrane_sl::cell_area", c.ncells),
      cell_vol("membrane_sl::cell_vol", c.ncells), lm("membrane_sl::lm", c.nl), kp("membrane_sl::kp", c.nl),
      theta0("membrane_sl::theta0", c.nd), cos_theta0("membrane_sl::cos_theta0", c.nd),
      sin_theta0("membrane_sl::sin_theta0", c.nd)
{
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

template <class Exec>
ForceStats compute_forces(const Cells& c, const Moduli& mod, Workspace& w, unsigned terms, Positions x, Positions f,
                          Positions f_ext, const Exec& exec)
{
    ForceStats stats;
    const bool do_links = terms & InPlane, do_dih = terms & Bending;
    const bool do_tri = terms & (AreaGlobal | AreaLocal | Volume);

    // Pass 1, one kernel over links, dihedrals and triangles (few launches: the kernels are short
    // for a few cells): link forces, dihedral forces, triangle areas and volume contributions.
    {
        auto link = c.link;
        auto lm = w.lm, kp = w.kp;
        auto lf = w.link_f;
        const double ks = mod.ks, m = mod.m;
        const bool m2 = mod.m == 2.0;
        auto dih = c.dih;
        auto df = w.dih_f;
        auto cos0 = w.cos_theta0, sin0 = w.sin_theta0;
        const double kb = mod.kb;
        auto tri = c.tri;
        auto tri_cell = c.tri_cell;
        auto cvo = c.cell_vert_off;
        auto ta = w.tri_area, tv = w.tri_vol;
        const int nl = do_links ? c.nl : 0, nd = do_dih ? c.nd : 0, nt = do_tri ? c.nt : 0;
        // Min and max are exact in any order: the extensions are bitwise independent of the threads.
        Kokkos::MinMaxScalar<double> ext;
        Kokkos::parallel_reduce(
            "membrane_sl::elements", Kokkos::RangePolicy<Exec>(exec, 0, nl + nd + nt),
            KOKKOS_LAMBDA(const int e, Kokkos::MinMaxScalar<double>& mm) {
                if (e < nl) { // WLC-POW link
                    const int l = e;
                    const V3 d = load(x, link(l, 1)) - load(x, link(l, 0));
                    const double len = std::sqrt(dot(d, d));
                    if (len / lm(l) > mm.max_val) mm.max_val = len / lm(l);
                    if (len / lm(l) < mm.min_val) mm.min_val = len / lm(l);
                    double t, en;
                    wlc_pow(len, lm(l), kp(l), ks, m, m2, t, en);
                    const V3 fa = (t / len) * d; // force on the first vertex
                    lf(l, 0) = fa.x;
                    lf(l, 1) = fa.y;
                    lf(l, 2) = fa.z;
                } else if (e < nl + nd) { // dihedral
                    const int d = e - nl;
                    const V3 a = load(x, dih(d, 0)), b = load(x, dih(d, 1)), cc = load(x, dih(d, 2)),
                             dd = load(x, dih(d, 3));
                    const V3 ed = b - a;
                    const double el2 = dot(ed, ed), el = std::sqrt(el2);
                    const V3 N1 = cross(ed, cc - a), N2 = cross(a - b, dd - b);
                    const double n1s = dot(N1, N1), n2s = dot(N2, N2);
                    const V3 n1 = (1.0 / std::sqrt(n1s)) * N1, n2 = (1.0 / std::sqrt(n2s)) * N2;
                    // cos and sin of theta (> 0 convex) from the normals: no atan2/sin in the hot loop,
                    // dE/dtheta = kb sin(theta - theta0) = kb (sin cos0 - cos sin0).
                    const double cth = dot(n1, n2), sth = dot(cross(n1, n2), ed) / el;
                    const double dEdth = kb * (sth * cos0(d) - cth * sin0(d));
                    // Gradients of theta (the hinge formulas): c and d move along their normals,
                    // a and b share the opposite, split by where c and d project onto the edge.
                    const V3 gc = (-el / n1s) * N1, gd = (-el / n2s) * N2;
                    const double ac = dot(cc - a, ed) / el2, ad = dot(dd - a, ed) / el2;
                    const V3 ga = (-(1.0 - ac)) * gc + (-(1.0 - ad)) * gd;
                    const V3 gb = (-ac) * gc + (-ad) * gd;
                    const V3 g[4] = {ga, gb, gc, gd};
                    for (int k = 0; k < 4; ++k) {
                        df(d, 3 * k + 0) = -dEdth * g[k].x;
                        df(d, 3 * k + 1) = -dEdth * g[k].y;
                        df(d, 3 * k + 2) = -dEdth * g[k].z;
                    }
                } else { // triangle geometry
                    const int t = e - nl - nd;
                    const V3 r = load(x, cvo(tri_cell(t))); // volume origin: the cell's first vertex
                    const V3 p0 = load(x, tri(t, 0)) - r, p1 = load(x, tri(t, 1)) - r, p2 = load(x, tri(t, 2)) - r;
                    const V3 n = cross(p1 - p0, p2 - p0);
                    ta(t) = 0.5 * std::sqrt(dot(n, n));
                    tv(t) = dot(p0, cross(p1, p2)) / 6.0;
                }
            },
            Kokkos::MinMax<double>(ext));
        if (do_links) {
            stats.max_extension = ext.max_val;
            stats.min_extension = ext.min_val;
        }
    }

    if (do_tri) {
        // Pass 2: cell totals in a fixed order; pass 3: triangle forces.
        auto cto = c.cell_tri_off;
        auto ta = w.tri_area, tv = w.tri_vol, ca = w.cell_area, cv = w.cell_vol;
        Kokkos::parallel_for(
            "membrane_sl::cell_totals", Kokkos::RangePolicy<Exec>(exec, 0, c.ncells), KOKKOS_LAMBDA(const int ci) {
                double a = 0.0, v = 0.0;
                for (int t = cto(ci); t < cto(ci + 1); ++t) { a += ta(t); v += tv(t); }
                ca(ci) = a;
                cv(ci) = v;
            });
        auto tri = c.tri;
        auto tri_cell = c.tri_cell;
        auto cvo = c.cell_vert_off;
        auto A0 = c.A0, A0c = c.A0_cell, V0c = c.V0_cell;
        auto tf = w.tri_f;
        const double ka = (terms & AreaGlobal) ? mod.ka : 0.0;
        const double kd = (terms & AreaLocal) ? mod.kd : 0.0;
        const double kv = (terms & Volume) ? mod.kv : 0.0;
        Kokkos::parallel_for(
            "membrane_sl::triangles", Kokkos::RangePolicy<Exec>(exec, 0, c.nt), KOKKOS_LAMBDA(const int t) {
                const int ci = tri_cell(t);
                const V3 r = load(x, cvo(ci));
                const V3 p[3] = {load(x, tri(t, 0)), load(x, tri(t, 1)), load(x, tri(t, 2))};
                const V3 n = cross(p[1] - p[0], p[2] - p[0]);
                const V3 nh = (1.0 / std::sqrt(dot(n, n))) * n;
                // dE/dA_j and dE/dV (area: global + local; volume: global).
                const double cA = ka * (ca(ci) - A0c(ci)) / A0c(ci) + kd * (ta(t) - A0(t)) / A0(t);
                const double cV = kv * (cv(ci) - V0c(ci)) / V0c(ci);
                for (int k = 0; k < 3; ++k) {
                    const V3& pj = p[(k + 1) % 3];
                    const V3& pl = p[(k + 2) % 3];
                    const V3 dA = 0.5 * cross(nh, pl - pj);            // dA_j/dx_k
                    const V3 dV = (1.0 / 6.0) * cross(pj - r, pl - r); // dV_j/dx_k
                    tf(t, 3 * k + 0) = -cA * dA.x - cV * dV.x;
                    tf(t, 3 * k + 1) = -cA * dA.y - cV * dV.y;
                    tf(t, 3 * k + 2) = -cA * dA.z - cV * dV.z;
                }
            });
    }

    // Gather: each vertex sums its links, triangles and dihedrals in incidence-list order.
    auto vl_off = c.vl_off, vl = c.vl, vt_off = c.vt_off, vt = c.vt, vd_off = c.vd_off, vd = c.vd;
    auto lf = w.link_f;
    auto tf = w.tri_f;
    auto df = w.dih_f;
    const bool has_ext = f_ext.extent(0) > 0;
    Kokkos::parallel_for(
        "membrane_sl::gather", Kokkos::RangePolicy<Exec>(exec, 0, c.nv), KOKKOS_LAMBDA(const int i) {
            double s0 = has_ext ? f_ext(i, 0) : 0.0, s1 = has_ext ? f_ext(i, 1) : 0.0, s2 = has_ext ? f_ext(i, 2) : 0.0;
            if (do_links)
                for (int k = vl_off(i); k < vl_off(i + 1); ++k) {
                    const int l = vl(k) >> 1;
                    const double sg = (vl(k) & 1) ? -1.0 : 1.0;
                    s0 += sg * lf(l, 0);
                    s1 += sg * lf(l, 1);
                    s2 += sg * lf(l, 2);
                }
            if (do_tri)
                for (int k = vt_off(i); k < vt_off(i + 1); ++k) {
                    const int t = vt(k) / 3, q = 3 * (vt(k) % 3);
                    s0 += tf(t, q);
                    s1 += tf(t, q + 1);
                    s2 += tf(t, q + 2);
                }
            if (do_dih)
                for (int k = vd_off(i); k < vd_off(i + 1); ++k) {
                    const int d = vd(k) >> 2, q = 3 * (vd(k) & 3);
                    s0 += df(d, q);
                    s1 += df(d, q + 1);
                    s2 += df(d, q + 2);
                }
            f(i, 0) = s0;
            f(i, 1) = s1;
            f(i, 2) = s2;
        });
    exec.fence();
    return stats;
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
