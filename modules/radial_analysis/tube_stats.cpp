// hemoscale — modules/radial_analysis/tube_stats.cpp
#include "tube_stats.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/log.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hemoscale::radial {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double pi = 3.14159265358979323846;

/// Sign of the edge function of (p, q) at the line point l under the perturbation
/// l + (eps, eps^2) in (y, z), with the edge evaluated in canonical (lexicographic) order: the
/// triangles on both sides of an edge get exactly opposite signs, never 0.
int edge_sign(double py, double pz, double qy, double qz, double ly, double lz, double* value)
{
    bool swap = (qy < py) || (qy == py && qz < pz);
    if (swap) {
        std::swap(py, qy);
        std::swap(pz, qz);
    }
    const double e = (qy - py) * (lz - pz) - (qz - pz) * (ly - py);
    int s;
    if (e != 0.0)
        s = e > 0 ? 1 : -1;
    else if (qz != pz)
        s = qz > pz ? -1 : 1; // d e = (qy - py) eps^2 - (qz - pz) eps
    else
        s = qy > py ? 1 : -1;
    *value = swap ? -e : e;
    return swap ? -s : s;
}

/// Mean and block error of a series (block_ratio with unit weights).
BlockEstimate mean_of(const std::vector<double>& x, int blocks)
{
    return block_ratio(x, std::vector<double>(x.size(), 1.0), blocks);
}
} // namespace

double cell_volume(const HostMesh& m, int c)
{
    const int v0 = m.vert_off[c];
    const double* o = &m.x[3 * v0];
    double s = 0.0;
    for (int t = m.tri_off[c]; t < m.tri_off[c + 1]; ++t) {
        const double* a = &m.x[3 * m.tri[3 * t]];
        const double* b = &m.x[3 * m.tri[3 * t + 1]];
        const double* d = &m.x[3 * m.tri[3 * t + 2]];
        const double ax = a[0] - o[0], ay = a[1] - o[1], az = a[2] - o[2];
        const double bx = b[0] - o[0], by = b[1] - o[1], bz = b[2] - o[2];
        const double cx = d[0] - o[0], cy = d[1] - o[1], cz = d[2] - o[2];
        s += ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
    }
    return s / 6.0;
}

double cell_axial_velocity(const HostMesh& m, int c)
{
    double s = 0.0;
    for (int v = m.vert_off[c]; v < m.vert_off[c + 1]; ++v) s += m.v[3 * v];
    return s / double(m.vert_off[c + 1] - m.vert_off[c]);
}

HematocritLines::HematocritLines(double radius, int bins, int lines_per_bin) : R_(radius), nb_(bins)
{
    if (!(radius > 0) || bins < 1 || lines_per_bin < 1)
        throw Error("radial analysis: the hematocrit lines need a positive radius, bins and lines per bin");
    dr_ = radius / bins;
    M_ = 2 * bins * lines_per_bin;
    h_ = 2.0 * radius / M_;
    grid_.assign(std::size_t(M_) * M_, -1);
    per_bin_.assign(bins, 0);
    for (int j = 0; j < M_; ++j)
        for (int k = 0; k < M_; ++k) {
            const double y = coordinate(j), z = coordinate(k);
            const double r = std::sqrt(y * y + z * z);
            if (!(r < R_)) continue;
            const int b = std::min(nb_ - 1, int(r / dr_));
            grid_[std::size_t(j) * M_ + k] = int(line_bin_.size());
            line_bin_.push_back(b);
            ++per_bin_[b];
        }
}

double HematocritLines::coordinate(int j) const { return -R_ + (j + 0.5) * h_; }

