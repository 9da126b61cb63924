// hemoscale — modules/radial_analysis/radial_stats.cpp
#include "radial_stats.hpp"
#include "core/hash.hpp"

#include "core/error.hpp"
#include "core/log.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace hemoscale::radial {

namespace {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
} // namespace

BlockEstimate block_ratio(const std::vector<double>& x, const std::vector<double>& y, int blocks)
{
    BlockEstimate e;
    const long m = long(x.size());
    double sx = 0.0, sy = 0.0;
    for (long i = 0; i < m; ++i) {
        sx += x[i];
        sy += y[i];
    }
    if (m == 0 || sy == 0.0) return {nan, nan, 0};
    e.value = sx / sy;
    const long b = std::min<long>(blocks, m);
    e.blocks = int(b);
    if (b < 2) {
        e.error = nan;
        return e;
    }
    // Blocks of consecutive items [k m / b, (k+1) m / b); variance of the ratio by the delta method.
    double ss = 0.0;
    for (long k = 0; k < b; ++k) {
        double X = 0.0, Y = 0.0;
        for (long i = k * m / b; i < (k + 1) * m / b; ++i) {
            X += x[i];
            Y += y[i];
        }
        const double d = X - e.value * Y;
        ss += d * d;
    }
    const double ybar = sy / double(b);
    e.error = std::sqrt(ss / (ybar * ybar * double(b) * double(b - 1)));
    return e;
}

BlockingCurve blocking_curve(const std::vector<double>& x)
{
    BlockingCurve c;
    std::vector<double> v = x;
    long size = 1;
    while (v.size() >= 4) {
        const double n = double(v.size());
        double m = 0.0;
        for (double a : v) m += a;
        m /= n;
        double ss = 0.0;
        for (double a : v) ss += (a - m) * (a - m);
        c.block_size.push_back(size);
        c.error.push_back(std::sqrt(ss / (n * (n - 1.0))));
        std::vector<double> w(v.size() / 2);
        for (std::size_t i = 0; i < w.size(); ++i) w[i] = 0.5 * (v[2 * i] + v[2 * i + 1]);
        v.swap(w);
        size *= 2;
    }
    return c;
}

RadialAccumulator::RadialAccumulator(const RadialConfig& c) : c_(c)
{
    if (!(c.radius > 0.0)) throw Error("radial analysis: the tube radius must be positive");
    if (!(c.length > 0.0)) throw Error("radial analysis: the tube length must be positive");
    if (c.count < 1) throw Error("radial analysis: needs at least one particle");
    if (c.bins < 1) throw Error("radial analysis: needs at least one radial bin");
    if (c.lag < 1) throw Error("radial analysis: the lag must be at least one sampling interval");
    if (c.blocks < 2) throw Error("radial analysis: block averaging needs at least 2 blocks");
    dr_ = c.radius / c.bins;
}

void RadialAccumulator::add(double time, const std::vector<double>& yz)
{
    const long n = c_.count;
    const int nb = c_.bins;
    if (long(yz.size()) != 2 * n)
        throw Error(log::fmt("radial analysis: a sample holds ", yz.size() / 2, " particles, expected ", n));
    if (!time_.empty()) {
        if (!(time > time_.back()))
            throw Error(log::fmt("radial analysis: sample times must increase (", time, " s after ", time_.back(), " s)"));
        if (time_.size() >= 2) {
            const double h = time_[1] - time_[0], hn = time - time_.back();
            if (std::abs(hn - h) > 1e-9 * h)
                throw Error(log::fmt("radial analysis: samples must be equally spaced in time (interval ", hn,
                                     " s after ", h, " s at t = ", time, " s)"));
        }
    }
    std::vector<double> r(n);
    std::vector<long> cnt(nb, 0);
    for (long i = 0; i < n; ++i) {
        const double y = yz[2 * i], z = yz[2 * i + 1];
        const double ri = std::sqrt(y * y + z * z);
        if (!std::isfinite(ri))
            throw Error(log::fmt("radial analysis: particle ", i, " has a position that is not finite at t = ", time, " s"));
        if (ri > c_.radius * (1.0 + 1e-9))
            throw Error(log::fmt("radial analysis: particle ", i, " is at r = ", ri, " m, outside the tube (R = ",
                                 c_.radius, " m) at t = ", time, " s"));
        r[i] = ri;
        ++cnt[std::min(nb - 1, int(ri / dr_))];
    }
    time_.push_back(time);
    count_.insert(count_.end(), cnt.begin(), cnt.end());
    // The sample `lag` back is a time origin whose displacement is now known (eqn:raddiff).
    if (long(ring_.size()) == c_.lag) {
        const std::vector<double>& r0 = ring_.front();
        std::vector<double> sum(nb, 0.0);
        std::vector<long> m(nb, 0);
        double all = 0.0;
        for (long i = 0; i < n; ++i) { // id order: the same sums on any rank or thread count
            const double d = r[i] - r0[i];
            const int b = std::min(nb - 1, int(r0[i] / dr_));
            sum[b] += d * d;
            ++m[b];
            all += d * d;
        }
        origin_time_.push_back(time_[time_.size() - 1 - c_.lag]);
        msd_sum_.insert(msd_sum_.end(), sum.begin(), sum.end());
        msd_count_.insert(msd_count_.end(), m.begin(), m.end());
        bulk_.push_back(all);
        ring_.erase(ring_.begin());
    }
    ring_.push_back(std::move(r));
}

