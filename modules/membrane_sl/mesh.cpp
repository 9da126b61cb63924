// hemoscale — modules/membrane_sl/mesh.cpp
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

namespace hemoscale::membrane_sl {

namespace {

constexpr double kPi = 3.14159265358979323846;

inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalized(const Vec3& a) { return scale(a, 1.0 / norm(a)); }

inline std::uint64_t edge_key(int a, int b) { return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b); }

double angle_at(const Vec3& p, const Vec3& a, const Vec3& b)
{
    const Vec3 u = sub(a, p), v = sub(b, p);
    return std::atan2(norm(cross(u, v)), dot(u, v));
}

} // namespace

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

MeshQuality mesh_quality(const TriMesh& m)
{
    MeshQuality q;
    q.nv = m.nv();
    q.nt = m.nt();
    const auto edges = mesh_edges(m);
    std::vector<double> len;
    for (const auto& e : edges) len.push_back(norm(sub(m.x[e[1]], m.x[e[0]])));
    q.edge_min = *std::min_element(len.begin(), len.end());
    q.edge_max = *std::max_element(len.begin(), len.end());
    q.edge_mean = std::accumulate(len.begin(), len.end(), 0.0) / len.size();
    double var = 0.0;
    for (double l : len) var += (l - q.edge_mean) * (l - q.edge_mean);
    q.edge_cv = std::sqrt(var / len.size()) / q.edge_mean;
    q.angle_min_deg = 180.0;
    q.angle_max_deg = 0.0;
    std::vector<double> areas;
    for (const auto& t : m.t) {
        for (int k = 0; k < 3; ++k) {
            const double a = angle_at(m.x[t[k]], m.x[t[(k + 1) % 3]], m.x[t[(k + 2) % 3]]) * 180.0 / kPi;
            q.angle_min_deg = std::min(q.angle_min_deg, a);
            q.angle_max_deg = std::max(q.angle_max_deg, a);
        }
        areas.push_back(0.5 * norm(cross(sub(m.x[t[1]], m.x[t[0]]), sub(m.x[t[2]], m.x[t[0]]))));
    }
    const double am = std::accumulate(areas.begin(), areas.end(), 0.0) / areas.size();
    double av = 0.0;
    for (double a : areas) av += (a - am) * (a - am);
    q.area_cv = std::sqrt(av / areas.size()) / am;
    std::vector<int> val(m.nv(), 0);
    for (const auto& e : edges) { ++val[e[0]]; ++val[e[1]]; }
    q.valence_min = *std::min_element(val.begin(), val.end());
    q.valence_max = *std::max_element(val.begin(), val.end());
    q.area = mesh_area(m);
    q.volume = mesh_volume(m);
    return q;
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

// ---- shape metrics ----------------------------------------------------------------------------

namespace {
/// Parameters t of the intersections of the line o + t d with the mesh triangles.
void line_hits(const TriMesh& m, const Vec3& o, const Vec3& d, std::vector<double>& hits)
{
    hits.clear();
    for (const auto& t : m.t) {
        const Vec3 a = m.x[t[0]], e1 = sub(m.x[t[1]], a), e2 = sub(m.x[t[2]], a);
        const Vec3 pv = cross(d, e2);
        const double det = dot(e1, pv);
        if (std::abs(det) < 1e-300) continue;
        const Vec3 tv = sub(o, a);
        const double u = dot(tv, pv) / det;
        if (u < -1e-12 || u > 1.0 + 1e-12) continue;
        const Vec3 qv = cross(tv, e1);
        const double v = dot(d, qv) / det;
        if (v < -1e-12 || u + v > 1.0 + 1e-12) continue;
        hits.push_back(dot(e2, qv) / det);
    }
}
} // namespace

ShapeMetrics shape_metrics(const TriMesh& m)
{
    ShapeMetrics s;
    s.area = mesh_area(m);
    s.volume = mesh_volume(m);
    // Principal axes of the vertex cloud; the disc normal has the smallest spread.
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : m.x) c += Eigen::Vector3d(p[0], p[1], p[2]);
    c /= m.nv();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& p : m.x) {
        const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - c;
        C += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    const Eigen::Vector3d ax = es.eigenvectors().col(0); // smallest eigenvalue
    const Vec3 axis{ax[0], ax[1], ax[2]}, centre{c[0], c[1], c[2]};
    // In-plane projections; diameter = largest pairwise in-plane distance.
    std::vector<Vec3> q(m.nv());
    for (int i = 0; i < m.nv(); ++i) {
        const Vec3 d = sub(m.x[i], centre);
        q[i] = sub(d, scale(axis, dot(d, axis)));
    }
    double dmax = 0.0;
    for (int i = 0; i < m.nv(); ++i)
        for (int j = i + 1; j < m.nv(); ++j) dmax = std::max(dmax, norm(sub(q[i], q[j])));
    s.diameter = dmax;
    // Centre thickness: the thinnest line parallel to the axis within 0.1 D of it (a 41 x 41 grid of
    // lines), so a slightly tilted or off-centre axis still finds the dimples' closest approach.
    std::vector<double> hits;
    double tc = 0.0;
    bool found = false;
    Vec3 e1 = std::abs(axis[0]) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    e1 = normalized(sub(e1, scale(axis, dot(e1, axis))));
    const Vec3 e2 = cross(axis, e1);
    const int ng = 20;
    for (int i = -ng; i <= ng; ++i)
        for (int j = -ng; j <= ng; ++j) {
            const double u = 0.1 * dmax * i / ng, v = 0.1 * dmax * j / ng;
            if (u * u + v * v > 0.01 * dmax * dmax) continue;
            line_hits(m, add(centre, add(scale(e1, u), scale(e2, v))), axis, hits);
            if (hits.size() < 2) continue;
            const double t = *std::max_element(hits.begin(), hits.end()) - *std::min_element(hits.begin(), hits.end());
            if (!found || t < tc) tc = t;
            found = true;
        }
    s.centre_thickness = tc;
    // Max thickness: lines parallel to the axis through every vertex (slightly inside the rim).
    double tmax = 0.0;
    for (int i = 0; i < m.nv(); ++i) {
        line_hits(m, add(centre, scale(q[i], 0.999)), axis, hits);
        if (hits.size() >= 2)
            tmax = std::max(tmax, *std::max_element(hits.begin(), hits.end()) -
                                      *std::min_element(hits.begin(), hits.end()));
    }
    s.max_thickness = tmax;
    return s;
}

