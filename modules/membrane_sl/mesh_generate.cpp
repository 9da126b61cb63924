// hemoscale — modules/membrane_sl/mesh_generate.cpp
// Mesh generation: the Evans-Fung shape, sphere point sets (icosphere, spiral + convex hull), relaxation on the surface (Delaunay flips), generate_rbc / generate_sphere.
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

// ---- Evans-Fung ------------------------------------------------------------------------------

double EvansFung::half_thickness(double r) const
{
    const double s = std::min(1.0, (r / R0) * (r / R0));
    return 0.5 * R0 * std::sqrt(1.0 - s) * (c0 + c1 * s + c2 * s * s);
}

double EvansFung::level(const Vec3& p, Vec3* grad) const
{
    const double R2 = R0 * R0;
    const double s = (p[0] * p[0] + p[1] * p[1]) / R2;
    const double g = c0 + c1 * s + c2 * s * s, gp = c1 + 2.0 * c2 * s;
    const double F = 4.0 * p[2] * p[2] / R2 - (1.0 - s) * g * g;
    if (grad) {
        const double dFds = g * g - 2.0 * (1.0 - s) * g * gp;
        *grad = {dFds * 2.0 * p[0] / R2, dFds * 2.0 * p[1] / R2, 8.0 * p[2] / R2};
    }
    return F;
}

Vec3 EvansFung::from_sphere(const Vec3& u) const
{
    const double s = u[0] * u[0] + u[1] * u[1];
    return {R0 * u[0], R0 * u[1], 0.5 * R0 * u[2] * (c0 + c1 * s + c2 * s * s)};
}

Vec3 EvansFung::project(const Vec3& p0) const
{
    Vec3 p = p0;
    for (int it = 0; it < 60; ++it) {
        Vec3 g;
        const double F = level(p, &g);
        const double g2 = dot(g, g);
        if (g2 == 0.0) break;
        const Vec3 step = scale(g, F / g2);
        p = sub(p, step);
        if (norm(step) < 1e-13 * R0) break;
    }
    return p;
}

double EvansFung::max_curvature(const Vec3& p) const
{
    // Meridian (r, z)(th) = (R0 sin th, (R0/2) cos th g(sin^2 th)); th from the point.
    const double rr = std::min(1.0, std::sqrt(p[0] * p[0] + p[1] * p[1]) / R0);
    const double th0 = std::atan2(rr, (p[2] >= 0 ? 1.0 : -1.0) * std::sqrt(1.0 - rr * rr));
    auto rz = [&](double th, double& r, double& z) {
        const double s = std::sin(th) * std::sin(th);
        r = R0 * std::sin(th);
        z = 0.5 * R0 * std::cos(th) * (c0 + c1 * s + c2 * s * s);
    };
    const double h = 1e-4;
    const double th = std::min(kPi - 2 * h, std::max(2 * h, th0));
    double rm, zm, r0, z0, rp, zp;
    rz(th - h, rm, zm);
    rz(th, r0, z0);
    rz(th + h, rp, zp);
    const double r1 = (rp - rm) / (2 * h), z1 = (zp - zm) / (2 * h);
    const double r2 = (rp - 2 * r0 + rm) / (h * h), z2 = (zp - 2 * z0 + zm) / (h * h);
    const double sp = std::sqrt(r1 * r1 + z1 * z1);
    const double k_mer = std::abs(r1 * z2 - z1 * r2) / (sp * sp * sp);
    const double k_par = r0 > 1e-9 ? std::abs(z1) / (r0 * sp) : k_mer;
    return std::max(k_mer, k_par);
}

Vec3 EvansFung::normal(const Vec3& p) const
{
    Vec3 g;
    level(p, &g);
    return normalized(g);
}

// ---- sphere point sets -------------------------------------------------------------------------

bool is_icosahedral_count(int n, int* frequency)
{
    if (n < 12 || (n - 2) % 10 != 0) return false;
    const int k2 = (n - 2) / 10;
    const int k = int(std::lround(std::sqrt(double(k2))));
    if (k * k != k2) return false;
    if (frequency) *frequency = k;
    return true;
}

