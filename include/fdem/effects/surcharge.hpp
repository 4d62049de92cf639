// Surcharge on the ground surface (a road, a crane pad, a spoil heap): vertical line loads and
// pressures at given plan positions and extents, put on the exposed upper faces of the active
// blocks under them (the highest upward-facing face above each point), from a given stage on.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/effects/block_loads.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace fdem {

/// A vertical line load [N/m] along x at plan position y, downward. Plane strain: per metre of
/// the section. 3D: per metre along x over [x0, x1] (unbounded: the model's extent in x).
struct line_load {
  double y = 0.0;
  double force = 0.0; ///< [N/m], > 0 (downward)
  double x0 = -HUGE_VAL, x1 = HUGE_VAL;
};

/// A vertical pressure [Pa] per plan area over y in [y0, y1] (and, in 3D, x in [x0, x1];
/// unbounded: the model's extent in x), downward.
struct pressure_load {
  double y0 = 0.0, y1 = 0.0;
  double pressure = 0.0; ///< [Pa], > 0 (downward)
  double x0 = -HUGE_VAL, x1 = HUGE_VAL;
};

namespace detail {

/// Where a vertical line from above first meets the blocks: the block (-1: none) and z there.
struct ground_hit {
  int block = -1;
  double z = -HUGE_VAL;
};

/// The upward-facing faces of the active blocks (the candidates for the ground surface), and the
/// highest one above a plan point.
template <class Space> struct ground_surface;

template <> struct ground_surface<plane_strain> {
  using space = plane_strain;
  struct face {
    int block;
    Eigen::Vector2d a, b; ///< ends, a.y < b.y
  };
  std::vector<face> faces;
  template <class Model> ground_surface(const Model& m, int) {
    for (int blk = 0; blk < m.num_blocks(); ++blk) {
      if (!m.is_active(blk)) continue;
      const auto& o = m.shape(blk).outline;
      for (std::size_t e = 0; e < o.size(); ++e) {
        const Eigen::Vector2d p = o[e], q = o[(e + 1) % o.size()];
        // Counter-clockwise: an edge running toward -y has its outward normal up.
        if (q.x() < p.x() && (p.x() - q.x()) > 1e-12 * (q - p).norm()) faces.push_back({blk, q, p});
      }
    }
  }
  ground_hit highest(double y) const {
    ground_hit h;
    for (const auto& f : faces) {
      if (y < f.a.x() || y > f.b.x()) continue;
      const double t = (y - f.a.x()) / (f.b.x() - f.a.x());
      const double z = f.a.y() + t * (f.b.y() - f.a.y());
      if (z > h.z) h = {f.block, z}; // ties: the lower block index (faces in block order)
    }
    return h;
  }
};

template <> struct ground_surface<space_3d> {
  using space = space_3d;
  struct face {
    int block;
    const geometry::face* f;
    Eigen::Vector2d lo, hi; ///< plan bounds
  };
  std::vector<face> faces;
  double x_lo = HUGE_VAL, x_hi = -HUGE_VAL;
  int samples = 32;
  template <class Model> ground_surface(const Model& m, int n) : samples(n) {
    for (int blk = 0; blk < m.num_blocks(); ++blk) {
      if (!m.is_active(blk)) continue;
      for (const auto& f : m.shape(blk).body.faces) {
        for (const auto& v : f.loop) {
          x_lo = std::min(x_lo, v.x());
          x_hi = std::max(x_hi, v.x());
        }
        if (!(f.normal.z() > 1e-9) || f.loop.size() < 3) continue;
        face g{blk, &f, Eigen::Vector2d::Constant(HUGE_VAL), Eigen::Vector2d::Constant(-HUGE_VAL)};
        for (const auto& v : f.loop) {
          g.lo = g.lo.cwiseMin(Eigen::Vector2d(v.x(), v.y()));
          g.hi = g.hi.cwiseMax(Eigen::Vector2d(v.x(), v.y()));
        }
        faces.push_back(g);
      }
    }
  }
  ground_hit highest(double x, double y) const {
    ground_hit h;
    for (const auto& g : faces) {
      if (x < g.lo.x() || x > g.hi.x() || y < g.lo.y() || y > g.hi.y()) continue;
      const auto& loop = g.f->loop;
      // Seen from above an upward face runs counter-clockwise: inside = left of every edge.
      bool inside = true;
      const double tol = 1e-12 * ((g.hi - g.lo).squaredNorm() + 1e-300);
      for (std::size_t k = 0; k < loop.size() && inside; ++k) {
        const Eigen::Vector3d& a = loop[k];
        const Eigen::Vector3d& b = loop[(k + 1) % loop.size()];
        inside = (b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x()) >= -tol;
      }
      if (!inside) continue;
      const Eigen::Vector3d& n = g.f->normal;
      const double z = (g.f->offset - n.x() * x - n.y() * y) / n.z();
      if (z > h.z) h = {g.block, z};
    }
    return h;
  }
};

} // namespace detail

