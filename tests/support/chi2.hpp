// hemoscale — tests/support/chi2.hpp
/// \file
/// \brief Quantiles of the chi^2 distribution for the statistical tests (several seeds: the chi^2
/// summed over seeds is chi^2 with the summed degrees of freedom).
#pragma once
#include <cmath>

namespace hemoscale::test {

/// Regularised lower incomplete gamma P(a, x) (series; converges for every x > 0).
inline double gamma_p(double a, double x)
{
    if (x <= 0.0) return 0.0;
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000 && term > 1e-17 * sum; ++n) {
        term *= x / (a + n);
        sum += term;
    }
    return std::exp(-x + a * std::log(x) - std::lgamma(a)) * sum;
}

/// Quantile of chi^2 with k degrees of freedom at probability q (bisection on P(k/2, x/2)).
inline double chi2_quantile(int k, double q)
{
    double lo = 0.0, hi = k + 60.0 * std::sqrt(2.0 * k) + 60.0;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (gamma_p(0.5 * k, 0.5 * mid) < q ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

} // namespace hemoscale::test
