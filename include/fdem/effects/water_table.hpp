// A phreatic surface z_w: a level, the section's polyline z_w(y) (in 3D extruded along x), a
// gridded or any surface z_w(x, y) in 3D, and Hoek & Bray's plane-failure water (a tension crack
// filled to z_w, draining linearly along the sliding plane to zero where it daylights).
#pragma once

#include "fdem/detail/require.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fdem {

/// The water surface: its elevation z_w [m] above any plan position (x, y); z is up. A default
/// water_table is dry (no water anywhere).
class water_table {
public:
  enum class kind { level, section, grid, surface };

  /// A horizontal level at elevation z.
  static water_table level(double z) {
    detail::require_finite("water level z [m]", z);
    water_table w;
    w.kind_ = kind::level;
    w.points_ = {Eigen::Vector2d(0.0, z)};
    return w;
  }

  /// The section's polyline through (y, z_w) points, y strictly increasing (a single-valued
  /// surface), at least 2 points; beyond its ends the level of its end point. In 3D it is the
  /// same at every x (extruded).
  static water_table section(std::vector<Eigen::Vector2d> points) {
    detail::require(points.size() >= 2, "water surface points", points.size(),
                    "a polyline needs at least 2 (y, z) points (a level: water_table::level)");
    for (std::size_t k = 0; k < points.size(); ++k) {
      detail::require(points[k].allFinite(), "water surface point (y, z) [m]",
                      points[k].transpose(), "must be finite");
      if (k > 0 && !(points[k].x() > points[k - 1].x()))
        detail::require(false, "water surface point y [m]", points[k].x(),
                        ("must be greater than the previous point's y, " +
                         std::to_string(points[k - 1].x()) +
                         ": z_w(y) must be single-valued, its points in increasing y")
                            .c_str());
    }
    water_table w;
    w.kind_ = kind::section;
    w.points_ = std::move(points);
    return w;
  }

  /// 3D: z_w on a regular grid, bilinear between nodes: node (i, j) at (x0 + i dx, y0 + j dy)
  /// has z[j * nx + i]; outside the grid the nearest edge's value.
  static water_table grid(double x0, double dx, int nx, double y0, double dy, int ny,
                          std::vector<double> z) {
    detail::require_finite("water grid x0 [m]", x0);
    detail::require_finite("water grid y0 [m]", y0);
    detail::require_positive("water grid dx [m]", dx);
    detail::require_positive("water grid dy [m]", dy);
    detail::require(nx >= 2 && ny >= 2, "water grid nodes (nx, ny)", Eigen::Vector2i(nx, ny),
                    "must be at least 2 x 2");
    detail::require(z.size() == static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny),
                    "water grid values", z.size(), "must be nx * ny");
    for (double v : z)
      detail::require_finite("water grid z [m]", v);
    water_table w;
    w.kind_ = kind::grid;
    w.grid_ = std::make_shared<const grid_data>(grid_data{x0, dx, nx, y0, dy, ny, std::move(z)});
    return w;
  }

  /// 3D: any surface z_w(x, y) (it must return finite values; apply_effects checks each one).
  static water_table surface(std::function<double(double, double)> z_w) {
    detail::require(static_cast<bool>(z_w), "water surface function", "empty", "must be callable");
    water_table w;
    w.kind_ = kind::surface;
    w.fn_ = std::move(z_w);
    return w;
  }

  /// Hoek & Bray's plane failure in the section: the sliding plane daylights at `daylight` (y, z),
  /// a tension crack meets it at `crack_base` (y, z), and the crack holds water to depth
  /// `crack_water_depth` above its base. The pressure falls linearly along the plane from
  /// gamma_w z_w at the crack's base to 0 at the daylight point, and is hydrostatic in the crack:
  /// the surface is the straight line from the daylight point to the crack's water level, level
  /// beyond (the toe's level in front, the crack's behind).
  static water_table hoek_bray(const Eigen::Vector2d& daylight, const Eigen::Vector2d& crack_base,
                               double crack_water_depth) {
    detail::require(daylight.allFinite(), "Hoek-Bray daylight point (y, z) [m]",
                    daylight.transpose(), "must be finite");
    detail::require(crack_base.allFinite(), "Hoek-Bray crack base (y, z) [m]",
                    crack_base.transpose(), "must be finite");
    detail::require(std::isfinite(crack_water_depth) && crack_water_depth >= 0,
                    "Hoek-Bray crack water depth z_w [m]", crack_water_depth, "must be >= 0");
    detail::require(crack_base.x() != daylight.x(), "Hoek-Bray crack base y [m]", crack_base.x(),
                    "must differ from the daylight point's y (the plane is not vertical)");
    const Eigen::Vector2d top(crack_base.x(), crack_base.y() + crack_water_depth);
    return crack_base.x() > daylight.x() ? section({daylight, top}) : section({top, daylight});
  }

  /// A stage's surface drawn down to an excavation floor: z_floor in front of the face (y <=
  /// y_face, the face being at -y of the rock), rising linearly from (y_face, z_floor) to join
  /// this surface at y_join > y_face, this surface behind. Of a level or a section only.
  water_table drawn_down(double y_face, double z_floor, double y_join) const {
    detail::require(kind_ == kind::level || kind_ == kind::section, "water table kind",
                    static_cast<int>(kind_), "drawn_down needs a level or a section polyline");
    detail::require_finite("drawdown face y [m]", y_face);
    detail::require_finite("drawdown floor z [m]", z_floor);
    detail::require(std::isfinite(y_join) && y_join > y_face, "drawdown join y [m]", y_join,
                    "must be greater than the face's y");
    std::vector<Eigen::Vector2d> pts{{y_face, std::min(z_floor, at(0.0, y_face))},
                                     {y_join, at(0.0, y_join)}};
    if (kind_ == kind::section)
      for (const auto& p : points_)
        if (p.x() > y_join) pts.push_back(p);
    return section(std::move(pts));
  }

  kind type() const { return kind_; }
  /// A level: z_w is the same everywhere (pressure integrals are exact without subdivision).
  bool is_level() const { return kind_ == kind::level; }
  /// The polyline's (y, z) points (a level: one point (0, z)); empty for grid and surface.
  const std::vector<Eigen::Vector2d>& points() const { return points_; }

  /// z_w at plan position (x, y); plane strain passes x = 0.
  double at(double x, double y) const {
    switch (kind_) {
    case kind::level:
      return points_[0].y();
    case kind::section:
      return section_at(y);
    case kind::grid:
      return grid_at(x, y);
    case kind::surface:
      break;
    }
    const double z = fn_(x, y);
    detail::require_finite("water surface z_w(x, y) [m]", z);
    return z;
  }

  /// Breaks of the surface's slope along y (the polyline's vertices), for exact integrals.
  std::vector<double> breaks_y() const {
    std::vector<double> out;
    if (kind_ == kind::section)
      for (const auto& p : points_)
        out.push_back(p.x());
    return out;
  }

