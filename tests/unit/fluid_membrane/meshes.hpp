// hemoscale — tests/unit/fluid_membrane/meshes.hpp: closed and open triangulations for the
// fluid-membrane tests (node coordinates), and a periodic lattice layout.
#pragma once
#include "core/seams.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

namespace hemoscale::test {

struct HostMesh {
    std::vector<Vec3> x, v;
    std::vector<std::array<int, 3>> tri;
    std::vector<int> vert_off{0}, tri_off{0};
    /// Append another mesh as new cells (its cells keep their boundaries).
    void append(const HostMesh& m)
    {
        const int v0 = int(x.size()), t0 = int(tri.size());
        x.insert(x.end(), m.x.begin(), m.x.end());
        v.insert(v.end(), m.v.begin(), m.v.end());
        for (auto t : m.tri) tri.push_back({t[0] + v0, t[1] + v0, t[2] + v0});
        for (std::size_t c = 1; c < m.vert_off.size(); ++c) {
            vert_off.push_back(m.vert_off[c] + v0);
            tri_off.push_back(m.tri_off[c] + t0);
        }
    }
    void close_cell()
    {
        vert_off.push_back(int(x.size()));
        tri_off.push_back(int(tri.size()));
    }
};

inline SurfaceMesh to_surface(const HostMesh& h)
{
    SurfaceMesh m;
    m.nv = long(h.x.size());
    m.nt = long(h.tri.size());
    m.ncells = long(h.vert_off.size()) - 1;
    m.x = Vec3View("test::x", m.nv);
    m.v = Vec3View("test::v", m.nv);
    m.tri = TriView("test::tri", m.nt);
    for (long i = 0; i < m.nv; ++i)
        for (int d = 0; d < 3; ++d) {
            m.x(i, d) = h.x[i][d];
            m.v(i, d) = h.v.empty() ? 0.0 : h.v[i][d];
        }
    for (long t = 0; t < m.nt; ++t)
        for (int k = 0; k < 3; ++k) m.tri(t, k) = h.tri[t][k];
    m.vert_off = h.vert_off;
    m.tri_off = h.tri_off;
    return m;
}

/// Cube [a, b]^3, 12 outward triangles, one cell.
inline HostMesh cube(Vec3 a, Vec3 b)
{
    HostMesh m;
    for (int k = 0; k < 8; ++k) m.x.push_back({(k & 1) ? b[0] : a[0], (k & 2) ? b[1] : a[1], (k & 4) ? b[2] : a[2]});
    // faces as quads (outward, counter-clockwise seen from outside), each split in two
    const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& q : f) {
        m.tri.push_back({q[0], q[1], q[2]});
        m.tri.push_back({q[0], q[2], q[3]});
    }
    m.close_cell();
    return m;
}

/// Regular octahedron of vertex distance r about c, outward.
inline HostMesh octahedron(Vec3 c, double r)
{
    HostMesh m;
    m.x = {{c[0] + r, c[1], c[2]}, {c[0] - r, c[1], c[2]}, {c[0], c[1] + r, c[2]},
           {c[0], c[1] - r, c[2]}, {c[0], c[1], c[2] + r}, {c[0], c[1], c[2] - r}};
    m.tri = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    m.close_cell();
    return m;
}

/// Icosphere of radius R about c (subdivided icosahedron, vertices on the sphere), outward.
inline HostMesh icosphere(Vec3 c, double R, int levels)
{
    const double p = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> u = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                           {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
    std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                         {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                         {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                         {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    auto norm = [](Vec3 a) {
        const double l = std::sqrt(dot(a, a));
        return Vec3{a[0] / l, a[1] / l, a[2] / l};
    };
    for (auto& a : u) a = norm(a);
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto m = [&](int a, int b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            u.push_back(norm(0.5 * (u[a] + u[b])));
            return mid[key] = int(u.size()) - 1;
        };
        std::vector<std::array<int, 3>> n;
        for (auto& f : t) {
            const int ab = m(f[0], f[1]), bc = m(f[1], f[2]), ca = m(f[2], f[0]);
            n.push_back({f[0], ab, ca});
            n.push_back({f[1], bc, ab});
            n.push_back({f[2], ca, bc});
            n.push_back({ab, bc, ca});
        }
        t = n;
    }
    HostMesh h;
    for (auto& a : u) h.x.push_back(c + R * a);
    h.tri = t;
    h.close_cell();
    return h;
}

/// Open rectangle at height y spanning [x0, x1] x [z0, z1], two triangles with normal +y, one cell,
/// every vertex moving at vel.
inline HostMesh sheet(double y, double x0, double x1, double z0, double z1, Vec3 vel = {0, 0, 0})
{
    HostMesh m;
    m.x = {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}};
    m.v = {vel, vel, vel, vel};
    m.tri = {{0, 2, 1}, {0, 3, 2}};
    m.close_cell();
    return m;
}

inline LatticeLayout periodic_layout(long nx, long ny, long nz)
{
    LatticeLayout L;
    L.n = {nx, ny, nz};
    L.nx_global = nx;
    L.periodic = {true, true, true};
    return L;
}

} // namespace hemoscale::test
