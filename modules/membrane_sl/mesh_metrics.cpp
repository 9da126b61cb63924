// hemoscale — modules/membrane_sl/mesh_metrics.cpp
// Mesh quality and shape metrics (diameter, centre and maximum thickness against Evans-Fung).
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

} // namespace hemoscale::membrane_sl
