// Block generation: joint sets tessellate space into parallelepiped cells (parallelograms in plane
// strain); a prismatic domain keeps the cells whose centroid lies inside it, or clips them to it.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/joint_set.hpp"

#include <Eigen/LU>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace fdem {

/// How cells become blocks.
struct generation_options {
  /// Clip boundary cells to the domain (general convex blocks); otherwise keep whole cells by
  /// centroid. Clipping needs a convex section.
  bool clip = false;
  /// With clipping, drop pieces smaller than this fraction of a whole cell (slivers would set a
  /// tiny time step and carry no load worth modelling).
  double min_fraction = 0.05;
  /// Refuse models above this many blocks; 0 = as many as the available memory allows.
  std::size_t max_blocks = 0;

  void validate() const {
    detail::require(std::isfinite(min_fraction) && min_fraction >= 0 && min_fraction < 1,
                    "generation_options.min_fraction", min_fraction, "must be in [0, 1)");
  }
};

/// Generated blocks, their lattice cell indices and the joint sets that cut them (face tags index
/// into `sets`).
template <class Space> struct rock_mass {
  std::vector<block_shape<Space>> blocks;
  std::vector<std::array<long, 3>> cells;
  std::vector<joint_set> sets;
  /// The general cutter's pieces dropped below min_fraction (not blocks; what a block resting
  /// on one rests on: build.hpp's boundary rule). The lattice generators leave it empty.
  std::vector<block_shape<Space>> dropped;
};