std::vector<double> HematocritLines::inside_length(const HostMesh& m) const
{
    std::vector<double> len(line_bin_.size(), 0.0);
    for (int c = 0; c < m.ncells(); ++c) {
        const double xr = m.x[3 * m.vert_off[c]]; // per-cell reference: fewer digits cancel
        for (int t = m.tri_off[c]; t < m.tri_off[c + 1]; ++t) {
            const double* P[3] = {&m.x[3 * m.tri[3 * t]], &m.x[3 * m.tri[3 * t + 1]], &m.x[3 * m.tri[3 * t + 2]]};
            const double ymin = std::min({P[0][1], P[1][1], P[2][1]}), ymax = std::max({P[0][1], P[1][1], P[2][1]});
            const double zmin = std::min({P[0][2], P[1][2], P[2][2]}), zmax = std::max({P[0][2], P[1][2], P[2][2]});
            // Lines whose (y, z) lie in the triangle's bounding box (closed: the perturbation decides).
            const int j0 = std::max(0, int(std::ceil((ymin + R_) / h_ - 0.5)) - 1);
            const int j1 = std::min(M_ - 1, int(std::floor((ymax + R_) / h_ - 0.5)) + 1);
            const int k0 = std::max(0, int(std::ceil((zmin + R_) / h_ - 0.5)) - 1);
            const int k1 = std::min(M_ - 1, int(std::floor((zmax + R_) / h_ - 0.5)) + 1);
            for (int j = j0; j <= j1; ++j)
                for (int k = k0; k <= k1; ++k) {
                    const int l = grid_[std::size_t(j) * M_ + k];
                    if (l < 0) continue;
                    const double ly = coordinate(j), lz = coordinate(k);
                    double e[3];
                    // e[i]: the edge opposite vertex i (its barycentric weight times the area).
                    const int s0 = edge_sign(P[1][1], P[1][2], P[2][1], P[2][2], ly, lz, &e[0]);
                    const int s1 = edge_sign(P[2][1], P[2][2], P[0][1], P[0][2], ly, lz, &e[1]);
                    const int s2 = edge_sign(P[0][1], P[0][2], P[1][1], P[1][2], ly, lz, &e[2]);
                    if (s0 != s1 || s1 != s2) continue;
                    const double A = e[0] + e[1] + e[2];
                    if (A == 0.0) continue; // degenerate in projection (edge-on)
                    const double x = (e[0] * (P[0][0] - xr) + e[1] * (P[1][0] - xr) + e[2] * (P[2][0] - xr)) / A;
                    // s0 > 0: counter-clockwise in (y, z), n_x > 0 for an outward triangle: an exit.
                    len[l] += s0 > 0 ? x : -x;
                }
        }
    }
    std::vector<double> out(nb_, 0.0);
    for (std::size_t l = 0; l < len.size(); ++l) out[line_bin_[l]] += len[l];
    return out;
}

std::vector<double> HematocritLines::phi(const HostMesh& m, double length, double* lumen) const
{
    const std::vector<double> s = inside_length(m);
    std::vector<double> p(nb_);
    double all = 0.0;
    for (int b = 0; b < nb_; ++b) {
        p[b] = per_bin_[b] > 0 ? s[b] / (length * double(per_bin_[b])) : nan;
        all += s[b];
    }
    if (lumen) *lumen = all / (length * double(line_bin_.size()));
    return p;
}

double cfl_core_edge(const HostMesh& m, double length, int slices, int sectors, long* occupied)
{
    std::vector<double> edge(std::size_t(slices) * sectors, -1.0);
    const long nv = long(m.x.size() / 3);
    for (long v = 0; v < nv; ++v) {
        const double x = m.x[3 * v], y = m.x[3 * v + 1], z = m.x[3 * v + 2];
        double xw = x - length * std::floor(x / length);
        int i = std::min(slices - 1, std::max(0, int(xw / length * slices)));
        const double a = std::atan2(z, y) + pi; // [0, 2 pi]
        int k = std::min(sectors - 1, std::max(0, int(a / (2 * pi) * sectors)));
        double& e = edge[std::size_t(i) * sectors + k];
        e = std::max(e, std::sqrt(y * y + z * z));
    }
    double s = 0.0;
    long n = 0;
    for (double e : edge)
        if (e >= 0.0) {
            s += e;
            ++n;
        }
    if (occupied) *occupied = n;
    return n > 0 ? s / double(n) : nan;
}

MeshSample mesh_sample(const HostMesh& m, const HematocritLines& lines, double R, double L, int slices, int sectors)
{
    MeshSample s;
    for (std::size_t i = 0; i < m.x.size(); ++i)
        if (!std::isfinite(m.x[i]))
            throw Error(log::fmt("tube statistics: vertex ", i / 3, " of the cells has a position that is not finite (the "
                                 "membrane diverged)"));
    s.phi = lines.phi(m, L, &s.phi_lumen);
    double vol = 0.0, flux = 0.0;
    for (int c = 0; c < m.ncells(); ++c) {
        const double V = cell_volume(m, c);
        vol += V;
        if (!m.v.empty()) flux += V * cell_axial_velocity(m, c);
    }
    s.hematocrit_tube = vol / (pi * R * R * L);
    s.cell_flux = flux / L;
    s.cfl = R - cfl_core_edge(m, L, slices, sectors);
    return s;
}

