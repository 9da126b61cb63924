// hemoscale — modules/membrane_sl/packing.cpp
#include "packing.hpp"
#include "mesh_vec.hpp"

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/h5_support.hpp"
#include "core/log.hpp"
#include "core/philox.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace hemoscale::membrane_sl {

using namespace hemoscale::h5support;

namespace {

using namespace mesh_vec;

struct Box {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
};
Box box_of(const std::vector<Vec3>& x, double dxs = 0.0)
{
    Box b;
    for (const auto& p : x)
        for (int k = 0; k < 3; ++k) {
            b.lo[k] = std::min(b.lo[k], p[k] + (k == 0 ? dxs : 0.0));
            b.hi[k] = std::max(b.hi[k], p[k] + (k == 0 ? dxs : 0.0));
        }
    return b;
}
double box_gap(const Box& a, const Box& b)
{
    double g = 0.0;
    for (int k = 0; k < 3; ++k) g = std::max({g, a.lo[k] - b.hi[k], b.lo[k] - a.hi[k]});
    return g;
}
bool in_box(const Vec3& p, const Box& b, double pad)
{
    for (int k = 0; k < 3; ++k)
        if (p[k] < b.lo[k] - pad || p[k] > b.hi[k] + pad) return false;
    return true;
}

} // namespace

Quat random_rotation(double u1, double u2, double u3)
{
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const double t2 = 2.0 * kPi * u2, t3 = 2.0 * kPi * u3;
    return {b * std::cos(t3), a * std::sin(t2), a * std::cos(t2), b * std::sin(t3)};
}

Quat normalised(const Quat& q)
{
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(n > 1e-12)) throw Error("a rotation quaternion (w x y z) has zero length");
    return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

Vec3 rotate(const Quat& q, const Vec3& v)
{
    // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z).
    const Vec3 u{q[1], q[2], q[3]};
    const Vec3 t = cross(u, v);
    const Vec3 t2 = cross(u, t);
    return {v[0] + 2.0 * (q[0] * t[0] + t2[0]), v[1] + 2.0 * (q[0] * t[1] + t2[1]), v[2] + 2.0 * (q[0] * t[2] + t2[2])};
}

double TubeGeometry::volume() const { return kPi * radius * radius * length; }

Insertion insert_cells(int n, double rb, double scale, double gap, const TubeGeometry& tube, std::uint64_t seed,
                       long max_attempts)
{
    Insertion ins;
    const double rs = scale * rb;             // shrunken bounding radius
    const double rc = tube.radius - rs - gap; // centres stay in this disc
    ins.sphere_fraction = n * 4.0 / 3.0 * kPi * rs * rs * rs / tube.volume();
    auto fixes = [&]() {
        return log::fmt("lower cells.hematocrit, lengthen the tube (domain.length), lower cells.growth_from (now ", scale,
                        ") or cells.insert_gap (now ", gap, " um)");
    };
    if (!(rc > 0.0))
        throw Error(log::fmt("cells.placement: random: a shrunken cell's bounding sphere (radius ", rs, " um = ", scale,
                             " x ", rb, " um) plus the gap ", gap, " um does not fit in the tube of radius ", tube.radius,
                             " um; lower cells.growth_from or cells.insert_gap, or widen the tube"));
    if (!(2.0 * rs + gap < tube.length))
        throw Error(log::fmt("cells.placement: random: the tube (", tube.length, " um long, periodic) is shorter than a "
                             "shrunken cell's bounding sphere (", 2.0 * rs + gap, " um with the gap); lengthen the tube"));
    const double dmin = 2.0 * rs + gap;
    for (int c = 0; c < n; ++c) {
        bool placed = false;
        for (long a = 0; a < max_attempts && !placed; ++a) {
            ++ins.attempts;
            double u[4], w[4];
            uniforms4(seed, std::uint64_t(c), std::uint64_t(a), 0, Purpose::Placement, u);
            uniforms4(seed, std::uint64_t(c), std::uint64_t(a), 1, Purpose::Placement, w);
            const double r = rc * std::sqrt(u[1]), th = 2.0 * kPi * u[2];
            const Vec3 x{tube.x_lo + tube.length * u[0], r * std::cos(th), r * std::sin(th)};
            bool ok = true;
            for (std::size_t j = 0; j < ins.centres.size() && ok; ++j) {
                Vec3 d = sub(x, ins.centres[j]);
                d[0] -= tube.length * std::round(d[0] / tube.length); // nearest periodic image
                ok = dot(d, d) >= dmin * dmin;
            }
            if (!ok) continue;
            ins.centres.push_back(x);
            ins.rotations.push_back(random_rotation(w[0], w[1], w[2]));
            placed = true;
        }
        if (!placed)
            throw Error(log::fmt("cells.placement: random: cell ", c, " of ", n, " found no place in ", max_attempts,
                                 " trials (cells.insert_attempts): the shrunken bounding spheres would fill ",
                                 ins.sphere_fraction, " of the tube (random sequential insertion of spheres jams near "
                                 "0.38, and a tube's walls lower that); ", fixes()));
    }
    return ins;
}