namespace detail {

/// Bytes one block costs with its contacts (shape, state and ~3 contacts with lump points),
/// measured on the lattice models; used to refuse a model before allocating it.
template <class Space> constexpr double bytes_per_block() {
  return Space::dim == 3 ? 4096.0 : 1024.0;
}

inline double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  while (in >> key >> kb) {
    if (key == "MemAvailable:") return kb * 1024.0;
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  return 8.0 * 1024 * 1024 * 1024; // unknown: assume 8 GiB
}

/// A block count as an integer while it fits one (a cast of 1e30 to long long is undefined).
inline std::string count_text(double n) {
  std::ostringstream os;
  if (n < 9e18)
    os << static_cast<long long>(n);
  else
    os << n;
  return os.str();
}

inline void check_block_budget(double estimate, std::size_t max_blocks, double bytes_each) {
  const double mem = available_memory_bytes();
  const double limit = max_blocks ? static_cast<double>(max_blocks) : 0.8 * mem / bytes_each;
  if (estimate > limit) {
    std::ostringstream os;
    os << "fdem: the domain would hold about " << count_text(estimate)
       << " blocks, above the limit of " << count_text(limit)
       << (max_blocks ? " (generation_options.max_blocks)" : " that fit in the available memory")
       << " (about " << estimate * bytes_each / (1024.0 * 1024 * 1024)
       << " GiB needed); use a larger spacing or a smaller domain";
    throw invalid_parameter(os.str());
  }
}

/// The range of n . p - offset over the points `pts` for a set's normal n.
template <class Points>
std::array<double, 2> plane_distance_range(const joint_set& s, const Points& pts) {
  const Eigen::Vector3d n = s.normal();
  double lo = 1e300, hi = -1e300;
  for (const auto& p : pts) {
    const double d = n.dot(p) - s.offset;
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  return {lo, hi};
}

/// Index range of a set's slabs that can meet the points `pts` (projected on its normal).
template <class Points> std::array<long, 2> slab_range(const joint_set& s, const Points& pts) {
  const auto [lo, hi] = plane_distance_range(s, pts);
  return {static_cast<long>(std::floor(lo / s.spacing)) - 1,
          static_cast<long>(std::ceil(hi / s.spacing)) + 1};
}

inline std::vector<Eigen::Vector3d> domain_corners(const prism_domain& d) {
  std::vector<Eigen::Vector3d> pts;
  for (const auto& v : d.section) {
    pts.emplace_back(0.0, v.x(), v.y());
    pts.emplace_back(d.length_x, v.x(), v.y());
  }
  return pts;
}

inline void validate_sets(const std::vector<joint_set>& sets) {
  for (std::size_t k = 0; k < sets.size(); ++k) {
    try {
      sets[k].validate();
    } catch (const invalid_parameter& e) {
      throw invalid_parameter(std::string(e.what()) + " (joint set " + std::to_string(k) + " '" +
                              sets[k].name + "')");
    }
  }
}

} // namespace detail

/// Cuts the domain into blocks with three linearly independent joint sets (3D).
inline rock_mass<space_3d> generate_3d(const std::vector<joint_set>& sets,
                                       const prism_domain& domain,
                                       const generation_options& opt = {}) {
  detail::validate_sets(sets);
  domain.validate();
  opt.validate();
  detail::require(sets.size() == 3, "number of joint sets", sets.size(),
                  "3D generation needs exactly three joint sets");
  std::array<Eigen::Vector3d, 3> n{sets[0].normal(), sets[1].normal(), sets[2].normal()};
  Eigen::Matrix3d m;
  for (int k = 0; k < 3; ++k)
    m.row(k) = n[static_cast<std::size_t>(k)].transpose();
  const double det = std::abs(m.determinant());
  detail::require(det > 1e-6, "|det(n1, n2, n3)| of the joint-set normals", det,
                  "joint sets must be linearly independent (no two parallel, not all in one "
                  "plane)");
  if (opt.clip)
    detail::require(geometry::is_convex_ccw(domain.section), "prism_domain.section convex", 0,
                    "clipping needs a convex counter-clockwise section");
  const double cell_volume = sets[0].spacing * sets[1].spacing * sets[2].spacing / det;
  detail::check_block_budget(domain.area() * domain.length_x / cell_volume * 1.1 + 8,
                             opt.max_blocks, detail::bytes_per_block<space_3d>());

  const auto corners = detail::domain_corners(domain);
  std::array<std::array<long, 2>, 3> range;
  for (std::size_t k = 0; k < 3; ++k)
    range[k] = detail::slab_range(sets[k], corners);

  rock_mass<space_3d> out;
  out.sets = sets;
  const double tol = 1e-9 * std::cbrt(cell_volume);
  for (long i = range[0][0]; i < range[0][1]; ++i)
    for (long j = range[1][0]; j < range[1][1]; ++j)
      for (long k = range[2][0]; k < range[2][1]; ++k) {
        const std::array<long, 3> idx{i, j, k};
        std::array<double, 3> lo, hi;
        for (std::size_t s = 0; s < 3; ++s) {
          lo[s] = sets[s].offset + static_cast<double>(idx[s]) * sets[s].spacing;
          hi[s] = lo[s] + sets[s].spacing;
        }
        const Eigen::Vector3d mid =
            m.inverse() *
            Eigen::Vector3d(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2]));
        geometry::polyhedron ph = geometry::parallelepiped(n, lo, hi, {0, 1, 2});
        if (!opt.clip) {
          if (mid.x() < 0 || mid.x() > domain.length_x ||
              !geometry::contains(domain.section, {mid.y(), mid.z()}))
            continue;
        } else {
          const auto& sec = domain.section;
          ph = geometry::clip(ph, -Eigen::Vector3d::UnitX(), 0.0, -1, tol);
          if (!ph.faces.empty())
            ph = geometry::clip(ph, Eigen::Vector3d::UnitX(), domain.length_x, -1, tol);
          for (std::size_t e = 0; e < sec.size() && !ph.faces.empty(); ++e) {
            const geometry::vec2 a = sec[e], b = sec[(e + 1) % sec.size()];
            const geometry::vec2 out2 = geometry::vec2(b.y() - a.y(), a.x() - b.x()).normalized();
            const Eigen::Vector3d nn(0.0, out2.x(), out2.y());
            ph = geometry::clip(ph, nn, out2.dot(a), -1, tol);
          }
          if (ph.faces.empty() || geometry::moments(ph).volume < opt.min_fraction * cell_volume)
            continue;
        }
        out.blocks.push_back({std::move(ph)});
        out.cells.push_back(idx);
      }
  return out;
}