std::vector<double> shear_rate_profile(const std::vector<double>& u, double dr)
{
    const int n = int(u.size());
    std::vector<double> g(n, nan);
    if (n < 2) return g;
    for (int b = 0; b < n; ++b) {
        if (b == 0)
            g[b] = (u[0] - u[1]) / (2.0 * dr);
        else if (b + 1 < n)
            g[b] = (u[b - 1] - u[b + 1]) / (2.0 * dr);
        else if (n >= 3)
            g[b] = -(3.0 * u[b] - 4.0 * u[b - 1] + u[b - 2]) / (2.0 * dr);
        else
            g[b] = (u[b - 1] - u[b]) / dr;
    }
    return g;
}

FluidBins::FluidBins(double radius, int bins, const std::array<long, 3>& n, double y0, double z0, double dx,
                     const std::function<bool(long)>& solid)
    : n_(n), nb_(bins)
{
    if (!(radius > 0.0) || bins < 1 || n[0] < 0 || n[1] < 1 || n[2] < 1)
        throw Error("tube statistics: the fluid's bins need a positive radius, bins >= 1 and a non-empty lattice");
    const double dr = radius / bins;
    bin_.assign(std::size_t(n[0] * n[1] * n[2]), -1);
    per_bin_.assign(bins, 0);
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            const double y = y0 + j * dx, z = z0 + k * dx;
            const int b = std::min(bins - 1, int(std::sqrt(y * y + z * z) / dr));
            for (long i = 0; i < n[0]; ++i) {
                const long c = (k * n[1] + j) * n[0] + i;
                if (solid(c)) continue;
                bin_[c] = b;
                ++per_bin_[b];
            }
        }
}

std::vector<long> FluidBins::fluid_nodes() const
{
    std::vector<long> f;
    for (long c = 0; c < long(bin_.size()); ++c)
        if (bin_[c] >= 0) f.push_back(c);
    return f;
}

void fluid_sample(const std::vector<double>& plane_sums, const std::vector<long>& nodes_per_bin, double unit,
                  double dx, double length, TubeSample& s)
{
    const std::size_t nb = nodes_per_bin.size();
    if (nb == 0 || plane_sums.size() % nb != 0)
        throw Error(log::fmt("tube statistics: ", plane_sums.size(), " per-plane sums do not fill planes of ", nb, " bins"));
    std::vector<double> tot(nb, 0.0);
    for (std::size_t r = 0; r < plane_sums.size(); r += nb)
        for (std::size_t b = 0; b < nb; ++b) tot[b] += plane_sums[r + b];
    s.u.resize(nb);
    double q = 0.0;
    for (std::size_t b = 0; b < nb; ++b) {
        if (nodes_per_bin[b] <= 0) throw Error(log::fmt("tube statistics: radial bin ", b, " holds no fluid node"));
        s.u[b] = tot[b] / double(nodes_per_bin[b]) * unit;
        q += tot[b];
    }
    s.flow_rate = q * unit * dx * dx * dx / length;
}

TubeAccumulator::TubeAccumulator(const TubeConfig& c) : c_(c)
{
    if (!(c.radius > 0.0) || !(c.length > 0.0)) throw Error("tube statistics: the tube radius and length must be positive");
    if (c.bins < 1 || c.blocks < 2 || c.lag < 1) throw Error("tube statistics: needs bins >= 1, blocks >= 2, lag >= 1");
}