bool BiconcaveCheck::pass(double tol) const
{
    return std::abs(diameter_err) <= tol && std::abs(centre_err) <= tol && std::abs(max_err) <= tol;
}

std::string BiconcaveCheck::describe() const
{
    std::ostringstream o;
    o << "relative errors vs Evans-Fung: diameter " << diameter_err << ", centre thickness " << centre_err
      << ", max thickness " << max_err;
    return o.str();
}

BiconcaveCheck check_biconcave(const ShapeMetrics& s)
{
    // validation-data.md section 2: 2 R0 = 7.82 um, 2 z(0) = 0.810 um, max 2.566 um.
    BiconcaveCheck c;
    c.diameter_err = s.diameter / 7.82 - 1.0;
    c.centre_err = s.centre_thickness / 0.810 - 1.0;
    c.max_err = s.max_thickness / 2.566 - 1.0;
    return c;
}

// ---- I/O -------------------------------------------------------------------------------------------

namespace {

struct LineReader {
    std::istream& in;
    std::string path;
    int line = 0;
    /// Next non-empty line without comments; false at end.
    bool next(std::string& out, bool strip_comments = true)
    {
        while (std::getline(in, out)) {
            ++line;
            if (strip_comments) {
                const auto h = out.find('#');
                if (h != std::string::npos) out.erase(h);
            }
            if (out.find_first_not_of(" \t\r") != std::string::npos) return true;
        }
        return false;
    }
    [[noreturn]] void fail(const std::string& msg) const
    {
        throw Error(path + ":" + std::to_string(line) + ": " + msg);
    }
};

void add_polygon(TriMesh& m, const std::vector<long>& idx, const LineReader& r)
{
    if (idx.size() < 3) r.fail("a face needs at least 3 vertices");
    for (long i : idx)
        if (i < 0 || i >= m.nv())
            r.fail("vertex index " + std::to_string(i) + " is out of range (the file has " + std::to_string(m.nv()) +
                   " vertices)");
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) m.t.push_back({int(idx[0]), int(idx[k]), int(idx[k + 1])});
}