RadialResults RadialAccumulator::results() const
{
    RadialResults o;
    o.config = c_;
    const int nb = c_.bins;
    const double N = double(c_.count), R = c_.radius;
    o.interval = time_.size() >= 2 ? time_[1] - time_[0] : 0.0;
    o.dt = c_.lag * o.interval;
    for (int b = 0; b < nb; ++b) {
        o.r_in.push_back(b * dr_);
        o.r_out.push_back(b + 1 == nb ? R : (b + 1) * dr_);
        o.r_mid.push_back(0.5 * (o.r_in[b] + o.r_out[b]));
    }
    // eqn:radcon over <C_n> = N/(pi R^2 L): n_b R^2 / (N (r_out^2 - r_in^2)).
    std::vector<double> scale(nb);
    for (int b = 0; b < nb; ++b) scale[b] = R * R / (N * (o.r_out[b] * o.r_out[b] - o.r_in[b] * o.r_in[b]));
    const long S = long(time_.size());
    o.time = time_;
    o.count = count_;
    for (long s = 0; s < S; ++s)
        for (int b = 0; b < nb; ++b) {
            const double n = double(count_[s * nb + b]);
            const double sd = std::sqrt(n * (1.0 - n / N)); // binomial, independent particles
            o.conc.push_back(n * scale[b]);
            o.conc_err.push_back(sd * scale[b]);
            o.frac.push_back(n / N);
            o.frac_err.push_back(sd / N);
        }
    o.origin_time = origin_time_;
    o.msd_sum = msd_sum_;
    o.msd_count = msd_count_;
    for (double b : bulk_) o.bulk.push_back(o.dt > 0 ? b / (2.0 * o.dt * N) : nan);

    // Window averages with block errors.
    const double from = c_.average_from - 1e-9 * std::max(o.interval, 1e-300);
    std::vector<long> ws, wo;
    for (long s = 0; s < S; ++s)
        if (time_[s] >= from) ws.push_back(s);
    for (long k = 0; k < long(origin_time_.size()); ++k)
        if (origin_time_[k] >= from) wo.push_back(k);
    o.window_samples = long(ws.size());
    o.window_origins = long(wo.size());
    const std::vector<double> ones_s(ws.size(), 1.0);
    for (int b = 0; b < nb; ++b) {
        std::vector<double> x(ws.size());
        for (std::size_t k = 0; k < ws.size(); ++k) x[k] = double(count_[ws[k] * nb + b]);
        const BlockEstimate e = block_ratio(x, ones_s, c_.blocks);
        o.conc_avg.push_back(e.value * scale[b]);
        o.conc_avg_err.push_back(e.error * scale[b]);
        o.frac_avg.push_back(e.value / N);
        o.frac_avg_err.push_back(e.error / N);
        o.conc_blocks = e.blocks;
        std::vector<double> xs(wo.size()), ys(wo.size());
        long m = 0;
        for (std::size_t k = 0; k < wo.size(); ++k) {
            xs[k] = msd_sum_[wo[k] * nb + b];
            ys[k] = 2.0 * o.dt * double(msd_count_[wo[k] * nb + b]);
            m += msd_count_[wo[k] * nb + b];
        }
        const BlockEstimate d = block_ratio(xs, ys, c_.blocks);
        o.drr.push_back(d.value);
        o.drr_err.push_back(d.error);
        o.drr_samples.push_back(m);
        o.drr_blocks = std::max(o.drr_blocks, d.blocks);
    }
    std::vector<double> xb(wo.size()), yb(wo.size(), 2.0 * o.dt * N);
    for (std::size_t k = 0; k < wo.size(); ++k) xb[k] = bulk_[wo[k]];
    const BlockEstimate eb = block_ratio(xb, yb, c_.blocks);
    o.bulk_avg = eb.value;
    o.bulk_err = eb.error;
    std::vector<double> series(wo.size());
    for (std::size_t k = 0; k < wo.size(); ++k) series[k] = o.bulk[wo[k]];
    o.bulk_blocking = blocking_curve(series);
    return o;
}

