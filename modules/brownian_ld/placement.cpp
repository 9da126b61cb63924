// hemoscale — modules/brownian_ld/placement.cpp
/// \file
/// \brief Where the particles start: uniform in the lumen (keyed by id, the same on every
/// rank), clear of the cells, or from a file; and the wall clearance check of a placement.
#include "brownian_ld.hpp"

#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/log.hpp"
#include "core/wall.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace hemoscale::brownian_ld {

namespace {
constexpr double two_pi = 2.0 * pi;
} // namespace

namespace {
/// Smallest wall clearance (m) and NaN count of positions x [n][3] (node coordinates).
std::pair<double, long> clearance(const Domain& domain, const Vec3View& x, long n, double dx, double dp)
{
    const auto o = domain.origin();
    double best = std::numeric_limits<double>::infinity();
    long nan = 0;
    for (long i = 0; i < n; ++i) {
        const std::array<double, 3> p{o[0] + x(i, 0) * dx, o[1] + x(i, 1) * dx, o[2] + x(i, 2) * dx};
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) { ++nan; continue; }
        best = std::min(best, domain.wall_distance(p) - 0.5 * dp);
    }
    return {best, nan};
}
} // namespace

void BrownianLD::seed()
{
    // Every rank places every particle (keyed by id, so the same on all), then keeps its slab's.
    const long N = n_global_;
    const Vec3View x("brownian_ld::seed_x", N);
    const auto o = domain_.origin();
    const auto nn = domain_.nodes();
    const std::string region = params_.string("placement.region");
    const double dx = dx_;
    if (region == "file") {
        for (long i = 0; i < N; ++i)
            for (int d = 0; d < 3; ++d) x(i, d) = (x0_file_[3 * i + d] - o[d]) / dx;
        x0_file_.clear();
    } else if (region == "point") {
        const auto& c = params_.list("placement.point");
        const double p0 = (c[0] * 1e-6 - o[0]) / dx, p1 = (c[1] * 1e-6 - o[1]) / dx, p2 = (c[2] * 1e-6 - o[2]) / dx;
        Kokkos::parallel_for("brownian_ld::seed_point", Kokkos::RangePolicy<>(0, N), KOKKOS_LAMBDA(const long i) {
            x(i, 0) = p0;
            x(i, 1) = p1;
            x(i, 2) = p2;
        });
    } else {
        // Uniform in the region, one Philox draw per particle keyed by its id (step 0, purpose Seed);
        // with placement.avoid, draw a = 1, 2, ... (keyed by a in the step slot) until one is out of
        // every cell by d_p/2 + cell_gap: each particle its own keys, so the same on any thread or rank.
        const std::uint64_t seed = seed_;
        const int shape = int(domain_.shape());
        const double frac = params_.real("placement.radius_fraction");
        const double rmax = shape == int(Shape::Tube) ? frac * domain_.tube_radius() / dx
                                                      : 0.5 * frac * domain_.channel_height() / dx;
        const double yc = -o[1] / dx, zc = -o[2] / dx;
        const double lx = double(nn[0]), ly = double(nn[1]), lz = double(nn[2]);
        // Cells to keep out of: a bounding sphere per cell (centroid, largest vertex distance) for
        // the quick rejection, then the winding number (core/geometry.hpp) and the nearest triangle.
        const SurfaceMesh* m = avoid_mesh_;
        const long nc = m ? m->ncells : 0;
        Kokkos::View<double* [4]> sph("brownian_ld::seed_cells", nc);
        Kokkos::View<int*> toff("brownian_ld::seed_tri_off", nc + 1);
        const Vec3View mx = m ? m->x : Vec3View();
        const TriView mt = m ? m->tri : TriView();
        for (long c = 0; c < nc; ++c) {
            double cen[3] = {0, 0, 0}, r2 = 0;
            const int v0 = m->vert_off[c], v1 = m->vert_off[c + 1];
            for (int v = v0; v < v1; ++v)
                for (int d = 0; d < 3; ++d) cen[d] += mx(v, d) / double(v1 - v0);
            for (int v = v0; v < v1; ++v) {
                double q = 0;
                for (int d = 0; d < 3; ++d) q += (mx(v, d) - cen[d]) * (mx(v, d) - cen[d]);
                r2 = std::max(r2, q);
            }
            for (int d = 0; d < 3; ++d) sph(c, d) = cen[d];
            sph(c, 3) = std::sqrt(r2);
            toff(c) = m->tri_off[c];
        }
        if (m) toff(nc) = m->tri_off[nc];
        const double clear = (0.5 * dp_ + (m ? params_.real("placement.cell_gap") : 0.0)) / dx;
        const int attempts = m ? int(params_.integer("placement.attempts")) : 1;
        const bool perx = domain_.periodic()[0];
        Kokkos::View<int*> used("brownian_ld::seed_attempts", N);
        Kokkos::parallel_for("brownian_ld::seed_uniform", Kokkos::RangePolicy<>(0, N), KOKKOS_LAMBDA(const long i) {
            used(i) = -1;
            for (int a = 0; a < attempts; ++a) {
                double r[4];
                uniforms4(seed, std::uint64_t(i), std::uint64_t(a), 0, Purpose::Seed, r);
                double p[3];
                p[0] = r[0] * lx;
                if (shape == int(Shape::Tube)) {
                    const double rho = rmax * std::sqrt(r[1]), th = two_pi * r[2];
                    p[1] = yc + rho * std::cos(th);
                    p[2] = zc + rho * std::sin(th);
                } else if (shape == int(Shape::Channel)) {
                    p[1] = yc + rmax * (2.0 * r[1] - 1.0);
                    p[2] = r[2] * lz;
                } else {
                    p[1] = r[1] * ly;
                    p[2] = r[2] * lz;
                }
                bool ok = true;
                for (long c = 0; c < nc && ok; ++c) {
                    double d[3] = {sph(c, 0) - p[0], sph(c, 1) - p[1], sph(c, 2) - p[2]};
                    if (perx) d[0] -= lx * std::nearbyint(d[0] / lx);
                    const double reach = sph(c, 3) + clear;
                    if (geometry::dot(d, d) > reach * reach) continue;
                    const double shift = sph(c, 0) - d[0]; // p's periodic image nearest the cell
                    double omega = 0.0, dmin = 1e300;
                    for (int t = toff(c); t < toff(c + 1); ++t) {
                        double A[3], B[3], C[3];
                        for (int k = 0; k < 3; ++k) {
                            const double pk = k == 0 ? shift : p[k];
                            A[k] = mx(mt(t, 0), k) - pk;
                            B[k] = mx(mt(t, 1), k) - pk;
                            C[k] = mx(mt(t, 2), k) - pk;
                        }
                        omega += geometry::solid_angle(A, B, C);
                        dmin = std::fmin(dmin, geometry::origin_triangle_distance(A, B, C));
                    }
                    ok = omega < two_pi && dmin >= clear; // winding number omega/4pi < 1/2, clear of the membrane
                }
                if (ok) {
                    for (int k = 0; k < 3; ++k) x(i, k) = p[k];
                    used(i) = a;
                    return;
                }
            }
        });
        Kokkos::fence();
        long failed = 0;
        seed_redraws_ = seed_moved_ = 0;
        for (long i = 0; i < N; ++i) {
            if (used(i) < 0) ++failed;
            else seed_redraws_ += used(i);
            if (used(i) > 0) ++seed_moved_;
        }
        if (failed > 0)
            params_.fail("placement.avoid",
                         log::fmt(failed, " of ", N, " particles found no place out of the cells of '", avoid_, "' in ",
                                  attempts, " draws each (placement.attempts): the seeding region 2r/d_v <= ", frac,
                                  " is nearly filled by cells at this clearance (d_p/2 + cell_gap = ", clear * dx,
                                  " m); raise placement.radius_fraction, lower placement.cell_gap, or raise "
                                  "placement.attempts"));
    }
    Kokkos::fence();
    // Checks of placed particles (file and point may put them anywhere); the same on every rank.
    const auto bad = clearance(domain_, x, N, dx_, dp_);
    if (bad.second > 0) params_.fail("placement.region", "a particle position is not finite");
    if (bad.first < -1e-12 * dx_)
        params_.fail("placement.region", log::fmt("a particle overlaps the wall (its centre is ", -bad.first,
                                                  " m closer to the wall than d_p/2)"));
    // Positions outside the periodic box are wrapped (images counted) before ownership is decided.
    const auto per = domain_.periodic();
    const bool inertial = integrator_ == Integrator::Inertial;
    const double sv = std::sqrt(kT_ / mass_);
    const int W = record_width();
    std::vector<double> recs;
    for (long i = 0; i < N; ++i) {
        double X[3];
        double img[3] = {0, 0, 0};
        for (int d = 0; d < 3; ++d) {
            X[d] = x(i, d);
            if (per[d]) {
                const double k = std::floor(X[d] / double(nn[d]));
                X[d] -= k * double(nn[d]);
                if (X[d] >= double(nn[d])) X[d] -= double(nn[d]);
                img[d] = k;
            }
        }
        const long p = plane_of(X[0]);
        if (p < dec_.offset() || p >= dec_.offset() + dec_.count()) continue;
        std::vector<double> r(W, 0.0);
        r[0] = double(i);
        for (int d = 0; d < 3; ++d) {
            r[1 + d] = X[d];
            r[4 + d] = img[d];
            r[7 + d] = (X[d] + img[d] * double(nn[d])) * dx_; // unwrapped initial position, m
        }
        if (inertial && noise_) {
            // Maxwell-Boltzmann initial velocities (purpose Velocity).
            double g[4];
            normals4(seed_, std::uint64_t(i), 0, 0, Purpose::Velocity, g);
            for (int d = 0; d < 3; ++d) r[19 + d] = sv * g[d];
        }
        recs.insert(recs.end(), r.begin(), r.end());
    }
    place(recs);
}

std::pair<double, long> BrownianLD::wall_clearance() const
{
    const auto c = clearance(domain_, pf_.x, n_, dx_, dp_);
    return {-dec_.max(-c.first), dec_.sum(c.second)};
}

} // namespace hemoscale::brownian_ld