/// Cuts the cross-section into plane-strain blocks. Sets whose planes are normal to x do not
/// cut the section and are ignored; the others must strike along x (two of them).
inline rock_mass<plane_strain> generate_plane_strain(const std::vector<joint_set>& sets,
                                                     const prism_domain& domain,
                                                     const generation_options& opt = {}) {
  detail::validate_sets(sets);
  domain.validate();
  opt.validate();
  std::vector<std::size_t> in_plane;
  for (std::size_t k = 0; k < sets.size(); ++k) {
    const double nx = sets[k].normal().x();
    if (std::abs(std::abs(nx) - 1.0) < 1e-9)
      continue; // a plane normal to x: parallel to the section
    detail::require(std::abs(nx) < 1e-9, ("joint set " + std::to_string(k) + " normal x").c_str(),
                    nx,
                    "plane strain needs sets that strike along x (normal in y-z) or are normal "
                    "to x; this scene is not uniform along x: use the 3D model");
    in_plane.push_back(k);
  }
  detail::require(in_plane.size() == 2, "number of joint sets cutting the y-z section",
                  in_plane.size(), "plane strain needs exactly two");
  const Eigen::Vector3d n0 = sets[in_plane[0]].normal(), n1 = sets[in_plane[1]].normal();
  Eigen::Matrix2d m;
  m << n0.y(), n0.z(), n1.y(), n1.z();
  const double det = std::abs(m.determinant());
  detail::require(det > 1e-6, "|det(n1, n2)| of the in-plane joint-set normals", det,
                  "joint sets must be linearly independent (not parallel)");
  if (opt.clip)
    detail::require(geometry::is_convex_ccw(domain.section), "prism_domain.section convex", 0,
                    "clipping needs a convex counter-clockwise section");
  const double s0 = sets[in_plane[0]].spacing, s1 = sets[in_plane[1]].spacing;
  const double cell_area = s0 * s1 / det;
  detail::check_block_budget(domain.area() / cell_area * 1.1 + 4, opt.max_blocks,
                             detail::bytes_per_block<plane_strain>());

  const auto corners = detail::domain_corners(domain);
  const auto r0 = detail::slab_range(sets[in_plane[0]], corners);
  const auto r1 = detail::slab_range(sets[in_plane[1]], corners);
  const Eigen::Matrix2d inv = m.inverse();
  const int tag0 = static_cast<int>(in_plane[0]), tag1 = static_cast<int>(in_plane[1]);
  const double tol = 1e-9 * std::sqrt(cell_area);

  rock_mass<plane_strain> out;
  out.sets = sets;
  for (long i = r0[0]; i < r0[1]; ++i)
    for (long j = r1[0]; j < r1[1]; ++j) {
      const double lo0 = sets[in_plane[0]].offset + static_cast<double>(i) * s0, hi0 = lo0 + s0;
      const double lo1 = sets[in_plane[1]].offset + static_cast<double>(j) * s1, hi1 = lo1 + s1;
      // Corners in order (lo,lo) (hi,lo) (hi,hi) (lo,hi); edge tags follow the slab each edge
      // lies on: edge 0 on set 1's lo plane, edge 1 on set 0's hi plane, and so on.
      geometry::polygon poly{inv * geometry::vec2(lo0, lo1), inv * geometry::vec2(hi0, lo1),
                             inv * geometry::vec2(hi0, hi1), inv * geometry::vec2(lo0, hi1)};
      std::vector<int> tags{tag1, tag0, tag1, tag0};
      if (geometry::signed_area(poly) < 0) {
        std::reverse(poly.begin(), poly.end());
        // Reversal maps edge e (v_e -> v_e+1) to edge 2 - e (mod 4).
        tags = {tags[2], tags[1], tags[0], tags[3]};
      }
      if (!opt.clip) {
        const geometry::vec2 mid = inv * geometry::vec2(0.5 * (lo0 + hi0), 0.5 * (lo1 + hi1));
        if (!geometry::contains(domain.section, mid)) continue;
      } else {
        const auto& sec = domain.section;
        for (std::size_t e = 0; e < sec.size() && poly.size() >= 3; ++e) {
          const geometry::vec2 a = sec[e], b = sec[(e + 1) % sec.size()];
          const geometry::vec2 nrm = geometry::vec2(b.y() - a.y(), a.x() - b.x()).normalized();
          // Clip keeping tags: a new edge created by the cut gets tag -1.
          geometry::polygon q;
          std::vector<int> qt;
          const std::size_t m2 = poly.size();
          for (std::size_t v = 0; v < m2; ++v) {
            const geometry::vec2& p = poly[v];
            const geometry::vec2& r = poly[(v + 1) % m2];
            const double dp = nrm.dot(p - a), dr = nrm.dot(r - a);
            if (dp <= tol) {
              q.push_back(p);
              // From a vertex on the cut line toward an outside vertex the edge runs on the cut.
              qt.push_back(dp >= -tol && dr > tol ? -1 : tags[v]);
            }
            if ((dp < -tol && dr > tol) || (dp > tol && dr < -tol)) {
              q.push_back(p + (r - p) * (dp / (dp - dr)));
              qt.push_back(dp < 0 ? -1 : tags[v]);
            }
          }
          // After an exit crossing the output edge runs along the cut (tag -1); after an entry
          // crossing it runs along the original edge.
          poly = q;
          tags = qt;
        }
        if (poly.size() < 3 || geometry::moments(poly).area < opt.min_fraction * cell_area)
          continue;
      }
      out.blocks.push_back({std::move(poly), std::move(tags)});
      out.cells.push_back({i, j, 0});
    }
  return out;
}

} // namespace fdem
