// The loads effects put on blocks: an accumulator of forces (with their points of application,
// turned into moments about each block's centroid) and of the pore pressure at lump points, and
// the report of where each load landed (so a scene can say which load touched no block).
#pragma once

#include "fdem/detail/require.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

namespace fdem {

namespace detail {
/// Effects that load by z (water, surcharge, pseudo-static) need gravity along -z; returns |g|.
inline double vertical_gravity(const Eigen::Vector3d& g, const char* effect) {
  require(std::abs(g.x()) <= 1e-12 * g.norm() && std::abs(g.y()) <= 1e-12 * g.norm() && g.z() < 0,
          "gravity (x, y, z) [m/s^2]", g.transpose(),
          (std::string("must point along -z for the ") + effect + " effect (z is up)").c_str());
  return -g.z();
}
} // namespace detail

/// Where one load item of an effect landed: the resultant asked for and the part placed on
/// blocks (both magnitudes [N, or N/m in plane strain]), and on how many blocks. A load that
/// touches no block has blocks == 0; one partly off the ground has placed < requested.
struct load_note {
  std::string effect; ///< the effect's name ("surcharge", "pseudo_static", "joint_water")
  int item = 0;       ///< index of the load within its effect (surcharge: lines, then pressures)
  std::string what;   ///< a short description ("line load at y = 12 m")
  double requested = 0, placed = 0;
  int blocks = 0;
  /// Whether the load found blocks to act on.
  bool touched() const { return blocks > 0; }
  /// Whether all of it was placed (to a relative 1e-9).
  bool complete() const { return std::abs(placed - requested) <= 1e-9 * std::abs(requested); }
};

/// What apply_effects did: one note per load item of every effect that acted at the stage.
struct effects_report {
  std::vector<load_note> notes;
  /// The notes of loads that touched no block (a scene should refuse or warn about them).
  std::vector<load_note> untouched() const {
    std::vector<load_note> out;
    for (const auto& n : notes)
      if (!n.touched()) out.push_back(n);
    return out;
  }
};

/// Per-block external loads being assembled for one stage: D forces then R moments about the
/// block's centroid, in double, and the pore pressure at every lump point.
template <class Space> class block_loads {
public:
  static constexpr int D = Space::dim, R = Space::rot, W = Space::dim + Space::rot,
                       P = Space::points;
  using vec = Eigen::Matrix<double, D, 1>;
  using moment = Eigen::Matrix<double, R, 1>;

  /// Zero loads for the model's blocks, centroids and lump points.
  template <class Model>
  explicit block_loads(const Model& m)
      : values_(static_cast<std::size_t>(m.num_blocks()) * W, 0.0),
        pore_(static_cast<std::size_t>(m.num_contacts()) * P, 0.0) {
    centroids_.reserve(static_cast<std::size_t>(m.num_blocks()));
    for (int b = 0; b < m.num_blocks(); ++b)
      centroids_.push_back(m.centroid(b));
  }

  int num_blocks() const { return static_cast<int>(centroids_.size()); }

  /// Adds force f acting through block b's centroid.
  void add_force(int b, const vec& f) {
    double* v = at(b);
    for (int d = 0; d < D; ++d)
      v[d] += f(d);
  }
  /// Adds force f acting at world point p: F += f, M += (p - c_b) x f.
  void add_force_at(int b, const vec& f, const vec& p) {
    add_force(b, f);
    const vec r = p - centroids_[static_cast<std::size_t>(b)];
    double* v = at(b);
    if constexpr (D == 2) {
      v[2] += r(0) * f(1) - r(1) * f(0); // about x: (y, z) plane
    } else {
      const Eigen::Vector3d m = r.cross(f);
      for (int k = 0; k < 3; ++k)
        v[3 + k] += m(k);
    }
  }
  /// Adds a moment (about any point: a couple) to block b.
  void add_moment(int b, const moment& m) {
    double* v = at(b);
    for (int r = 0; r < R; ++r)
      v[D + r] += m(r);
  }

  vec force(int b) const {
    vec f;
    for (int d = 0; d < D; ++d)
      f(d) = values_[static_cast<std::size_t>(b) * W + static_cast<std::size_t>(d)];
    return f;
  }
  moment moment_of(int b) const {
    moment m;
    for (int r = 0; r < R; ++r)
      m(r) = values_[static_cast<std::size_t>(b) * W + static_cast<std::size_t>(D + r)];
    return m;
  }

  /// Adds p [Pa] to the pore pressure of lump point k of contact c.
  void add_pore_pressure(int c, int k, double p) {
    pore_[static_cast<std::size_t>(c) * P + static_cast<std::size_t>(k)] += p;
  }
  double pore_pressure(int c, int k) const {
    return pore_[static_cast<std::size_t>(c) * P + static_cast<std::size_t>(k)];
  }

  /// The loads in model::set_external_loads's layout.
  const std::vector<double>& values() const { return values_; }
  /// The pore pressures in model::set_pore_pressures's layout.
  const std::vector<double>& pore_pressures() const { return pore_; }

private:
  double* at(int b) {
    detail::require(b >= 0 && b < num_blocks(), "block index", b, "is out of range");
    return values_.data() + static_cast<std::size_t>(b) * W;
  }
  std::vector<double> values_, pore_;
  std::vector<vec> centroids_;
};

} // namespace fdem
