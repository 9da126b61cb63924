// hemoscale — modules/membrane_sl/cells.cpp
#include "cells.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

namespace hemoscale::membrane_sl {

namespace {

std::vector<int> csr(const std::vector<std::vector<int>>& lists, std::vector<int>& flat)
{
    std::vector<int> off(lists.size() + 1, 0);
    flat.clear();
    for (std::size_t i = 0; i < lists.size(); ++i) {
        off[i + 1] = off[i] + int(lists[i].size());
        flat.insert(flat.end(), lists[i].begin(), lists[i].end());
    }
    return off;
}

template <class V, class T>
void upload(V& view, const std::vector<T>& src, const char* label)
{
    view = V(std::string(label), src.size());
    auto h = Kokkos::create_mirror_view(view);
    for (std::size_t i = 0; i < src.size(); ++i) h(i) = src[i];
    Kokkos::deep_copy(view, h);
}

template <class V, std::size_t N>
void upload_n(V& view, const std::vector<std::array<int, N>>& src, const char* label)
{
    view = V(std::string(label), src.size());
    auto h = Kokkos::create_mirror_view(view);
    for (std::size_t i = 0; i < src.size(); ++i)
        for (std::size_t k = 0; k < N; ++k) h(i, k) = src[i][k];
    Kokkos::deep_copy(view, h);
}

double dist(const Vec3& a, const Vec3& b)
{
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

} // namespace

Cells build_cells(const std::vector<TriMesh>& meshes)
{
    Cells c;
    c.ncells = int(meshes.size());
    c.vert_off = {0};
    c.tri_off = {0};
    c.link_off = {0};
    c.dih_off = {0};
    std::vector<std::array<int, 2>> links;
    std::vector<std::array<int, 3>> tris;
    std::vector<std::array<int, 4>> dihs;
    std::vector<int> tri_cell;
    std::vector<double> l0, A0, A0c, V0c;
    for (int ci = 0; ci < c.ncells; ++ci) {
        const TriMesh& m = meshes[ci];
        const TopologyCheck tc = check_topology(m);
        if (!tc.closed_manifold() || tc.signed_volume <= 0.0)
            throw Error("membrane cell " + std::to_string(ci) + ": not a closed, outward-oriented manifold: " +
                        tc.describe());
        const int vo = c.vert_off.back();
        // Links: sorted unique edges; dihedrals: one per edge, from its two triangles.
        std::map<std::uint64_t, int> dir; // directed edge -> triangle (local)
        for (int t = 0; t < m.nt(); ++t)
            for (int k = 0; k < 3; ++k)
                dir[(std::uint64_t(m.t[t][k]) << 32) | std::uint32_t(m.t[t][(k + 1) % 3])] = t;
        const auto edges = mesh_edges(m);
        for (const auto& e : edges) {
            links.push_back({vo + e[0], vo + e[1]});
            l0.push_back(dist(m.x[e[0]], m.x[e[1]]));
            // (a, b) in triangle 1 as a -> b; its third vertex is c; triangle 2 holds b -> a and d.
            const int a = e[0], b = e[1];
            const int t1 = dir.at((std::uint64_t(a) << 32) | std::uint32_t(b));
            const int t2 = dir.at((std::uint64_t(b) << 32) | std::uint32_t(a));
            int cc = -1, dd = -1;
            for (int k = 0; k < 3; ++k) {
                if (m.t[t1][k] != a && m.t[t1][k] != b) cc = m.t[t1][k];
                if (m.t[t2][k] != a && m.t[t2][k] != b) dd = m.t[t2][k];
            }
            dihs.push_back({vo + a, vo + b, vo + cc, vo + dd});
        }
        double area = 0.0;
        for (const auto& t : m.t) {
            tris.push_back({vo + t[0], vo + t[1], vo + t[2]});
            tri_cell.push_back(ci);
            const Vec3 &p = m.x[t[0]], &q = m.x[t[1]], &r = m.x[t[2]];
            const Vec3 u{q[0] - p[0], q[1] - p[1], q[2] - p[2]}, v{r[0] - p[0], r[1] - p[1], r[2] - p[2]};
            const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
            A0.push_back(0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
            area += A0.back();
        }
        A0c.push_back(area);
        V0c.push_back(mesh_volume(m));
        c.vert_off.push_back(vo + m.nv());
        c.tri_off.push_back(int(tris.size()));
        c.link_off.push_back(int(links.size()));
        c.dih_off.push_back(int(dihs.size()));
    }
    c.nv = c.vert_off.back();
    c.nt = int(tris.size());
    c.nl = int(links.size());
    c.nd = int(dihs.size());
    // Incidence lists in ascending element order: the fixed gather order.
    std::vector<std::vector<int>> il(c.nv), it(c.nv), id(c.nv);
    for (int l = 0; l < c.nl; ++l)
        for (int e = 0; e < 2; ++e) il[links[l][e]].push_back(2 * l + e);
    for (int t = 0; t < c.nt; ++t)
        for (int k = 0; k < 3; ++k) it[tris[t][k]].push_back(3 * t + k);
    for (int d = 0; d < c.nd; ++d)
        for (int k = 0; k < 4; ++k) id[dihs[d][k]].push_back(4 * d + k);
    std::vector<int> flat;
    auto off = csr(il, flat);
    upload(c.vl_off, off, "membrane_sl::vl_off");
    upload(c.vl, flat, "membrane_sl::vl");
    off = csr(it, flat);
    upload(c.vt_off, off, "membrane_sl::vt_off");
    upload(c.vt, flat, "membrane_sl::vt");
    off = csr(id, flat);
    upload(c.vd_off, off, "membrane_sl::vd_off");
    upload(c.vd, flat, "membrane_sl::vd");
    upload_n(c.link, links, "membrane_sl::link");
    upload_n(c.tri, tris, "membrane_sl::tri");
    upload_n(c.dih, dihs, "membrane_sl::dih");
    upload(c.tri_cell, tri_cell, "membrane_sl::tri_cell");
    upload(c.cell_vert_off, c.vert_off, "membrane_sl::cell_vert_off");
    upload(c.cell_tri_off, c.tri_off, "membrane_sl::cell_tri_off");
    upload(c.l0, l0, "membrane_sl::l0");
    upload(c.A0, A0, "membrane_sl::A0");
    upload(c.A0_cell, A0c, "membrane_sl::A0_cell");
    upload(c.V0_cell, V0c, "membrane_sl::V0_cell");
    c.sum_l0 = 0.0;
    for (double l : l0) c.sum_l0 += l;
    c.sum_A0 = 0.0;
    for (double a : A0c) c.sum_A0 += a;
    c.mean_l0 = c.nl ? c.sum_l0 / c.nl : 0.0;
    c.theta_ref = Kokkos::View<double*>("membrane_sl::theta_ref", c.nd);
    return c;
}

void positions_from_meshes(const std::vector<TriMesh>& meshes, Positions x)
{
    auto h = Kokkos::create_mirror_view(x);
    int v = 0;
    for (const auto& m : meshes)
        for (const auto& p : m.x) {
            for (int k = 0; k < 3; ++k) h(v, k) = p[k];
            ++v;
        }
    Kokkos::deep_copy(x, h);
}

TriMesh cell_mesh_um(const Cells& cells, Positions::HostMirror x, int c)
{
    TriMesh m;
    const int vo = cells.vert_off[c];
    for (int v = vo; v < cells.vert_off[c + 1]; ++v) m.x.push_back({x(v, 0) * 1e6, x(v, 1) * 1e6, x(v, 2) * 1e6});
    auto tri = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.tri);
    for (int t = cells.tri_off[c]; t < cells.tri_off[c + 1]; ++t)
        m.t.push_back({tri(t, 0) - vo, tri(t, 1) - vo, tri(t, 2) - vo});
    return m;
}

} // namespace hemoscale::membrane_sl
