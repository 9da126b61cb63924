// hemoscale — modules/membrane_sl/mesh.hpp
/// \file
/// \brief Closed triangulated membrane meshes: generation on the Evans-Fung biconcave shape,
/// relaxation, quality statistics, topology checks and OFF/PLY input.
///
/// Lengths in this file are in micrometres (the generator's natural scale); the module converts
/// to SI when it builds its cells. Triangles are oriented counter-clockwise seen from outside.
#pragma once
#include <array>
#include <string>
#include <vector>

namespace hemoscale::membrane_sl {

using Vec3 = std::array<double, 3>;
using Tri = std::array<int, 3>;

struct TriMesh {
    std::vector<Vec3> x;   ///< vertex positions (um)
    std::vector<Tri> t;    ///< triangles, outward orientation
    int nv() const { return int(x.size()); }
    int nt() const { return int(t.size()); }
};

/// Evans & Fung (1972) biconcave shape, validation-data.md section 2:
/// z(r) = +-(R0/2) sqrt(1 - rho^2) (c0 + c1 rho^2 + c2 rho^4), rho = r/R0.
struct EvansFung {
    double R0 = 3.91, c0 = 0.2072, c1 = 2.0026, c2 = -1.1228; ///< R0 in um
    /// Half thickness z(r) >= 0 (um) for r <= R0.
    double half_thickness(double r) const;
    /// Level set 4z^2/R0^2 - (1 - rho^2) g(rho)^2 (zero on the surface) and its gradient (1/um).
    double level(const Vec3& p, Vec3* grad = nullptr) const;
    /// Map a unit-sphere point (polar angle from z) onto the surface: x,y = R0 sin(th)(cos, sin)(phi),
    /// z = (R0/2) cos(th) g(sin^2 th). Orientation preserving; g > 0 on [0, 1].
    Vec3 from_sphere(const Vec3& s) const;
    /// Newton projection onto the zero level set along the gradient.
    Vec3 project(const Vec3& p) const;
    /// Largest principal curvature (1/um) at a surface point (surface of revolution formulas).
    double max_curvature(const Vec3& p) const;
    /// Outward unit normal (gradient direction) at a point on or near the surface.
    Vec3 normal(const Vec3& p) const;
};

// ---- point sets and triangulations on the unit sphere --------------------------------------

/// Class-I geodesic sphere of frequency n (each icosahedron edge cut into n): 10 n^2 + 2 vertices.
TriMesh icosphere(int frequency);
/// Fibonacci-spiral point set of n points on the unit sphere.
std::vector<Vec3> spiral_points(int n);
/// Convex hull of points in general position (incremental, O(n * faces)); every point of a
/// strictly convex set becomes a vertex. Faces oriented outward. Throws Error on degenerate input.
std::vector<Tri> convex_hull(const std::vector<Vec3>& p);

// ---- the RBC generator --------------------------------------------------------------------

struct GeneratorOptions {
    int vertices = 613;
    std::string method = "auto";  ///< "auto" (icosahedral when Nv = 10 n^2 + 2), "icosahedral", "spiral"
    int sphere_iterations = 200;  ///< relaxation sweeps on the unit sphere before the mapping
    double rim_refinement = 0.2;  ///< sphere edge length ~ 1 - rim sin^2(theta) before the mapping
    int relax_iterations = 0;     ///< tangential spring relaxation sweeps with Delaunay edge flips
    double curvature_adaptation = 0.0; ///< target edge length ~ kappa_max^-beta (0: uniform)
    EvansFung shape;
};
/// A closed mesh on the Evans-Fung surface, vertices exactly on it, relaxed for quality.
TriMesh generate_rbc(const GeneratorOptions& o);
/// A sphere mesh of radius R (um) with n vertices (spiral + hull, or icosahedral when 10 n^2 + 2).
TriMesh generate_sphere(int n, double R);
/// True when n = 10 k^2 + 2 for some k >= 1 (and sets k).
bool is_icosahedral_count(int n, int* frequency = nullptr);

/// Tangential relaxation on a surface given by a projector, a normal and a curvature: spring forces toward
/// equal edge lengths, moved in the tangent plane and projected back; Delaunay flips between sweeps.
template <class Surface>
void relax_on_surface(TriMesh& m, const Surface& s, int iterations, double beta = 0.0);
/// Flip edges whose opposite angles sum to more than pi (as long as the flip keeps the mesh a
/// manifold, valences >= 4 and both new triangles facing outward). Returns flips done.
int delaunay_flips(TriMesh& m, const std::vector<Vec3>& surface_normals);

// ---- topology, geometry and quality ----------------------------------------------------------

struct TopologyCheck {
    int euler = 0;                 ///< V - E + F
    long edges = 0;
    long non_manifold_edges = 0;   ///< edges not shared by exactly two triangles
    long inconsistent_edges = 0;   ///< edges used twice in the same direction
    long degenerate_triangles = 0; ///< repeated vertex index or zero area
    long unused_vertices = 0;
    double signed_volume = 0.0;    ///< > 0 for outward orientation (um^3)
    bool closed_manifold() const { return euler == 2 && non_manifold_edges == 0 && inconsistent_edges == 0 &&
                                          degenerate_triangles == 0 && unused_vertices == 0; }
    std::string describe() const;
};
TopologyCheck check_topology(const TriMesh& m);

double mesh_area(const TriMesh& m);
double mesh_volume(const TriMesh& m);   ///< signed, divergence theorem

/// Unique undirected edges (a < b), in a fixed order (sorted).
std::vector<std::array<int, 2>> mesh_edges(const TriMesh& m);

struct MeshQuality {
    int nv = 0, nt = 0;
    double edge_min = 0, edge_max = 0, edge_mean = 0, edge_cv = 0;  ///< um, cv = std/mean
    double angle_min_deg = 0, angle_max_deg = 0;
    double area_cv = 0;             ///< triangle area std/mean
    int valence_min = 0, valence_max = 0;
    double area = 0, volume = 0;    ///< um^2, um^3
};
MeshQuality mesh_quality(const TriMesh& m);

/// Shape of a (possibly deformed) cell: principal axes from the vertex cloud (smallest-inertia
/// axis = the disc normal), diameter = largest in-plane extent, thickness along the normal.
struct ShapeMetrics {
    double diameter = 0;            ///< um, max extent perpendicular to the disc axis
    double centre_thickness = 0;    ///< um, mesh thickness along the axis through the centroid
    double max_thickness = 0;       ///< um, max over in-plane positions of the thickness
    double area = 0, volume = 0;
};
ShapeMetrics shape_metrics(const TriMesh& m);

/// Result of comparing a shape with Evans-Fung (validation-data.md section 2).
struct BiconcaveCheck {
    double diameter_err = 0, centre_err = 0, max_err = 0; ///< relative errors
    bool pass(double tol) const;
    std::string describe() const;
};
/// Reference values: diameter 2 R0 = 7.82 um, centre thickness 0.810 um, max thickness 2.566 um.
BiconcaveCheck check_biconcave(const ShapeMetrics& s);

// ---- input / output ------------------------------------------------------------------------

/// Read an ASCII OFF or ASCII/binary-little-endian PLY triangle mesh (polygons are fan-split).
/// Coordinates are multiplied by `scale_to_um`. Throws Error with the file and line on bad input.
TriMesh read_mesh(const std::string& path, double scale_to_um = 1.0);
void write_off(const TriMesh& m, const std::string& path);

/// A cup-shaped (stomatocyte-like) reference from an axisymmetric biconcave mesh about z: the
/// midsurface is bent to z_m = b r^2/R0 and each vertex keeps its half-thickness along the bent
/// midsurface's normal. Used to show that the biconcave shape check can fail.
TriMesh bend_into_cup(const TriMesh& m, double b, double R0 = 3.91);

/// Translate so the vertex centroid is at the origin.
void centre_mesh(TriMesh& m);

} // namespace hemoscale::membrane_sl