private:
  struct grid_data {
    double x0, dx;
    int nx;
    double y0, dy;
    int ny;
    std::vector<double> z;
  };

  double section_at(double y) const {
    if (y <= points_.front().x()) return points_.front().y();
    if (y >= points_.back().x()) return points_.back().y();
    const auto it = std::upper_bound(points_.begin(), points_.end(), y,
                                     [](double v, const Eigen::Vector2d& p) { return v < p.x(); });
    const Eigen::Vector2d& b = *it;
    const Eigen::Vector2d& a = *(it - 1);
    const double t = (y - a.x()) / (b.x() - a.x());
    return a.y() + t * (b.y() - a.y());
  }

  double grid_at(double x, double y) const {
    const grid_data& g = *grid_;
    auto cell = [](double v, double v0, double dv, int n, int& i, double& t) {
      const double s = std::clamp((v - v0) / dv, 0.0, static_cast<double>(n - 1));
      i = std::min(static_cast<int>(s), n - 2);
      t = s - i;
    };
    int i = 0, j = 0;
    double tx = 0, ty = 0;
    cell(x, g.x0, g.dx, g.nx, i, tx);
    cell(y, g.y0, g.dy, g.ny, j, ty);
    auto z = [&](int a, int b) {
      return g.z[static_cast<std::size_t>(b) * static_cast<std::size_t>(g.nx) +
                 static_cast<std::size_t>(a)];
    };
    return (1 - ty) * ((1 - tx) * z(i, j) + tx * z(i + 1, j)) +
           ty * ((1 - tx) * z(i, j + 1) + tx * z(i + 1, j + 1));
  }

  kind kind_ = kind::level;
  std::vector<Eigen::Vector2d> points_{Eigen::Vector2d(0.0, -HUGE_VAL)};
  std::shared_ptr<const grid_data> grid_;
  std::function<double(double, double)> fn_;
};

} // namespace fdem