TriMesh read_off(std::istream& in, const std::string& path)
{
    LineReader r{in, path};
    std::string l;
    if (!r.next(l)) r.fail("empty file");
    std::istringstream head(l);
    std::string magic;
    head >> magic;
    if (magic != "OFF") r.fail("an OFF file starts with 'OFF' (got '" + magic + "')");
    long nv = -1, nf = -1, ne = 0;
    if (!(head >> nv >> nf >> ne)) {
        if (!r.next(l)) r.fail("missing the vertex and face counts");
        std::istringstream c(l);
        if (!(c >> nv >> nf)) r.fail("expected '<vertices> <faces> <edges>'");
    }
    if (nv < 4 || nf < 4) r.fail("a closed mesh needs at least 4 vertices and 4 faces");
    TriMesh m;
    for (long i = 0; i < nv; ++i) {
        if (!r.next(l)) r.fail("the file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
        std::istringstream v(l);
        Vec3 p;
        if (!(v >> p[0] >> p[1] >> p[2])) r.fail("expected three coordinates");
        m.x.push_back(p);
    }
    for (long f = 0; f < nf; ++f) {
        if (!r.next(l)) r.fail("the file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
        std::istringstream v(l);
        long k;
        if (!(v >> k) || k < 3) r.fail("expected a face '<n> <i1> ... <in>' with n >= 3");
        std::vector<long> idx(k);
        for (auto& i : idx)
            if (!(v >> i)) r.fail("the face lists fewer than " + std::to_string(k) + " vertex indices");
        add_polygon(m, idx, r);
    }
    return m;
}

template <class T>
T read_le(std::istream& in)
{
    T v;
    in.read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
}

double read_scalar(std::istream& in, const std::string& type, bool binary)
{
    if (!binary) {
        double v;
        in >> v;
        return v;
    }
    if (type == "float" || type == "float32") return read_le<float>(in);
    if (type == "double" || type == "float64") return read_le<double>(in);
    if (type == "uchar" || type == "uint8" || type == "char" || type == "int8") return double(read_le<unsigned char>(in));
    if (type == "short" || type == "int16") return read_le<std::int16_t>(in);
    if (type == "ushort" || type == "uint16") return read_le<std::uint16_t>(in);
    if (type == "int" || type == "int32") return read_le<std::int32_t>(in);
    if (type == "uint" || type == "uint32") return read_le<std::uint32_t>(in);
    throw Error("PLY: unsupported property type '" + type + "'");
}

TriMesh read_ply(std::istream& in, const std::string& path)
{
    LineReader r{in, path};
    std::string l;
    r.next(l, false);
    bool binary = false;
    long nv = -1, nf = -1;
    std::vector<std::pair<std::string, std::string>> vprops; // (type, name)
    std::string list_count, list_index, current;
    while (true) {
        if (!r.next(l, false)) r.fail("the PLY header has no end_header");
        std::istringstream h(l);
        std::string w;
        h >> w;
        if (w == "format") {
            std::string f;
            h >> f;
            if (f == "binary_little_endian") binary = true;
            else if (f != "ascii") r.fail("PLY format '" + f + "' is not supported (ascii, binary_little_endian)");
        } else if (w == "element") {
            long n;
            h >> current >> n;
            if (current == "vertex") nv = n;
            else if (current == "face") nf = n;
            else r.fail("PLY element '" + current + "' is not supported (vertex, face)");
        } else if (w == "property") {
            std::string type, name;
            h >> type;
            if (type == "list") {
                h >> list_count >> list_index >> name;
                if (current != "face") r.fail("list properties are only supported on faces");
            } else {
                h >> name;
                if (current == "vertex") vprops.push_back({type, name});
                else r.fail("face properties other than the vertex index list are not supported");
            }
        } else if (w == "end_header") {
            break;
        }
    }
    if (nv < 4 || nf < 4) r.fail("a closed mesh needs at least 4 vertices and 4 faces");
    int ix = -1, iy = -1, iz = -1;
    for (int k = 0; k < int(vprops.size()); ++k) {
        if (vprops[k].second == "x") ix = k;
        if (vprops[k].second == "y") iy = k;
        if (vprops[k].second == "z") iz = k;
    }
    if (ix < 0 || iy < 0 || iz < 0) r.fail("the vertex element needs properties x, y and z");
    TriMesh m;
    std::vector<double> vals(vprops.size());
    for (long i = 0; i < nv; ++i) {
        if (!binary) {
            if (!r.next(l)) r.fail("the file ends inside the vertex list");
            std::istringstream v(l);
            for (auto& x : vals)
                if (!(v >> x)) r.fail("a vertex line has fewer values than the header declares");
        } else {
            for (std::size_t k = 0; k < vals.size(); ++k) vals[k] = read_scalar(in, vprops[k].first, true);
        }
        m.x.push_back({vals[ix], vals[iy], vals[iz]});
    }
    for (long f = 0; f < nf; ++f) {
        std::vector<long> idx;
        if (!binary) {
            if (!r.next(l)) r.fail("the file ends inside the face list");
            std::istringstream v(l);
            long k;
            if (!(v >> k) || k < 3) r.fail("expected a face '<n> <i1> ... <in>' with n >= 3");
            idx.resize(k);
            for (auto& i : idx)
                if (!(v >> i)) r.fail("the face lists fewer vertex indices than its count");
        } else {
            const long k = long(read_scalar(in, list_count, true));
            idx.resize(k);
            for (auto& i : idx) i = long(read_scalar(in, list_index, true));
            if (!in) r.fail("the binary face list is truncated");
        }
        add_polygon(m, idx, r);
    }
    return m;
}

} // namespace

TriMesh read_mesh(const std::string& path, double scale_to_um)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open the mesh file '" + path + "'");
    std::string first;
    std::getline(in, first);
    in.seekg(0);
    TriMesh m;
    if (first.rfind("OFF", 0) == 0) m = read_off(in, path);
    else if (first.rfind("ply", 0) == 0) m = read_ply(in, path);
    else throw Error(path + ": not an OFF or PLY file (the first line is neither 'OFF' nor 'ply')");
    for (auto& p : m.x) p = scale(p, scale_to_um);
    for (const auto& p : m.x)
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw Error(path + ": a vertex coordinate is not a finite number");
    const TopologyCheck c = check_topology(m);
    if (!c.closed_manifold())
        throw Error(path + ": the membrane must be a closed, consistently oriented triangle mesh of genus 0: " +
                    c.describe());
    if (c.signed_volume < 0.0)
        for (auto& t : m.t) std::swap(t[1], t[2]); // inward-facing file: turn outward
    return m;
}

void write_off(const TriMesh& m, const std::string& path)
{
    std::ofstream o(path);
    if (!o) throw Error("cannot write '" + path + "'");
    o.precision(17);
    o << "OFF\n" << m.nv() << " " << m.nt() << " 0\n";
    for (const auto& p : m.x) o << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& t : m.t) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

} // namespace hemoscale::membrane_sl