void TubeAccumulator::add(double time, const TubeSample& s)
{
    const int nb = c_.bins;
    const double R = c_.radius;
    time_.push_back(time);
    auto finite_or_throw = [&](double v, const char* what) {
        if (!std::isfinite(v))
            throw Error(log::fmt("tube statistics: the ", what, " is not finite at t = ", time, " s"));
    };
    if (c_.mesh) {
        if (int(s.phi.size()) != nb) throw Error("tube statistics: a sample's phi(r) has the wrong number of bins");
        for (double p : s.phi) finite_or_throw(p, "local hematocrit");
        finite_or_throw(s.hematocrit_tube, "tube hematocrit");
        phi_.insert(phi_.end(), s.phi.begin(), s.phi.end());
        phi_lumen_.push_back(s.phi_lumen);
        ht_.push_back(s.hematocrit_tube);
        cfl_.push_back(s.cfl);
        if (c_.fluid) flux_.push_back(s.cell_flux);
    }
    if (c_.fluid) {
        if (int(s.u.size()) != nb) throw Error("tube statistics: a sample's u(r) has the wrong number of bins");
        for (double v : s.u) finite_or_throw(v, "axial velocity");
        finite_or_throw(s.flow_rate, "flow rate");
        u_.insert(u_.end(), s.u.begin(), s.u.end());
        q_.push_back(s.flow_rate);
    }
    if (!(c_.mesh && c_.particles)) return;
    // Margination: number densities outside and inside r_c = R - delta_CFL (counts over areas).
    const double rc = R - s.cfl;
    const bool ok = std::isfinite(rc) && rc > 0.0 && rc < R;
    long nc = 0, nk = 0;
    if (ok)
        for (double r : s.particle_r) (r > rc ? nc : nk) += 1;
    n_cfl_.push_back(nc);
    n_core_.push_back(nk);
    dens_cfl_.push_back(ok ? double(nc) / (pi * (R * R - rc * rc)) : 0.0);
    dens_core_.push_back(ok ? double(nk) / (pi * rc * rc) : 0.0);
    // Region D_rr: origins `lag` samples back, region by r at the origin against that origin's r_c.
    if (long(ring_r_.size()) == c_.lag) {
        const std::vector<double>& r0 = ring_r_.front();
        const double rc0 = ring_rc_.front();
        double sk = 0, sc = 0, mk = 0, mc = 0;
        if (std::isfinite(rc0) && r0.size() == s.particle_r.size())
            for (std::size_t i = 0; i < r0.size(); ++i) { // id order
                const double d = s.particle_r[i] - r0[i];
                if (r0[i] > rc0) {
                    sc += d * d;
                    mc += 1;
                } else {
                    sk += d * d;
                    mk += 1;
                }
            }
        origin_time_.push_back(time_[time_.size() - 1 - c_.lag]);
        msd_core_.push_back(sk);
        msd_cfl_.push_back(sc);
        cnt_core_.push_back(mk);
        cnt_cfl_.push_back(mc);
        ring_r_.erase(ring_r_.begin());
        ring_rc_.erase(ring_rc_.begin());
    }
    ring_r_.push_back(s.particle_r);
    ring_rc_.push_back(ok ? rc : nan);
}