TriMesh icosphere(int n)
{
    if (n < 1) throw Error("icosphere: the frequency must be >= 1");
    const double g = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vec3> c = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    const std::vector<Tri> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    TriMesh m;
    // Vertices are shared between faces by their (rounded) position on the unit sphere.
    std::map<std::array<long long, 3>, int> index;
    auto vertex = [&](const Vec3& p) {
        const Vec3 u = normalized(p);
        const std::array<long long, 3> key{std::llround(u[0] * 1e9), std::llround(u[1] * 1e9), std::llround(u[2] * 1e9)};
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        index[key] = m.nv();
        m.x.push_back(u);
        return m.nv() - 1;
    };
    for (const auto& t : f) {
        const Vec3 A = c[t[0]], B = c[t[1]], C = c[t[2]];
        std::vector<std::vector<int>> id(n + 1);
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n - i; ++j) {
                const double a = double(n - i - j) / n, b = double(i) / n, cc = double(j) / n;
                id[i].push_back(vertex(add(add(scale(A, a), scale(B, b)), scale(C, cc))));
            }
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n - i; ++j) {
                m.t.push_back({id[i][j], id[i + 1][j], id[i][j + 1]});
                if (j + 1 < n - i) m.t.push_back({id[i + 1][j], id[i + 1][j + 1], id[i][j + 1]});
            }
    }
    if (m.nv() != 10 * n * n + 2) throw Error("icosphere: internal error in vertex sharing");
    // Orient outward.
    for (auto& t : m.t) {
        const Vec3 nrm = cross(sub(m.x[t[1]], m.x[t[0]]), sub(m.x[t[2]], m.x[t[0]]));
        if (dot(nrm, m.x[t[0]]) < 0) std::swap(t[1], t[2]);
    }
    return m;
}

std::vector<Vec3> spiral_points(int n)
{
    if (n < 4) throw Error("spiral_points: need at least 4 points");
    // Both poles plus n - 2 spiral points: a vertex on the symmetry axis of the mapped cell
    // makes the mesh's centre thickness exact.
    std::vector<Vec3> p(n);
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    p[0] = {0, 0, 1};
    p[n - 1] = {0, 0, -1};
    const int k = n - 2;
    for (int i = 0; i < k; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / k * (1.0 - 1.0 / k) - 1.0 / k; // inside (-1, 1)
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = golden * i;
        p[i + 1] = {r * std::cos(phi), r * std::sin(phi), z};
    }
    return p;
}

std::vector<Tri> convex_hull(const std::vector<Vec3>& p)
{
    const int n = int(p.size());
    if (n < 4) throw Error("convex_hull: need at least 4 points");
    double extent = 0.0;
    for (const auto& q : p) extent = std::max(extent, norm(sub(q, p[0])));
    const double eps = 1e-13 * extent;
    // Initial tetrahedron from extreme points.
    int i1 = 0;
    for (int i = 0; i < n; ++i)
        if (norm(sub(p[i], p[0])) > norm(sub(p[i1], p[0]))) i1 = i;
    int i2 = -1;
    double best = 0.0;
    for (int i = 0; i < n; ++i) {
        const double d = norm(cross(sub(p[i], p[0]), sub(p[i1], p[0])));
        if (d > best) { best = d; i2 = i; }
    }
    int i3 = -1;
    best = 0.0;
    const Vec3 n0 = cross(sub(p[i1], p[0]), sub(p[i2 < 0 ? 0 : i2], p[0]));
    for (int i = 0; i < n; ++i) {
        const double d = std::abs(dot(n0, sub(p[i], p[0])));
        if (d > best) { best = d; i3 = i; }
    }
    if (i2 < 0 || i3 < 0 || best <= eps * norm(n0)) throw Error("convex_hull: the points are coplanar");

    struct Face {
        int a, b, c;
        bool alive;
    };
    std::vector<Face> faces;
    std::unordered_map<std::uint64_t, int> edge_face;
    auto add_face = [&](int a, int b, int c) {
        faces.push_back({a, b, c, true});
        const int id = int(faces.size()) - 1;
        edge_face[edge_key(a, b)] = id;
        edge_face[edge_key(b, c)] = id;
        edge_face[edge_key(c, a)] = id;
    };
    auto visible = [&](const Face& f, const Vec3& q) {
        const Vec3 nrm = cross(sub(p[f.b], p[f.a]), sub(p[f.c], p[f.a]));
        return dot(nrm, sub(q, p[f.a])) > eps * norm(nrm);
    };
    {
        int a = 0, b = i1, c = i2, d = i3;
        const Vec3 nrm = cross(sub(p[b], p[a]), sub(p[c], p[a]));
        if (dot(nrm, sub(p[d], p[a])) > 0) std::swap(b, c);
        add_face(a, b, c);
        add_face(a, d, b);
        add_face(b, d, c);
        add_face(c, d, a);
    }
    std::vector<char> used(n, 0);
    used[0] = used[i1] = used[i2] = used[i3] = 1;
    std::vector<int> vis;
    std::vector<std::array<int, 2>> horizon;
    for (int q = 0; q < n; ++q) {
        if (used[q]) continue;
        vis.clear();
        for (int f = 0; f < int(faces.size()); ++f)
            if (faces[f].alive && visible(faces[f], p[q])) vis.push_back(f);
        if (vis.empty())
            throw Error("convex_hull: point " + std::to_string(q) +
                        " is not outside the hull of the others (the point set is not strictly convex)");
        std::vector<char> is_vis(faces.size(), 0);
        for (int f : vis) is_vis[f] = 1;
        horizon.clear();
        for (int f : vis) {
            const int e[3][2] = {{faces[f].a, faces[f].b}, {faces[f].b, faces[f].c}, {faces[f].c, faces[f].a}};
            for (const auto& uv : e) {
                const int twin = edge_face.at(edge_key(uv[1], uv[0]));
                if (!is_vis[twin]) horizon.push_back({uv[0], uv[1]});
            }
        }
        for (int f : vis) {
            faces[f].alive = false;
            edge_face.erase(edge_key(faces[f].a, faces[f].b));
            edge_face.erase(edge_key(faces[f].b, faces[f].c));
            edge_face.erase(edge_key(faces[f].c, faces[f].a));
        }
        for (const auto& e : horizon) add_face(e[0], e[1], q);
        used[q] = 1;
    }
    std::vector<Tri> out;
    for (const auto& f : faces)
        if (f.alive) out.push_back({f.a, f.b, f.c});
    return out;
}