std::uint64_t RadialAccumulator::hash() const
{
    Fnv1a h;
    auto mix = [&h](std::uint64_t v) { h.add(v); };
    auto mixd = [&h](double d) { h.add_bits(d); };
    for (double t : time_) mixd(t);
    for (long c : count_) mix(std::uint64_t(c));
    for (double s : msd_sum_) mixd(s);
    for (long c : msd_count_) mix(std::uint64_t(c));
    for (double b : bulk_) mixd(b);
    return h.value();
}

namespace {
template <class T> std::vector<double> as_doubles(const std::vector<T>& v) { return std::vector<double>(v.begin(), v.end()); }
const std::vector<double>& find_state(const RadialAccumulator::State& s, const std::string& name)
{
    for (const auto& e : s)
        if (e.first == name) return e.second;
    throw Error("radial analysis: the checkpoint holds no '" + name + "' of the accumulated samples");
}
} // namespace

RadialAccumulator::State RadialAccumulator::state() const
{
    std::vector<double> ring;
    for (const auto& r : ring_) ring.insert(ring.end(), r.begin(), r.end());
    return {{"time", time_},          {"count", as_doubles(count_)}, {"ring", ring},
            {"origin_time", origin_time_}, {"msd_sum", msd_sum_},   {"bulk", bulk_},
            {"msd_count", as_doubles(msd_count_)}};
}

void RadialAccumulator::restore(const State& s)
{
    time_ = find_state(s, "time");
    const auto& c = find_state(s, "count");
    count_.assign(c.begin(), c.end());
    origin_time_ = find_state(s, "origin_time");
    msd_sum_ = find_state(s, "msd_sum");
    bulk_ = find_state(s, "bulk");
    const auto& m = find_state(s, "msd_count");
    msd_count_.assign(m.begin(), m.end());
    const auto& ring = find_state(s, "ring");
    const std::size_t n = std::size_t(c_.count);
    if (ring.size() % n != 0 || count_.size() != time_.size() * std::size_t(c_.bins))
        throw Error("radial analysis: the checkpoint's accumulated samples do not fit this deck (particle count or bins changed)");
    ring_.clear();
    for (std::size_t r = 0; r < ring.size() / n; ++r) ring_.emplace_back(ring.begin() + r * n, ring.begin() + (r + 1) * n);
}

std::vector<double> bessel_j1_zeros(int n)
{
    std::vector<double> z;
    for (int k = 1; k <= n; ++k) {
        // McMahon: j_{1,k} ~ beta - 3/(8 beta), beta = (k + 1/4) pi; then Newton on J1 (J1' = J0 - J1/x).
        const double beta = (k + 0.25) * 3.14159265358979323846;
        double x = beta - 3.0 / (8.0 * beta);
        for (int it = 0; it < 50; ++it) {
            const double j1 = std::cyl_bessel_j(1.0, x), d = std::cyl_bessel_j(0.0, x) - j1 / x;
            const double step = j1 / d;
            x -= step;
            if (std::abs(step) < 1e-14 * x) break;
        }
        z.push_back(x);
    }
    return z;
}

std::vector<double> core_release_bin_fractions(const std::vector<double>& r_in, const std::vector<double>& r_out,
                                               double a, double Re, double tau, int terms)
{
    static thread_local std::vector<double> zeros;
    if (int(zeros.size()) < terms) zeros = bessel_j1_zeros(terms);
    // Integral over [0, r] of c/cbar 2 r' dr' / Re^2: r^2/Re^2 + sum_n A_n e^{-j^2 tau} 2 r J1(j r/Re)/(j Re).
    auto cumulative = [&](double r) {
        r = std::min(r, Re);
        double s = r * r / (Re * Re);
        for (int n = 0; n < terms; ++n) {
            const double j = zeros[n];
            const double e = std::exp(-j * j * tau);
            if (e < 1e-300) break;
            const double J0j = std::cyl_bessel_j(0.0, j);
            const double A = 2.0 * Re * std::cyl_bessel_j(1.0, j * a / Re) / (a * j * J0j * J0j);
            s += A * e * 2.0 * r * std::cyl_bessel_j(1.0, j * r / Re) / (j * Re);
        }
        return s;
    };
    std::vector<double> f;
    for (std::size_t b = 0; b < r_in.size(); ++b) f.push_back(cumulative(r_out[b]) - cumulative(r_in[b]));
    return f;
}

} // namespace hemoscale::radial
