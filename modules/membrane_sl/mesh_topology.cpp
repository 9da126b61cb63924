// hemoscale — modules/membrane_sl/mesh_topology.cpp
// Topology checks and the closed-surface geometry: check_topology, area, volume, bend_into_cup, centre_mesh.
#include "mesh.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

#include "mesh_vec.hpp"

namespace hemoscale::membrane_sl {

using namespace mesh_vec;

// ---- topology and geometry ------------------------------------------------------------------------

std::string TopologyCheck::describe() const
{
    std::ostringstream o;
    o << "Euler characteristic " << euler << " (closed surface of genus 0: 2), " << edges << " edges, "
      << non_manifold_edges << " not shared by exactly two triangles, " << inconsistent_edges
      << " with inconsistent orientation, " << degenerate_triangles << " degenerate triangles, " << unused_vertices
      << " unused vertices, signed volume " << signed_volume;
    return o.str();
}

TopologyCheck check_topology(const TriMesh& m)
{
    TopologyCheck c;
    std::map<std::uint64_t, int> directed;
    std::map<std::uint64_t, int> undirected;
    std::vector<char> used(m.nv(), 0);
    for (const auto& t : m.t) {
        bool bad = false;
        for (int k = 0; k < 3; ++k)
            if (t[k] < 0 || t[k] >= m.nv()) bad = true;
        if (bad || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) { ++c.degenerate_triangles; continue; }
        const double a = norm(cross(sub(m.x[t[1]], m.x[t[0]]), sub(m.x[t[2]], m.x[t[0]])));
        if (!(a > 0.0)) ++c.degenerate_triangles;
        for (int k = 0; k < 3; ++k) {
            used[t[k]] = 1;
            const int u = t[k], v = t[(k + 1) % 3];
            ++directed[edge_key(u, v)];
            ++undirected[edge_key(std::min(u, v), std::max(u, v))];
        }
    }
    c.edges = long(undirected.size());
    for (const auto& [k, n] : undirected)
        if (n != 2) ++c.non_manifold_edges;
    for (const auto& [k, n] : directed)
        if (n != 1) ++c.inconsistent_edges;
    for (char u : used)
        if (!u) ++c.unused_vertices;
    c.euler = int(m.nv() - c.edges + m.nt());
    c.signed_volume = c.degenerate_triangles ? 0.0 : mesh_volume(m);
    return c;
}

double mesh_area(const TriMesh& m)
{
    double a = 0.0;
    for (const auto& t : m.t) a += 0.5 * norm(cross(sub(m.x[t[1]], m.x[t[0]]), sub(m.x[t[2]], m.x[t[0]])));
    return a;
}

double mesh_volume(const TriMesh& m)
{
    Vec3 c{0, 0, 0};
    for (const auto& p : m.x) c = add(c, p);
    c = scale(c, 1.0 / std::max(1, m.nv()));
    double v = 0.0;
    for (const auto& t : m.t)
        v += dot(sub(m.x[t[0]], c), cross(sub(m.x[t[1]], c), sub(m.x[t[2]], c))) / 6.0;
    return v;
}

TriMesh bend_into_cup(const TriMesh& m, double b, double R0)
{
    TriMesh out = m;
    for (auto& p : out.x) {
        const double r = std::hypot(p[0], p[1]);
        const double s = p[2] >= 0 ? 1.0 : -1.0, h = std::abs(p[2]);
        const double alpha = std::atan(2.0 * b * r / R0);
        const double r2 = r - s * h * std::sin(alpha);
        const double c = r > 0 ? r2 / r : 0.0;
        p = {p[0] * c, p[1] * c, b * r * r / R0 + s * h * std::cos(alpha)};
    }
    return out;
}

void centre_mesh(TriMesh& m)
{
    Vec3 c{0, 0, 0};
    for (const auto& p : m.x) c = add(c, p);
    c = scale(c, 1.0 / m.nv());
    for (auto& p : m.x) p = sub(p, c);
}

} // namespace hemoscale::membrane_sl
