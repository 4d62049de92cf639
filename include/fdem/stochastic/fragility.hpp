// What a Monte Carlo of critical depths says: the fragility curve P(failure | D), the share of
// realisations whose critical depth Ds lies below the excavation depth D, with Wilson's score
// interval for a binomial proportion, and quantiles of the distribution of Ds. A realisation
// with no failure in the depths searched (Ds NaN) counts as standing at every D.
#pragma once

#include "fdem/detail/require.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace fdem::stochastic {

/// A binomial proportion k / n with its confidence interval.
struct proportion {
  std::size_t k = 0, n = 0;
  double p = NAN, lo = NAN, hi = NAN;
};

/// Wilson's score interval (Wilson 1927) for k successes in n trials at the two-sided normal
/// quantile z (1.959964 = 95 %): unlike the Wald interval it stays inside [0, 1] and keeps its
/// coverage near p = 0 or 1, where a fragility curve spends most of its length.
inline proportion wilson_interval(std::size_t k, std::size_t n, double z = 1.959963984540054) {
  fdem::detail::require(n > 0, "wilson_interval n", n, "must be > 0");
  fdem::detail::require(k <= n, "wilson_interval k", k, "must be <= n");
  fdem::detail::require_positive("wilson_interval z", z);
  proportion r{k, n};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  r.p = p;
  r.lo = k == 0 ? 0.0 : std::max(0.0, centre - half);
  r.hi = k == n ? 1.0 : std::min(1.0, centre + half);
  return r;
}

/// P(Ds < D) with its Wilson interval, over the realisations' critical depths `ds` (NaN = no
/// failure found); throws when `ds` is empty.
inline proportion failure_probability(const std::vector<double>& ds, double depth,
                                      double z = 1.959963984540054) {
  fdem::detail::require(!ds.empty(), "failure_probability realisations", 0, "must not be empty");
  std::size_t k = 0;
  for (double d : ds)
    k += !std::isnan(d) && d < depth;
  return wilson_interval(k, ds.size(), z);
}

/// The fragility curve at each of `depths`.
inline std::vector<proportion> fragility_curve(const std::vector<double>& ds,
                                               const std::vector<double>& depths,
                                               double z = 1.959963984540054) {
  std::vector<proportion> out;
  for (double d : depths)
    out.push_back(failure_probability(ds, d, z));
  return out;
}

/// The q-quantile of Ds (linear between order statistics, Hyndman & Fan's type 7), NaN counted
/// as +infinity (never failed): +inf when the quantile falls among those.
inline double depth_quantile(std::vector<double> ds, double q) {
  fdem::detail::require(!ds.empty(), "depth_quantile realisations", 0, "must not be empty");
  fdem::detail::require(q >= 0 && q <= 1, "depth_quantile q", q, "must be in [0, 1]");
  for (double& d : ds)
    if (std::isnan(d)) d = std::numeric_limits<double>::infinity();
  std::sort(ds.begin(), ds.end());
  const double h = q * static_cast<double>(ds.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, ds.size() - 1);
  if (std::isinf(ds[hi]) || std::isinf(ds[lo]))
    return h == static_cast<double>(lo) ? ds[lo] : ds[hi];
  return ds[lo] + (h - static_cast<double>(lo)) * (ds[hi] - ds[lo]);
}

/// A distribution-free confidence band of the q-quantile of Ds: the order statistics
/// x_(j) <= x_(k) with j, k = n q -+ z sqrt(n q (1 - q)) (the normal approximation of the
/// binomial count of samples below the quantile; Conover 1999, Sect. 3.2), NaN counted as
/// +infinity. Its width is the sampling error of the quantile of a study of n realisations.
inline std::pair<double, double> quantile_band(std::vector<double> ds, double q,
                                               double z = 1.959963984540054) {
  fdem::detail::require(!ds.empty(), "quantile_band realisations", 0, "must not be empty");
  fdem::detail::require(q > 0 && q < 1, "quantile_band q", q, "must be in (0, 1)");
  for (double& d : ds)
    if (std::isnan(d)) d = std::numeric_limits<double>::infinity();
  std::sort(ds.begin(), ds.end());
  const double n = static_cast<double>(ds.size()), half = z * std::sqrt(n * q * (1 - q));
  const auto rank = [&](double r) { // 1-based rank, clipped to [1, n]
    return static_cast<std::size_t>(std::min(n, std::max(1.0, r))) - 1;
  };
  return {ds[rank(std::floor(n * q - half))], ds[rank(std::ceil(n * q + half))]};
}

} // namespace fdem::stochastic
