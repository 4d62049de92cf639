// One uncertain input: fixed, normal, lognormal or uniform, optionally truncated to [lo, hi],
// sampled by the inverse of its (truncated) CDF so that one standard normal score z gives one
// value, and correlated inputs can share scores (a Gaussian copula, uncertainty.hpp).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/stochastic/random.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace fdem::stochastic {

/// The family of a distribution.
enum class distribution_kind { fixed, normal, lognormal, uniform };

inline const char* to_string(distribution_kind k) {
  switch (k) {
  case distribution_kind::normal:
    return "normal";
  case distribution_kind::lognormal:
    return "lognormal";
  case distribution_kind::uniform:
    return "uniform";
  default:
    return "fixed";
  }
}

/// "fixed", "normal", "lognormal" or "uniform"; throws invalid_parameter naming `key` otherwise.
inline distribution_kind parse_distribution_kind(const std::string& s, const char* key) {
  if (s == "fixed") return distribution_kind::fixed;
  if (s == "normal") return distribution_kind::normal;
  if (s == "lognormal") return distribution_kind::lognormal;
  if (s == "uniform") return distribution_kind::uniform;
  fdem::detail::require(false, key, s, "must be fixed, normal, lognormal or uniform");
  return distribution_kind::fixed;
}

/// A scalar input. `mean` and `stdev` are those of the variable itself (for a lognormal too, not
/// of its logarithm) before truncation; a uniform runs over [lo, hi]; fixed is `mean`.
struct distribution {
  distribution_kind kind = distribution_kind::fixed;
  double mean = 0.0;
  double stdev = 0.0;
  double lo = -std::numeric_limits<double>::infinity(); ///< truncation (uniform: its range)
  double hi = std::numeric_limits<double>::infinity();

  static distribution fixed(double v) { return {distribution_kind::fixed, v, 0.0}; }
  static distribution normal(double mean, double stdev, double lo = -INFINITY,
                             double hi = INFINITY) {
    return {distribution_kind::normal, mean, stdev, lo, hi};
  }
  static distribution lognormal(double mean, double stdev, double lo = 0.0, double hi = INFINITY) {
    return {distribution_kind::lognormal, mean, stdev, lo, hi};
  }
  static distribution uniform(double lo, double hi) {
    return {distribution_kind::uniform, 0.5 * (lo + hi), (hi - lo) / std::sqrt(12.0), lo, hi};
  }

  /// The smallest and largest value a sample can take (fixed: the mean).
  double support_lo() const { return kind == distribution_kind::fixed ? mean : lo; }
  double support_hi() const { return kind == distribution_kind::fixed ? mean : hi; }

  /// sigma of ln X for a lognormal: ln(1 + (stdev / mean)^2).
  double log_sigma() const { return std::sqrt(std::log1p((stdev / mean) * (stdev / mean))); }
  /// mu of ln X for a lognormal: ln(mean) - sigma^2 / 2.
  double log_mu() const {
    const double s = log_sigma();
    return std::log(mean) - 0.5 * s * s;
  }

  /// Throws invalid_parameter naming `name` (e.g. "uncertainty.cohesion") when the parameters
  /// do not make a distribution or the truncation leaves less than 1e-9 of its probability.
  void validate(const std::string& name) const {
    const std::string m = name + ".mean", s = name + ".stdev", l = name + ".lo", h = name + ".hi";
    if (kind == distribution_kind::uniform) {
      fdem::detail::require_finite(l.c_str(), lo);
      fdem::detail::require_finite(h.c_str(), hi);
      fdem::detail::require(hi > lo, h.c_str(), hi, "must exceed lo");
      return;
    }
    fdem::detail::require_finite(m.c_str(), mean);
    if (kind == distribution_kind::fixed) return;
    fdem::detail::require_positive(s.c_str(), stdev);
    fdem::detail::require(!std::isnan(lo) && !std::isnan(hi) && hi > lo, h.c_str(), hi,
                          "must exceed lo (the truncation is [lo, hi])");
    if (kind == distribution_kind::lognormal) {
      fdem::detail::require_positive(m.c_str(), mean);
      fdem::detail::require(lo >= 0, l.c_str(), lo, "must be >= 0 for a lognormal");
    }
    fdem::detail::require(mass() >= 1e-9, name.c_str(), mass(),
                          "is the probability left by the truncation [lo, hi]: must be >= 1e-9");
  }

  /// The standard normal scores of the truncation bounds.
  double score_lo() const { return score(lo); }
  /// (normal and lognormal only)
  double score_hi() const { return score(hi); }
  /// The probability inside [lo, hi] of the untruncated distribution.
  double mass() const { return normal_cdf(score_hi()) - normal_cdf(score_lo()); }

  /// The value whose (truncated) CDF is u, u in (0, 1).
  double quantile(double u) const {
    switch (kind) {
    case distribution_kind::fixed:
      return mean;
    case distribution_kind::uniform:
      return lo + u * (hi - lo);
    default:
      break;
    }
    const double pa = normal_cdf(score_lo()), pb = normal_cdf(score_hi());
    const double z = normal_quantile(pa + u * (pb - pa));
    const double x =
        kind == distribution_kind::normal ? mean + stdev * z : std::exp(log_mu() + log_sigma() * z);
    return std::min(hi, std::max(lo, x)); // round-off at the bounds
  }
  /// The value of a standard normal score z: quantile(Phi(z)), the Gaussian copula's map
  /// (without the round trip through Phi when nothing is truncated).
  double from_score(double z) const {
    const bool whole = std::isinf(score_lo()) && std::isinf(score_hi());
    if (kind == distribution_kind::normal && whole) return mean + stdev * z;
    if (kind == distribution_kind::lognormal && whole) return std::exp(log_mu() + log_sigma() * z);
    return quantile(normal_cdf(z));
  }

private:
  double score(double x) const {
    if (std::isinf(x)) return x;
    if (kind == distribution_kind::normal) return (x - mean) / stdev;
    if (x <= 0) return -INFINITY;
    return (std::log(x) - log_mu()) / log_sigma();
  }
};

} // namespace fdem::stochastic