/// Surcharge loads on the ground surface. Each load goes to the highest upward-facing face of an
/// active block above each of its points: exact in plane strain (the strip is split where the
/// surface's faces change), on a grid of `samples` x `samples` points (lines: `samples` points)
/// in 3D. The report's note per load gives the part placed and the blocks loaded: a load that
/// touches no block has none, one partly off the ground places less than it asks.
struct surcharge {
  static constexpr const char* name = "surcharge";
  std::vector<line_load> lines;
  std::vector<pressure_load> pressures;
  int from_stage = 0; ///< first stage the loads act in
  int samples = 32;   ///< 3D: sample points per side of a pressure (per line load)

  /// Throws invalid_parameter naming the load and field for a load that is not finite and > 0,
  /// a pressure of zero extent (y1 <= y0, x1 <= x0) or NaN bounds.
  void validate() const {
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const auto& l = lines[k];
      const std::string w = "surcharge.lines[" + std::to_string(k) + "].";
      detail::require_finite((w + "y [m]").c_str(), l.y);
      detail::require_positive((w + "force [N/m]").c_str(), l.force);
      detail::require(!std::isnan(l.x0) && !std::isnan(l.x1) && l.x1 > l.x0, (w + "x1 [m]").c_str(),
                      l.x1, "must be greater than x0 (a line of nonzero extent)");
    }
    for (std::size_t k = 0; k < pressures.size(); ++k) {
      const auto& p = pressures[k];
      const std::string w = "surcharge.pressures[" + std::to_string(k) + "].";
      detail::require_finite((w + "y0 [m]").c_str(), p.y0);
      detail::require_finite((w + "y1 [m]").c_str(), p.y1);
      detail::require(p.y1 > p.y0, (w + "y1 [m]").c_str(), p.y1,
                      "must be greater than y0 (a pressure of nonzero extent)");
      detail::require_positive((w + "pressure [Pa]").c_str(), p.pressure);
      detail::require(!std::isnan(p.x0) && !std::isnan(p.x1) && p.x1 > p.x0, (w + "x1 [m]").c_str(),
                      p.x1, "must be greater than x0 (a pressure of nonzero extent)");
    }
    detail::require(from_stage >= 0, "surcharge.from_stage", from_stage, "must be >= 0");
    detail::require(samples >= 1 && samples <= 4096, "surcharge.samples", samples,
                    "must be in [1, 4096]");
  }

  bool acts_at(int stage) const {
    return stage >= from_stage && (!lines.empty() || !pressures.empty());
  }

  /// Adds the loads of `stage` on the active blocks of `m` to `out`, one note per load (lines,
  /// then pressures).
  template <class Model>
  void add_loads(const Model& m, int stage, block_loads<typename Model::space>& out,
                 effects_report& report) const {
    validate();
    if (!acts_at(stage)) return;
    detail::vertical_gravity(m.gravity(), name);
    const detail::ground_surface<typename Model::space> top(m, samples);
    for (std::size_t k = 0; k < lines.size(); ++k)
      report.notes.push_back(place_line(top, lines[k], static_cast<int>(k), out));
    for (std::size_t k = 0; k < pressures.size(); ++k)
      report.notes.push_back(
          place_pressure(top, pressures[k], static_cast<int>(lines.size() + k), out));
  }

