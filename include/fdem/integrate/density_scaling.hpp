// Density scaling to a typical block's time step (docs/MODEL.md sect. 5): clipped slivers have a
// far smaller stable step than whole cells and would set the step of the whole model. Giving them
// fictitious inertia (gravity stays on the real mass) changes the path to equilibrium, never the
// equilibrium, and lets every block advance at the step of a typical one.
#pragma once

#include "fdem/detail/require.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace fdem {

/// Scales the density of every block whose own stable step is below the `quantile` of the free
/// blocks' stable steps (0 = the shortest: nothing scaled; 0.5 = the median), and returns that
/// step times `factor`, to be passed as relax_options::time_step. Returns 0 (relax picks its own
/// step) for a model without free blocks or springs. Call it once, after the boundary conditions
/// are set.
template <class Model>
double scale_density_to_quantile(Model& m, double quantile = 0.5, double factor = 0.8) {
  detail::require(std::isfinite(quantile) && quantile >= 0 && quantile <= 1,
                  "density scaling quantile", quantile, "must be in [0, 1]");
  detail::require(std::isfinite(factor) && factor > 0 && factor <= 1,
                  "density scaling time step factor", factor, "must be in (0, 1]");
  std::vector<double> limits; // 2 / omega of each free block with springs
  for (int b : m.free_blocks())
    if (m.omega_squared_bound(b) > 0) limits.push_back(2.0 / std::sqrt(m.omega_squared_bound(b)));
  if (limits.empty()) return 0.0;
  // The q-quantile of the steps: the blocks below it are the ones scaled.
  const auto k =
      static_cast<std::size_t>(std::floor(quantile * static_cast<double>(limits.size() - 1)));
  std::nth_element(limits.begin(), limits.begin() + static_cast<std::ptrdiff_t>(k), limits.end());
  const double dt = factor * limits[k];
  m.scale_density_for(dt, factor);
  return dt;
}

} // namespace fdem