double winding_number(const TriMesh& m, const Vec3& p)
{
    double omega = 0.0;
    for (const auto& t : m.t) {
        const Vec3 a = sub(m.x[t[0]], p), b = sub(m.x[t[1]], p), c = sub(m.x[t[2]], p);
        omega += geometry::solid_angle(a.data(), b.data(), c.data());
    }
    return omega / (4.0 * kPi);
}

double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c)
{
    const Vec3 A = sub(a, p), B = sub(b, p), C = sub(c, p);
    return geometry::origin_triangle_distance(A.data(), B.data(), C.data());
}

PackingReport packing_report(const std::vector<TriMesh>& meshes, const TubeGeometry& tube, double near)
{
    PackingReport r;
    r.cells = int(meshes.size());
    r.tube_volume = tube.volume();
    r.min_gap_cells = std::numeric_limits<double>::infinity();
    r.min_gap_wall = std::numeric_limits<double>::infinity();
    std::vector<Box> boxes;
    for (const auto& m : meshes) {
        r.cell_volume += mesh_volume(m);
        boxes.push_back(box_of(m.x));
        for (const auto& p : m.x) {
            const double g = tube.radius - std::hypot(p[1], p[2]);
            r.min_gap_wall = std::min(r.min_gap_wall, g);
            if (!(g > 0.0)) ++r.vertices_outside_lumen;
        }
    }
    r.hematocrit = r.cell_volume / r.tube_volume;
    // Every ordered pair (a's vertices against b's surface), b at its periodic images -L, 0, +L.
    for (int a = 0; a < r.cells; ++a)
        for (int b = 0; b < r.cells; ++b) {
            if (a == b) continue;
            for (int img = -1; img <= 1; ++img) {
                const double s = img * tube.length;
                const Box bb = box_of(meshes[b].x, s);
                if (box_gap(boxes[a], bb) > near) continue;
                TriMesh mb = meshes[b];
                for (auto& q : mb.x) q[0] += s;
                for (const auto& p : meshes[a].x) {
                    if (!in_box(p, bb, near)) continue;
                    if (winding_number(mb, p) > 0.5) ++r.vertices_inside_other;
                    for (const auto& t : mb.t)
                        r.min_gap_cells =
                            std::min(r.min_gap_cells, point_triangle_distance(p, mb.x[t[0]], mb.x[t[1]], mb.x[t[2]]));
                }
            }
        }
    // Pairs not searched are at least `near` apart: a larger searched gap is reported as `near`.
    if (r.cells > 1) r.min_gap_cells = std::min(r.min_gap_cells, near);
    return r;
}

std::string PackingReport::text() const
{
    std::ostringstream o;
    o.precision(6);
    o << cells << " cells, tube hematocrit " << hematocrit << " (cell volume " << cell_volume << " um^3 / tube "
      << tube_volume << " um^3); smallest gap cell-cell " << min_gap_cells << " um, cell-wall " << min_gap_wall
      << " um; vertices inside another cell " << vertices_inside_other << ", outside the lumen "
      << vertices_outside_lumen;
    return o.str();
}