// ---- relaxation ---------------------------------------------------------------------------------

std::vector<std::array<int, 2>> mesh_edges(const TriMesh& m)
{
    std::vector<std::array<int, 2>> e;
    e.reserve(3 * m.t.size());
    for (const auto& t : m.t)
        for (int k = 0; k < 3; ++k) {
            const int a = t[k], b = t[(k + 1) % 3];
            e.push_back({std::min(a, b), std::max(a, b)});
        }
    std::sort(e.begin(), e.end());
    e.erase(std::unique(e.begin(), e.end()), e.end());
    return e;
}

int delaunay_flips(TriMesh& m, const std::vector<Vec3>& nrm)
{
    int total = 0;
    std::vector<int> valence(m.nv(), 0);
    for (const auto& e : mesh_edges(m)) { ++valence[e[0]]; ++valence[e[1]]; }
    for (int pass = 0; pass < 100; ++pass) {
        std::unordered_map<std::uint64_t, int> dir;   // directed edge -> triangle
        std::set<std::uint64_t> undirected;
        for (int i = 0; i < m.nt(); ++i)
            for (int k = 0; k < 3; ++k) {
                const int a = m.t[i][k], b = m.t[i][(k + 1) % 3];
                dir[edge_key(a, b)] = i;
                undirected.insert(edge_key(std::min(a, b), std::max(a, b)));
            }
        std::vector<char> touched(m.nt(), 0);
        int flips = 0;
        for (int i = 0; i < m.nt(); ++i) {
            if (touched[i]) continue;
            for (int k = 0; k < 3 && !touched[i]; ++k) {
                const int a = m.t[i][k], b = m.t[i][(k + 1) % 3], c = m.t[i][(k + 2) % 3];
                auto it = dir.find(edge_key(b, a));
                if (it == dir.end()) continue;
                const int j = it->second;
                if (touched[j]) continue;
                int d = -1;
                for (int q = 0; q < 3; ++q)
                    if (m.t[j][q] != a && m.t[j][q] != b) d = m.t[j][q];
                if (d < 0 || d == c) continue;
                const double sum = angle_at(m.x[c], m.x[a], m.x[b]) + angle_at(m.x[d], m.x[a], m.x[b]);
                if (sum <= kPi + 1e-9) continue;
                if (undirected.count(edge_key(std::min(c, d), std::max(c, d)))) continue;
                if (valence[a] <= 4 || valence[b] <= 4) continue;
                const Tri t1{a, d, c}, t2{d, b, c};
                bool ok = true;
                for (const auto& t : {t1, t2}) {
                    const Vec3 tn = cross(sub(m.x[t[1]], m.x[t[0]]), sub(m.x[t[2]], m.x[t[0]]));
                    for (int q = 0; q < 3; ++q)
                        if (dot(tn, nrm[t[q]]) <= 0.0) ok = false;
                }
                if (!ok) continue;
                m.t[i] = t1;
                m.t[j] = t2;
                touched[i] = touched[j] = 1;
                --valence[a]; --valence[b]; ++valence[c]; ++valence[d];
                undirected.insert(edge_key(std::min(c, d), std::max(c, d)));
                undirected.erase(edge_key(std::min(a, b), std::max(a, b)));
                ++flips;
            }
        }
        total += flips;
        if (flips == 0) break;
    }
    return total;
}

