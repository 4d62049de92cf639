// Sweep points: one independent problem of a parameter study is a list of named parameter values
// (the key columns of its result row); grids build the Cartesian product of value lists.
#pragma once

#include "fdem/detail/require.hpp"

#include <cmath>
#include <string>
#include <vector>

namespace fdem::sweep {

/// One named parameter value of a point; the name is a CSV key column (e.g. "theta_deg").
struct parameter {
  std::string name;
  double value = 0.0;
};

/// One problem of a sweep: its parameters, in the order of the sweep's key columns.
struct point {
  std::vector<parameter> params;

  /// The value of parameter `name`; throws invalid_parameter naming it when it is absent.
  double get(const std::string& name) const {
    for (const auto& p : params)
      if (p.name == name) return p.value;
    fdem::detail::require(false, "sweep point parameter", name, "is not a parameter of this point");
    return 0.0;
  }
  /// The parameter names in order.
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& p : params)
      n.push_back(p.name);
    return n;
  }
};

/// One axis of a grid: a parameter name and its values.
struct axis {
  std::string name;
  std::vector<double> values;
};

/// `lo, lo + step, ...` up to `hi` inclusive (hi is kept when it is within 1e-9 step of a value);
/// values are lo + k step, not accumulated sums, so they print the same on every run.
inline std::vector<double> range(double lo, double hi, double step) {
  fdem::detail::require_finite("sweep range lo", lo);
  fdem::detail::require_finite("sweep range hi", hi);
  fdem::detail::require_positive("sweep range step", step);
  fdem::detail::require(hi >= lo, "sweep range hi", hi, "must be >= lo");
  // Also keeps the count below LONG_MAX (converting a larger double to long is undefined).
  fdem::detail::require((hi - lo) / step <= 1e7, "sweep range step", step,
                        "gives more than 1e7 values");
  std::vector<double> v;
  const long n = static_cast<long>(std::floor((hi - lo) / step + 1e-9));
  for (long k = 0; k <= n; ++k)
    v.push_back(lo + static_cast<double>(k) * step);
  return v;
}

/// The Cartesian product of the axes in row-major order (the first axis varies slowest).
inline std::vector<point> grid(const std::vector<axis>& axes) {
  fdem::detail::require(!axes.empty(), "sweep grid axes", 0, "must not be empty");
  std::size_t total = 1;
  for (const auto& a : axes) {
    fdem::detail::require(!a.values.empty(), "sweep grid axis", a.name, "has no values");
    total *= a.values.size();
  }
  std::vector<point> pts(total);
  for (std::size_t k = 0; k < total; ++k) {
    std::size_t rest = k;
    auto& p = pts[k].params;
    p.resize(axes.size());
    for (std::size_t i = axes.size(); i-- > 0;) {
      const auto& a = axes[i];
      p[i] = {a.name, a.values[rest % a.values.size()]};
      rest /= a.values.size();
    }
  }
  return pts;
}

} // namespace fdem::sweep
