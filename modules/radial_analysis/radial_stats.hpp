// hemoscale — modules/radial_analysis/radial_stats.hpp
/// \file
/// \brief The paper's two tube measurements as a pure host library (no Kokkos, no MPI): radial
/// number concentration C_n(r,t)/<C_n> (eqn:radcon) with the particle fraction per radial layer
/// n(r)/N (Fig. evl), and the radial diffusivity D_rr(r) from the moving-time-origin radial mean
/// squared displacement (eqn:raddiff) with the bulk <D_rr>; error bars by block averaging.
///
/// Input: samples at equally spaced times of every particle's (y, z) in metres, tube axis at
/// y = z = 0, indexed by global id (index = id). SI units throughout.
///
/// Definitions (docs/analysis.md):
///  - bins b = 0..nb-1 of width dr = R/nb (paper: nb = 10); C_n/<C_n> = n_b R^2 / (N (r_b+1^2 - r_b^2)),
///    i.e. eqn:radcon (2 pi r dr L_v with r the bin centre is exactly the annulus area times L_v)
///    normalised by <C_n> = 4N/(pi d_v^2 L_v).
///  - D_rr(r) = sum_o sum_{i: r_i(t_o) in b} [r_i(t_o + Dt) - r_i(t_o)]^2 / (2 Dt sum_o n_b(t_o)):
///    the bin is the one at the time origin t_o (eqn:raddiff's delta[r_p(t) - r]); origins are
///    every sample, Dt = lag samples. <D_rr> = the same over all particles divided by N (the
///    paper's expression lacks the 1/N).
///  - Error bars: the samples of a window are cut into B blocks of consecutive samples (fixed block
///    count, default 10; moving-origin samples are correlated over lag samples and, with cells,
///    longer, so a block must be much longer than the correlation time). A ratio estimator
///    X/Y has variance sum_k (X_k - est Y_k)^2 / (Ybar^2 B (B-1)) (delta method over blocks).
///    Instantaneous profiles carry the binomial error sqrt(n_b (1 - n_b/N)) of independent particles.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace hemoscale::radial {

struct RadialConfig {
    double radius = 0.0;       ///< tube radius R (m)
    double length = 0.0;       ///< tube length L_v (m)
    long count = 0;            ///< N, particles (ids 0..N-1)
    int bins = 10;             ///< radial bins (paper: R/10)
    int lag = 1;               ///< Dt in sampling intervals
    int blocks = 10;           ///< blocks of the block average
    double average_from = 0.0; ///< window of the averages: samples (origins) at t >= this (s)
    double diffusivity = 0.0;  ///< D_B for the D_rr/D_B columns (0: unknown)
    bool detect_equilibrium = false;     ///< average over the detected equilibrium window (equilibrium.hpp)
    double equilibrium_tolerance = 0.05; ///< n(r)/N's change bound, a fraction of 1/bins
    double equilibrium_drr_tolerance = 0.2; ///< D_rr(r)'s change bound, a fraction of the layer's mean
};

/// Ratio estimator sum x / sum y over items with its block-average standard error (B blocks of
/// consecutive items; NaN error when fewer than 2 items, NaN estimate when sum y = 0).
struct BlockEstimate {
    double value = 0.0, error = 0.0;
    int blocks = 0;
};
BlockEstimate block_ratio(const std::vector<double>& x, const std::vector<double>& y, int blocks);

/// Flyvbjerg-Petersen blocking of the mean of a series: at level k the series is averaged in pairs
/// k times (blocks of 2^k items) and the standard error sqrt(var/(n_k - 1)) of its n_k items is
/// recorded, while n_k >= 4. For correlated data the curve rises and levels off at the true
/// standard error once 2^k exceeds the correlation time (a diagnostic for the fixed block count).
struct BlockingCurve {
    std::vector<long> block_size;
    std::vector<double> error;
};
BlockingCurve blocking_curve(const std::vector<double>& x);

struct RadialResults {
    RadialConfig config;
    double interval = 0.0, dt = 0.0;          ///< sampling interval, Dt = lag * interval (s)
    std::vector<double> r_in, r_out, r_mid;   ///< bin edges and centres (m)
    // Per sample s (row-major [s][b]).
    std::vector<double> time;
    std::vector<long> count;
    std::vector<double> conc, conc_err, frac, frac_err;
    // Per time origin o (the sample of the same index), [o][b].
    std::vector<double> origin_time, msd_sum, bulk;
    std::vector<long> msd_count;
    // Averages over the window (t >= average_from).
    long window_samples = 0, window_origins = 0;
    std::vector<double> conc_avg, conc_avg_err, frac_avg, frac_avg_err;
    std::vector<double> drr, drr_err;
    std::vector<long> drr_samples;
    double bulk_avg = 0.0, bulk_err = 0.0;
    int conc_blocks = 0, drr_blocks = 0;
    BlockingCurve bulk_blocking; ///< of the per-origin bulk <D_rr> in the window
};

class RadialAccumulator {
public:
    explicit RadialAccumulator(const RadialConfig& c);
    /// One sample at `time` (s): yz[2 id], yz[2 id + 1] = y, z (m) of particle id, id in [0, N).
    /// Times must be equally spaced (relative 1e-9); a particle outside the tube or not finite is
    /// an Error naming it.
    void add(double time, const std::vector<double>& yz);
    long samples() const { return long(time_.size()); }
    double last_time() const { return time_.empty() ? -1.0 : time_.back(); }
    const RadialConfig& config() const { return c_; }
    /// The window of the averages (t >= this, s); the accumulated samples are unchanged.
    void set_average_from(double t) { c_.average_from = t; }
    RadialResults results() const;
    /// FNV-1a over the bit patterns of every accumulated number (reproducibility checks).
    std::uint64_t hash() const;
    /// Everything accumulated, as named arrays of doubles (counts are exact below 2^53), for a
    /// checkpoint; restore() takes the same back (a restarted run continues bitwise).
    using State = std::vector<std::pair<std::string, std::vector<double>>>;
    State state() const;
    void restore(const State& s);

private:
    RadialConfig c_;
    double dr_ = 0.0;
    std::vector<double> time_;
    std::vector<long> count_;
    std::vector<std::vector<double>> ring_; ///< radial positions of the last `lag` samples
    std::vector<double> origin_time_, msd_sum_, bulk_;
    std::vector<long> msd_count_;
};

/// Release from the uniformly seeded core r <= a into a cylinder with a reflecting wall at Re:
/// dc/dt = D lap c, c(r, 0) = c_in for r < a. Returns the expected fraction of the particles in
/// each of the bins [r_in[b], r_out[b]) at tau = D t / Re^2 (bins beyond Re get the part inside).
///   c/cbar = 1 + sum_n A_n J0(j_n r/Re) exp(-j_n^2 tau),  A_n = 2 Re J1(j_n a/Re) / (a j_n J0(j_n)^2),
/// j_n the positive zeros of J1, cbar = c_in a^2/Re^2 (docs/analysis.md).
std::vector<double> core_release_bin_fractions(const std::vector<double>& r_in, const std::vector<double>& r_out,
                                               double a, double Re, double tau, int terms = 400);
/// The first n positive zeros of J1 (Newton from McMahon's estimate, to 1e-14).
std::vector<double> bessel_j1_zeros(int n);

} // namespace hemoscale::radial