template <class Surface>
void relax_on_surface(TriMesh& m, const Surface& s, int iterations, double beta)
{
    const int nv = m.nv();
    std::vector<Vec3> nrm(nv), f(nv);
    std::vector<double> w(nv, 1.0);
    std::vector<char> on_axis(nv, 0);
    for (int i = 0; i < nv; ++i) on_axis[i] = std::abs(m.x[i][0]) + std::abs(m.x[i][1]) < 1e-12;
    auto normals = [&] {
        for (int i = 0; i < nv; ++i) {
            nrm[i] = s.normal(m.x[i]);
            w[i] = beta > 0.0 ? std::pow(s.max_curvature(m.x[i]), -beta) : 1.0; // target length ~ kappa^-beta
        }
    };
    normals();
    if (iterations > 0) delaunay_flips(m, nrm);
    auto edges = mesh_edges(m);
    for (int it = 0; it < iterations; ++it) {
        double L = 0.0, W = 0.0;
        for (const auto& e : edges) {
            L += norm(sub(m.x[e[1]], m.x[e[0]]));
            W += 0.5 * (w[e[0]] + w[e[1]]);
        }
        L /= W;
        std::fill(f.begin(), f.end(), Vec3{0, 0, 0});
        for (const auto& e : edges) {
            const Vec3 d = sub(m.x[e[1]], m.x[e[0]]);
            const double l = norm(d);
            const Vec3 fe = scale(d, (l - L * 0.5 * (w[e[0]] + w[e[1]])) / l);
            f[e[0]] = add(f[e[0]], fe);
            f[e[1]] = sub(f[e[1]], fe);
        }
        for (int i = 0; i < nv; ++i) {
            if (on_axis[i]) continue; // vertices on the symmetry axis stay there (exact centre thickness)
            const Vec3 ft = sub(f[i], scale(nrm[i], dot(f[i], nrm[i])));
            m.x[i] = s.project(add(m.x[i], scale(ft, 0.1)));
        }
        normals();
        if (it % 10 == 9 || it + 1 == iterations) {
            if (delaunay_flips(m, nrm) > 0) edges = mesh_edges(m);
        }
    }
}

template void relax_on_surface<EvansFung>(TriMesh&, const EvansFung&, int, double);

namespace {
struct Sphere {
    double R;
    double rim = 0.0; ///< target edge length ~ 1 - rim sin^2(theta): denser towards the equator
    Vec3 project(const Vec3& p) const { return scale(normalized(p), R); }
    Vec3 normal(const Vec3& p) const { return normalized(p); }
    double max_curvature(const Vec3& p) const
    {
        const Vec3 u = normalized(p);
        return 1.0 / (R * (1.0 - rim * (u[0] * u[0] + u[1] * u[1])));
    }
};

TriMesh sphere_topology(int n, const std::string& method)
{
    int k = 0;
    const bool ico = is_icosahedral_count(n, &k);
    if (method == "icosahedral" && !ico)
        throw Error("mesh: " + std::to_string(n) + " vertices is not an icosahedral count 10 k^2 + 2 "
                    "(12, 42, 92, 162, 252, 362, 492, 642, ..., 2562); use method spiral or auto");
    if (method != "auto" && method != "icosahedral" && method != "spiral")
        throw Error("mesh: unknown generator method '" + method + "' (auto, icosahedral, spiral)");
    if (ico && method != "spiral") return icosphere(k);
    TriMesh m;
    m.x = spiral_points(n);
    m.t = convex_hull(m.x);
    return m;
}

} // namespace

TriMesh generate_rbc(const GeneratorOptions& o)
{
    if (o.vertices < 12 || o.vertices > 200000)
        throw Error("mesh: the vertex count must be between 12 and 200000 (got " + std::to_string(o.vertices) + ")");
    TriMesh m = sphere_topology(o.vertices, o.method);
    relax_on_surface(m, Sphere{1.0, o.rim_refinement}, o.sphere_iterations, o.rim_refinement > 0 ? 1.0 : 0.0);
    for (auto& p : m.x) p = o.shape.project(o.shape.from_sphere(p));
    relax_on_surface(m, o.shape, o.relax_iterations, o.curvature_adaptation);
    return m;
}

TriMesh generate_sphere(int n, double R)
{
    TriMesh m = sphere_topology(n, "auto");
    Sphere s{R, 0.0};
    for (auto& p : m.x) p = s.project(p);
    relax_on_surface(m, s, 100, 0.0);
    return m;
}

} // namespace hemoscale::membrane_sl