void write_packed(const std::string& path, const std::vector<TriMesh>& meshes, const PackingReport& r)
{
    h5_init();
    std::vector<double> xs;
    std::vector<int> ts, off{0};
    for (const auto& m : meshes) {
        const int vo = off.back();
        for (const auto& p : m.x) xs.insert(xs.end(), p.begin(), p.end());
        for (const auto& t : m.t)
            for (int k = 0; k < 3; ++k) ts.push_back(t[k] + vo);
        off.push_back(vo + m.nv());
    }
    const std::string what = "packed cells '" + path + "'";
    H5Id f(check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + what), H5Fclose);
    auto put = [&](const char* name, hid_t ft, hid_t mt, const void* data, hsize_t rows, hsize_t cols) {
        const hsize_t dims[2] = {rows, cols};
        H5Id sp(check_id(H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr), what), H5Sclose);
        H5Id ds(check_id(H5Dcreate2(f.get(), name, ft, sp.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what),
                H5Dclose);
        check(H5Dwrite(ds.get(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + what);
    };
    put("vertices", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, xs.data(), xs.size() / 3, 3);
    put("triangles", H5T_STD_I32LE, H5T_NATIVE_INT, ts.data(), ts.size() / 3, 3);
    put("cell_offsets", H5T_STD_I32LE, H5T_NATIVE_INT, off.data(), off.size(), 1);
    write_attribute(f.get(), "hematocrit", r.hematocrit, what);
    write_attribute(f.get(), "min_gap_cells_um", r.min_gap_cells, what);
    write_attribute(f.get(), "min_gap_wall_um", r.min_gap_wall, what);
    write_attribute(f.get(), "report", r.text(), what);
    f.close(what);
}

PackedCells read_packed(const std::string& path)
{
    h5_init();
    const std::string what = "cells.file '" + path + "'";
    const hid_t fid = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (fid < 0)
        throw Error(what + ": cannot open it as HDF5; give a file written by `hemoscale pack` (or a membrane snapshot)");
    H5Id f(fid, H5Fclose);
    auto get = [&](const char* name, hid_t mt, int cols, auto& out) {
        if (H5Lexists(f.get(), name, H5P_DEFAULT) <= 0) throw Error(what + ": no dataset '" + name + "'");
        H5Id ds(check_id(H5Dopen2(f.get(), name, H5P_DEFAULT), what), H5Dclose);
        H5Id sp(check_id(H5Dget_space(ds.get()), what), H5Sclose);
        hsize_t dims[2] = {0, 1};
        const int nd = H5Sget_simple_extent_ndims(sp.get());
        H5Sget_simple_extent_dims(sp.get(), dims, nullptr);
        if ((cols > 1 && (nd != 2 || int(dims[1]) != cols)) || (cols == 1 && nd != 1))
            throw Error(what + ": dataset '" + name + "' has the wrong shape");
        out.resize(dims[0] * cols);
        check(H5Dread(ds.get(), mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read " + what);
    };
    std::vector<double> xs;
    std::vector<int> ts, off;
    get("vertices", H5T_NATIVE_DOUBLE, 3, xs);
    get("triangles", H5T_NATIVE_INT, 3, ts);
    get("cell_offsets", H5T_NATIVE_INT, 1, off);
    const long nv = long(xs.size() / 3);
    if (off.size() < 2 || off.front() != 0 || off.back() != nv)
        throw Error(what + ": cell_offsets do not cover the vertices");
    PackedCells pc;
    pc.x.resize(off.size() - 1);
    pc.t.resize(off.size() - 1);
    for (std::size_t c = 0; c + 1 < off.size(); ++c) {
        if (off[c + 1] <= off[c]) throw Error(what + ": cell_offsets are not increasing");
        for (int v = off[c]; v < off[c + 1]; ++v) pc.x[c].push_back({xs[3 * v], xs[3 * v + 1], xs[3 * v + 2]});
    }
    for (std::size_t t = 0; t < ts.size() / 3; ++t) {
        const int a = ts[3 * t];
        const auto c = std::size_t(std::upper_bound(off.begin(), off.end(), a) - off.begin()) - 1;
        if (c >= pc.x.size()) throw Error(what + ": a triangle refers to no cell");
        std::array<int, 3> tl{};
        for (int k = 0; k < 3; ++k) {
            const int v = ts[3 * t + k];
            if (v < off[c] || v >= off[c + 1]) throw Error(what + ": a triangle spans two cells");
            tl[k] = v - off[c];
        }
        pc.t[c].push_back(tl);
    }
    for (const auto& p : xs)
        if (!std::isfinite(p)) throw Error(what + ": a vertex position is not finite");
    return pc;
}

} // namespace hemoscale::membrane_sl