TubeResults TubeAccumulator::results() const
{
    TubeResults o;
    o.config = c_;
    const int nb = c_.bins, B = c_.blocks;
    const double R = c_.radius, L = c_.length, dr = R / nb;
    const long S = long(time_.size());
    o.time = time_;
    o.phi = phi_;
    o.phi_lumen = phi_lumen_;
    o.hematocrit_tube = ht_;
    o.cfl = cfl_;
    o.u = u_;
    o.flow_rate = q_;
    const double interval = S >= 2 ? time_[1] - time_[0] : 0.0;
    const double from = c_.average_from - 1e-9 * std::max(interval, 1e-300);
    std::vector<long> ws;
    for (long s = 0; s < S; ++s)
        if (time_[s] >= from) ws.push_back(s);
    o.window_samples = long(ws.size());
    auto window = [&](const std::vector<double>& v) {
        std::vector<double> w;
        for (long s : ws) w.push_back(v[s]);
        return w;
    };
    auto column = [&](const std::vector<double>& v, int b) {
        std::vector<double> w;
        for (long s : ws) w.push_back(v[s * nb + b]);
        return w;
    };
    o.phi_avg.assign(nb, nan);
    o.phi_err.assign(nb, nan);
    o.u_avg.assign(nb, nan);
    o.u_err.assign(nb, nan);
    o.gamma_avg.assign(nb, nan);
    o.gamma_err.assign(nb, nan);
    o.phi_tube = o.phi_tube_err = o.ht = o.ht_err = o.hd = o.hd_err = o.ht_hd = o.ht_hd_err = nan;
    o.q = o.q_err = o.q_poiseuille = o.mu_app = o.mu_app_err = o.cfl_avg = o.cfl_err = nan;
    o.margination = o.margination_err = o.drr_core = o.drr_core_err = o.drr_cfl = o.drr_cfl_err = nan;
    if (c_.mesh) {
        for (int b = 0; b < nb; ++b) {
            const BlockEstimate e = mean_of(column(phi_, b), B);
            o.phi_avg[b] = e.value;
            o.phi_err[b] = e.error;
        }
        BlockEstimate e = mean_of(window(phi_lumen_), B);
        o.phi_tube = e.value;
        o.phi_tube_err = e.error;
        e = mean_of(window(ht_), B);
        o.ht = e.value;
        o.ht_err = e.error;
        // delta_CFL over the samples that had cells.
        std::vector<double> d;
        for (long s : ws)
            if (std::isfinite(cfl_[s])) d.push_back(cfl_[s]);
        e = mean_of(d, B);
        o.cfl_avg = e.value;
        o.cfl_err = e.error;
    }
    if (c_.fluid) {
        std::vector<double> gam(std::size_t(S) * nb);
        for (long s = 0; s < S; ++s) {
            const std::vector<double> us(u_.begin() + s * nb, u_.begin() + (s + 1) * nb);
            const std::vector<double> g = shear_rate_profile(us, dr);
            std::copy(g.begin(), g.end(), gam.begin() + s * nb);
        }
        for (int b = 0; b < nb; ++b) {
            BlockEstimate e = mean_of(column(u_, b), B);
            o.u_avg[b] = e.value;
            o.u_err[b] = e.error;
            e = mean_of(column(gam, b), B);
            o.gamma_avg[b] = e.value;
            o.gamma_err[b] = e.error;
        }
        const BlockEstimate e = mean_of(window(q_), B);
        o.q = e.value;
        o.q_err = e.error;
        if (c_.pressure_gradient != 0.0 && c_.viscosity > 0.0) {
            o.q_poiseuille = poiseuille_flow_rate(R, c_.pressure_gradient, c_.viscosity);
            o.mu_app = o.q_poiseuille / o.q;
            o.mu_app_err = std::abs(o.q_poiseuille) * o.q_err / (o.q * o.q);
        }
    }
    for (long s = 0; s < S; ++s)
        o.hematocrit_discharge.push_back(c_.mesh && c_.fluid ? flux_[s] / q_[s] : nan);
    if (c_.mesh && c_.fluid) {
        const std::vector<double> fx = window(flux_), qq = window(q_), ht = window(ht_);
        const BlockEstimate e = block_ratio(fx, qq, B);
        o.hd = e.value;
        o.hd_err = e.error;
        // No cell flux over the window (no cell crossed the sampling planes): H_T/H_D is undefined.
        o.ht_hd = o.hd != 0.0 ? o.ht / o.hd : nan;
        // Block error of H_T/H_D = mean(H_T) sum Q / sum flux from the spread of its block values;
        // undefined (NaN, printed as such) when a block has no cell flux: its value would be infinite.
        const long m = long(ws.size()), nbk = std::min<long>(B, m);
        if (nbk >= 2 && std::isfinite(o.ht_hd)) {
            double ss = 0.0;
            for (long k = 0; k < nbk && std::isfinite(ss); ++k) {
                double a = 0, q = 0, f = 0;
                const long i0 = k * m / nbk, i1 = (k + 1) * m / nbk;
                for (long i = i0; i < i1; ++i) {
                    a += ht[i];
                    q += qq[i];
                    f += fx[i];
                }
                if (f == 0.0) {
                    ss = nan;
                    break;
                }
                const double v = a / double(i1 - i0) * q / f;
                ss += (v - o.ht_hd) * (v - o.ht_hd);
            }
            o.ht_hd_err = std::sqrt(ss / (double(nbk) * double(nbk - 1)));
        }
    }
    if (c_.mesh && c_.particles) {
        const BlockEstimate e = block_ratio(window(dens_cfl_), window(dens_core_), B);
        o.margination = e.value;
        o.margination_err = e.error;
        for (long s : ws) {
            o.cfl_particles += n_cfl_[s];
            o.core_particles += n_core_[s];
        }
        const double Dt = c_.lag * interval;
        std::vector<double> xk, yk, xc, yc;
        for (std::size_t k = 0; k < origin_time_.size(); ++k)
            if (origin_time_[k] >= from) {
                xk.push_back(msd_core_[k]);
                yk.push_back(2.0 * Dt * cnt_core_[k]);
                xc.push_back(msd_cfl_[k]);
                yc.push_back(2.0 * Dt * cnt_cfl_[k]);
            }
        BlockEstimate d = block_ratio(xk, yk, B);
        o.drr_core = d.value;
        o.drr_core_err = d.error;
        d = block_ratio(xc, yc, B);
        o.drr_cfl = d.value;
        o.drr_cfl_err = d.error;
    }
    (void)L;
    return o;
}