private:
  template <class G>
  static load_note place_line(const G& top, const line_load& l, int item,
                              block_loads<typename G::space>& out) {
    load_note n;
    n.effect = name;
    n.item = item;
    n.what = "line load at y = " + std::to_string(l.y) + " m";
    std::set<int> blocks;
    if constexpr (G::space::dim == 2) {
      n.requested = l.force;
      const auto hit = top.highest(l.y);
      if (hit.block >= 0) {
        out.add_force_at(hit.block, Eigen::Vector2d(0, -l.force), Eigen::Vector2d(l.y, hit.z));
        n.placed = l.force;
        blocks.insert(hit.block);
      }
    } else {
      const double x0 = std::max(l.x0, top.x_lo), x1 = std::min(l.x1, top.x_hi);
      n.requested = l.force * (x1 - x0);
      const int ns = top.samples;
      for (int i = 0; i < ns && x1 > x0; ++i) {
        const double x = x0 + (x1 - x0) * (i + 0.5) / ns, f = l.force * (x1 - x0) / ns;
        const auto hit = top.highest(x, l.y);
        if (hit.block < 0) continue;
        out.add_force_at(hit.block, Eigen::Vector3d(0, 0, -f), Eigen::Vector3d(x, l.y, hit.z));
        n.placed += f;
        blocks.insert(hit.block);
      }
    }
    n.blocks = static_cast<int>(blocks.size());
    return n;
  }

  template <class G>
  static load_note place_pressure(const G& top, const pressure_load& p, int item,
                                  block_loads<typename G::space>& out) {
    load_note n;
    n.effect = name;
    n.item = item;
    n.what = "pressure on y in [" + std::to_string(p.y0) + ", " + std::to_string(p.y1) + "] m";
    std::set<int> blocks;
    if constexpr (G::space::dim == 2) {
      n.requested = p.pressure * (p.y1 - p.y0);
      // Split at every face end inside the strip: on each piece one face is highest.
      std::vector<double> ys{p.y0, p.y1};
      for (const auto& f : top.faces)
        for (double y : {f.a.x(), f.b.x()})
          if (y > p.y0 && y < p.y1) ys.push_back(y);
      std::sort(ys.begin(), ys.end());
      for (std::size_t k = 0; k + 1 < ys.size(); ++k) {
        const double u = ys[k], v = ys[k + 1];
        if (!(v > u)) continue;
        const double mid = 0.5 * (u + v), f = p.pressure * (v - u);
        const auto hit = top.highest(mid);
        if (hit.block < 0) continue;
        out.add_force_at(hit.block, Eigen::Vector2d(0, -f), Eigen::Vector2d(mid, hit.z));
        n.placed += f;
        blocks.insert(hit.block);
      }
    } else {
      const double x0 = std::max(p.x0, top.x_lo), x1 = std::min(p.x1, top.x_hi);
      n.requested = p.pressure * (p.y1 - p.y0) * std::max(0.0, x1 - x0);
      const int ns = top.samples;
      const double da = (x1 - x0) * (p.y1 - p.y0) / (static_cast<double>(ns) * ns);
      for (int i = 0; i < ns && x1 > x0; ++i)
        for (int j = 0; j < ns; ++j) {
          const double x = x0 + (x1 - x0) * (i + 0.5) / ns;
          const double y = p.y0 + (p.y1 - p.y0) * (j + 0.5) / ns;
          const auto hit = top.highest(x, y);
          if (hit.block < 0) continue;
          out.add_force_at(hit.block, Eigen::Vector3d(0, 0, -p.pressure * da),
                           Eigen::Vector3d(x, y, hit.z));
          n.placed += p.pressure * da;
          blocks.insert(hit.block);
        }
    }
    n.blocks = static_cast<int>(blocks.size());
    return n;
  }
};

} // namespace fdem