TubeAccumulator::State TubeAccumulator::state() const
{
    std::vector<double> ring;
    std::vector<double> rows;
    for (const auto& r : ring_r_) {
        ring.insert(ring.end(), r.begin(), r.end());
        rows.push_back(double(r.size()));
    }
    return {{"time", time_},         {"phi", phi_},         {"phi_lumen", phi_lumen_},
            {"ht", ht_},             {"flux", flux_},       {"cfl", cfl_},
            {"u", u_},               {"q", q_},             {"dens_cfl", dens_cfl_},
            {"dens_core", dens_core_}, {"n_cfl", std::vector<double>(n_cfl_.begin(), n_cfl_.end())},
            {"n_core", std::vector<double>(n_core_.begin(), n_core_.end())},
            {"ring_r", ring},        {"ring_rows", rows},   {"ring_rc", ring_rc_},
            {"origin_time", origin_time_}, {"msd_core", msd_core_}, {"msd_cfl", msd_cfl_},
            {"cnt_core", cnt_core_}, {"cnt_cfl", cnt_cfl_}};
}

void TubeAccumulator::restore(const State& s)
{
    auto get = [&s](const char* name) -> const std::vector<double>& {
        for (const auto& e : s)
            if (e.first == name) return e.second;
        throw Error(std::string("tube statistics: the checkpoint holds no '") + name + "' of the accumulated samples");
    };
    time_ = get("time");
    phi_ = get("phi");
    phi_lumen_ = get("phi_lumen");
    ht_ = get("ht");
    flux_ = get("flux");
    cfl_ = get("cfl");
    u_ = get("u");
    q_ = get("q");
    dens_cfl_ = get("dens_cfl");
    dens_core_ = get("dens_core");
    n_cfl_.assign(get("n_cfl").begin(), get("n_cfl").end());
    n_core_.assign(get("n_core").begin(), get("n_core").end());
    ring_rc_ = get("ring_rc");
    origin_time_ = get("origin_time");
    msd_core_ = get("msd_core");
    msd_cfl_ = get("msd_cfl");
    cnt_core_ = get("cnt_core");
    cnt_cfl_ = get("cnt_cfl");
    ring_r_.clear();
    const auto& ring = get("ring_r");
    std::size_t at = 0;
    for (double rows : get("ring_rows")) {
        const std::size_t n = std::size_t(rows);
        if (at + n > ring.size()) throw Error("tube statistics: the checkpoint's particle radii are truncated");
        ring_r_.emplace_back(ring.begin() + at, ring.begin() + at + n);
        at += n;
    }
    if (phi_.size() != (c_.mesh ? time_.size() * std::size_t(c_.bins) : 0) ||
        u_.size() != (c_.fluid ? time_.size() * std::size_t(c_.bins) : 0))
        throw Error("tube statistics: the checkpoint's samples do not fit this deck (bins, membrane or fluid changed)");
}

std::uint64_t TubeAccumulator::hash() const
{
    Fnv1a h;
    for (const auto* v : {&time_, &phi_, &phi_lumen_, &ht_, &flux_, &cfl_, &u_, &q_, &dens_cfl_, &dens_core_, &msd_core_,
                          &msd_cfl_, &cnt_core_, &cnt_cfl_})
        for (double d : *v) h.add_bits(d);
    return h.value();
}

} // namespace hemoscale::radial
