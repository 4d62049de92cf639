// The general block cutter: any number of joint sets of any orientation, any section (a
// non-convex one is first split into convex pieces along lines through its reflex vertices), every
// piece cut by every plane of every set, and non-persistent sets' faces split at their trace ends
// into open joint and rock bridge. The paper's lattice cases stay with fdem/rockmass/generate.hpp.
//
// Face (edge) tags: k for a face on a plane of set k where that plane is open joint; `intact`
// (the set count: the material after the sets') for rock bridges and construction cuts; -1 for
// the section's boundary.
#pragma once

#include "fdem/blocks/block_shape.hpp"
#include "fdem/detail/require.hpp"
#include "fdem/geometry/polygon.hpp"
#include "fdem/geometry/polyhedron.hpp"
#include "fdem/rockmass/domain.hpp"
#include "fdem/rockmass/generate.hpp"
#include "fdem/rockmass/joint_set.hpp"
#include "fdem/rockmass/persistence.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace fdem {

/// A polygon with one tag per edge (edge i runs from vertex i to vertex i + 1).
struct tagged_polygon {
  geometry::polygon outline;
  std::vector<int> tags;
};

namespace detail {

inline double cross2(const geometry::vec2& a, const geometry::vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Angle from direction a counter-clockwise to direction b, in (-pi, pi].
inline double turn(const geometry::vec2& a, const geometry::vec2& b) {
  return std::atan2(cross2(a, b), a.dot(b));
}

/// Splits `p` along the chord from its vertex `i` in direction `r` to the first boundary point
/// hit; the chord's two new edges get `tag`. Returns false when no chord exists.
inline bool split_at_vertex(const tagged_polygon& p, std::size_t i, const geometry::vec2& r,
                            int tag, double tol, tagged_polygon& a, tagged_polygon& b) {
  const auto& v = p.outline;
  const std::size_t n = v.size();
  double best = 1e300, best_s = 0;
  std::size_t hit = n;
  for (std::size_t j = 0; j < n; ++j) {
    if (j == i || (j + 1) % n == i) continue; // the edges at v
    const geometry::vec2 e = v[(j + 1) % n] - v[j];
    const double den = cross2(r, e);
    if (std::abs(den) < 1e-14 * e.norm()) continue;
    const geometry::vec2 w = v[j] - v[i];
    const double t = cross2(w, e) / den, s = cross2(w, r) / den;
    if (t > tol && s >= -1e-12 && s <= 1 + 1e-12 && t < best) {
      best = t;
      best_s = s;
      hit = j;
    }
  }
  if (hit == n) return false;
  const std::size_t j = hit, j1 = (j + 1) % n;
  const geometry::vec2 h = v[i] + best * r;
  const bool at_start = (h - v[j]).norm() <= tol || best_s <= 0;
  const bool at_end = !at_start && ((h - v[j1]).norm() <= tol || best_s >= 1);
  if ((at_start && j == (i + 1) % n) || (at_end && j1 == (i + n - 1) % n)) return false;
  a = {};
  b = {};
  // a: v_i, v_i+1, ..., v_j, h, back to v_i along the chord.
  for (std::size_t m = i; m != j; m = (m + 1) % n) {
    a.outline.push_back(v[m]);
    a.tags.push_back(p.tags[m]);
  }
  a.outline.push_back(v[j]);
  if (at_start) {
    a.tags.push_back(tag);
  } else {
    a.tags.push_back(p.tags[j]);
    a.outline.push_back(at_end ? v[j1] : h);
    a.tags.push_back(tag);
  }
  // b: h, v_j+1, ..., v_i, back to h along the chord.
  const std::size_t first = at_start ? j : j1;
  if (!at_start && !at_end) {
    b.outline.push_back(h);
    b.tags.push_back(p.tags[j]);
  }
  for (std::size_t m = first; m != i; m = (m + 1) % n) {
    b.outline.push_back(v[m]);
    b.tags.push_back(p.tags[m]);
  }
  b.outline.push_back(v[i]);
  b.tags.push_back(tag);
  return a.outline.size() >= 3 && b.outline.size() >= 3;
}

} // namespace detail

/// Splits a simple counter-clockwise section into convex pieces by chords from its reflex
/// vertices: a vertical chord (down, else up) where it resolves the vertex, else the shortest
/// of the edge extensions and horizontal chords that does. Section edges keep tag -1; the
/// chords get `construction_tag`. A convex section comes back whole.
inline std::vector<tagged_polygon> convex_pieces(const geometry::polygon& section,
                                                 int construction_tag) {
  double extent = 0;
  for (const auto& v : section)
    extent = std::max(extent, v.cwiseAbs().maxCoeff());
  const double tol = 1e-12 * std::max(extent, 1.0);
  std::vector<tagged_polygon> work{{section, std::vector<int>(section.size(), -1)}}, out;
  while (!work.empty()) {
    tagged_polygon p = std::move(work.back());
    work.pop_back();
    const auto& v = p.outline;
    const std::size_t n = v.size();
    std::size_t reflex = n;
    for (std::size_t i = 0; i < n && reflex == n; ++i) {
      const geometry::vec2 e_in = v[i] - v[(i + n - 1) % n], e_out = v[(i + 1) % n] - v[i];
      if (detail::cross2(e_in, e_out) < -1e-12 * e_in.norm() * e_out.norm()) reflex = i;
    }
    if (reflex == n) {
      out.push_back(std::move(p));
      continue;
    }
    const std::size_t i = reflex;
    const geometry::vec2 e_in = (v[i] - v[(i + n - 1) % n]).normalized();
    const geometry::vec2 e_out = (v[(i + 1) % n] - v[i]).normalized();
    // A chord resolves the reflex vertex when both angles it leaves are at most 180 degrees.
    auto resolves = [&](const geometry::vec2& r) {
      const double a1 = detail::turn(e_out, r), a2 = detail::turn(r, -e_in);
      return a1 > 1e-9 && a2 > 1e-9;
    };
    const std::vector<geometry::vec2> preferred{{0, -1}, {0, 1}};
    const std::vector<geometry::vec2> others{e_in, -e_out, {1, 0}, {-1, 0}};
    tagged_polygon a, b, best_a, best_b;
    bool done = false;
    for (const auto& r : preferred)
      if (!done && resolves(r) &&
          detail::split_at_vertex(p, i, r, construction_tag, tol, best_a, best_b))
        done = true;
    double shortest = 1e300;
    for (const auto& r : others) {
      if (done || !resolves(r) || !detail::split_at_vertex(p, i, r, construction_tag, tol, a, b))
        continue;
      // The chord ends at a's last vertex.
      const double len = (a.outline.back() - v[i]).norm();
      if (len < shortest) {
        shortest = len;
        best_a = a;
        best_b = b;
      }
    }
    detail::require(done || shortest < 1e300, "scene.section reflex vertex", i,
                    "no chord from it splits the section (a degenerate polygon?)");
    work.push_back(std::move(best_a));
    work.push_back(std::move(best_b));
  }
  return out;
}

/// The direction along which a set's traces and rock bridges alternate: the plane's dip line
/// (in the plane, normal to its strike); a horizontal plane's strike is taken along x, so its
/// traces alternate along y. For a plane containing the x axis it lies in the y-z plane.
inline Eigen::Vector3d trace_direction(const joint_set& s) {
  const Eigen::Vector3d n = s.normal();
  Eigen::Vector3d strike = Eigen::Vector3d::UnitZ().cross(n);
  strike = strike.norm() < 1e-9 ? Eigen::Vector3d::UnitX() : strike.normalized();
  return n.cross(strike).normalized();
}

/// Where each plane of one set is open joint: traces of `trace_length` along trace_direction()
/// alternating with rock bridges. Regular: period trace / fraction, plane i's pattern shifted by
/// i * stagger periods. Random: each plane its own stream (from the seed, the set and the plane
/// index) of bridges uniform in [0, 2 * mean bridge], from a random phase, so the fraction is met
/// on average. The coordinate t along the direction is measured from `anchor`.
class trace_layout {
public:
  trace_layout(const joint_set& set, const persistence_spec& p, std::size_t set_index,
               const Eigen::Vector3d& anchor, double t_min)
      : set_(set), p_(p), set_index_(set_index), dir_(trace_direction(set)),
        origin_(dir_.dot(anchor)), t_min_(t_min - dir_.dot(anchor)) {}

  bool persistent() const { return p_.persistent(); }
  const Eigen::Vector3d& direction() const { return dir_; }
  /// t of a point.
  double coordinate(const Eigen::Vector3d& x) const { return dir_.dot(x) - origin_; }
  /// The plane index of a point on one of the set's planes.
  long plane_of(const Eigen::Vector3d& x) const {
    return static_cast<long>(std::llround((set_.normal().dot(x) - set_.offset) / set_.spacing));
  }
  /// [t0, t1] of plane i cut into pieces: the breakpoints strictly inside and whether each of
  /// the (breakpoints + 1) pieces is open joint.
  void pieces(long plane, double t0, double t1, std::vector<double>& breaks,
              std::vector<char>& open) const {
    breaks.clear();
    open.clear();
    if (persistent()) {
      open.push_back(1);
      return;
    }
    const double period = p_.trace_length / p_.fraction;
    if (p_.layout == persistence_spec::regular) {
      const double phase = static_cast<double>(plane) * p_.stagger * period;
      // Trace k covers [phase + k period, phase + k period + trace).
      const double k0 = std::floor((t0 - phase) / period);
      double edge_t = phase + k0 * period;
      open.push_back((t0 - edge_t) < p_.trace_length ? 1 : 0);
      for (double k = k0;; k += 1) {
        const double start = phase + k * period, end = start + p_.trace_length;
        for (const double b : {start, end})
          if (b > t0 && b < t1) {
            breaks.push_back(b);
            open.push_back(b == start ? 1 : 0);
          }
        if (start >= t1) break;
      }
      return;
    }
    const auto& iv = random_intervals(plane, t1);
    // iv: sorted open intervals [s, e).
    bool inside = false;
    for (const auto& e : iv)
      if (e.first <= t0 && t0 < e.second) inside = true;
    open.push_back(inside ? 1 : 0);
    for (const auto& e : iv)
      for (int side = 0; side < 2; ++side) {
        const double b = side ? e.second : e.first;
        if (b > t0 && b < t1) {
          breaks.push_back(b);
          open.push_back(side ? 0 : 1);
        }
      }
  }

private:
  static std::uint64_t mix(std::uint64_t x) { // splitmix64
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  }
  const std::vector<std::pair<double, double>>& random_intervals(long plane, double t_end) const {
    auto& iv = cache_[plane];
    if (!iv.empty() && iv.back().first > t_end) return iv;
    iv.clear();
    std::uint64_t state =
        mix(p_.seed ^ mix(static_cast<std::uint64_t>(set_index_) * 0x100000001b3ull ^
                          static_cast<std::uint64_t>(plane)));
    auto uniform = [&state]() {
      state = mix(state);
      return static_cast<double>(state >> 11) * (1.0 / 9007199254740992.0);
    };
    const double trace = p_.trace_length;
    const double bridge = trace * (1 - p_.fraction) / p_.fraction;
    double t = t_min_ - uniform() * (trace + bridge) - trace;
    while (t <= t_end + trace) {
      iv.emplace_back(t, t + trace);
      t += trace + 2.0 * bridge * uniform();
    }
    return iv;
  }

  joint_set set_;
  persistence_spec p_;
  std::size_t set_index_;
  Eigen::Vector3d dir_;
  double origin_, t_min_;
  mutable std::map<long, std::vector<std::pair<double, double>>> cache_;
};

/// How the general cutter makes blocks.
struct cut_options {
  bool clip = true; ///< clip to the section (else whole cells of the bounding box kept by centroid)
  double min_fraction = 0.05; ///< drop pieces below this fraction of the median piece
  std::size_t max_blocks = 0; ///< refuse above this many blocks; 0 = what the memory allows
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero(); ///< where trace coordinates start
};

namespace detail {

/// Splits a tagged convex polygon by the line n . x = d into the parts below and above; the new
/// edge gets `tag` on both.
inline void split_polygon(const tagged_polygon& p, const geometry::vec2& n, double d, int tag,
                          double tol, tagged_polygon& lo, tagged_polygon& hi) {
  lo = {};
  hi = {};
  const std::size_t m = p.outline.size();
  std::vector<double> dist(m);
  for (std::size_t v = 0; v < m; ++v)
    dist[v] = n.dot(p.outline[v]) - d;
  for (int side = 0; side < 2; ++side) {
    tagged_polygon& out = side ? hi : lo;
    const double sg = side ? -1.0 : 1.0; // keep sg * dist <= 0
    for (std::size_t v = 0; v < m; ++v) {
      const double dp = sg * dist[v], dr = sg * dist[(v + 1) % m];
      const auto& a = p.outline[v];
      const auto& b = p.outline[(v + 1) % m];
      if (dp <= tol) {
        out.outline.push_back(a);
        // From a vertex on the line toward an outside vertex the edge runs on the cut.
        out.tags.push_back(dp >= -tol && dr > tol ? tag : p.tags[v]);
      }
      if ((dp < -tol && dr > tol) || (dp > tol && dr < -tol)) {
        out.outline.push_back(a + (b - a) * (dp / (dp - dr)));
        out.tags.push_back(dp < 0 ? tag : p.tags[v]);
      }
    }
    if (out.outline.size() < 3) out = {};
  }
}

/// Index range [first, last] of the planes of `s` strictly inside (margin `tol`) the values
/// n . x of the points.
template <class Points>
std::array<long, 2> planes_inside(const joint_set& s, const Points& pts, double tol) {
  const auto [lo, hi] = plane_distance_range(s, pts);
  return {static_cast<long>(std::floor((lo + tol) / s.spacing)) + 1,
          static_cast<long>(std::ceil((hi - tol) / s.spacing)) - 1};
}

inline std::vector<Eigen::Vector3d> as_points(const geometry::polygon& p) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : p)
    out.emplace_back(0.0, v.x(), v.y());
  return out;
}
inline std::vector<Eigen::Vector3d> as_points(const geometry::polyhedron& ph) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& f : ph.faces)
    for (const auto& v : f.loop)
      out.push_back(v);
  return out;
}

/// Bounding-box section (for keep-by-centroid cutting).
inline geometry::polygon bounding_rectangle(const geometry::polygon& p) {
  geometry::vec2 lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto& v : p) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return rectangle(lo.x(), lo.y(), hi.x(), hi.y());
}

/// Rough block count of the arrangement of the sets' planes over the domain: the vertices inside
/// (triples of sets in 3D, pairs in the section), the lines of pairs crossing it (3D) and the
/// planes crossing it, with Cauchy's mean projections (a convex body's mean projected area is a
/// quarter of its surface, a convex polygon's mean width its perimeter over pi), plus the
/// convex pieces. A box of n_1 x n_2 x n_3 cells gets about n_1 n_2 n_3 + 1.5 (n_1 n_2 + ...).
inline double estimated_pieces(const std::vector<joint_set>& sets,
                               const std::vector<std::size_t>& cutting, const prism_domain& d,
                               bool three_d, std::size_t convex) {
  double perimeter = 0;
  for (std::size_t i = 0; i < d.section.size(); ++i)
    perimeter += (d.section[(i + 1) % d.section.size()] - d.section[i]).norm();
  const double area = d.area();
  const double surface = 2 * area + perimeter * d.length_x;
  const double width = three_d ? std::sqrt(surface / 3.14159265358979323846) // a sphere's
                               : perimeter / 3.14159265358979323846;
  double n = static_cast<double>(convex) + 8;
  for (std::size_t a = 0; a < cutting.size(); ++a) {
    const joint_set& A = sets[cutting[a]];
    n += width / A.spacing;
    for (std::size_t b = a + 1; b < cutting.size(); ++b) {
      const joint_set& B = sets[cutting[b]];
      const double s2 = A.normal().cross(B.normal()).norm() / (A.spacing * B.spacing);
      n += (three_d ? surface / 4 : area) * s2;
      if (three_d)
        for (std::size_t c = b + 1; c < cutting.size(); ++c) {
          const joint_set& C = sets[cutting[c]];
          Eigen::Matrix3d m;
          m.row(0) = A.normal().transpose();
          m.row(1) = B.normal().transpose();
          m.row(2) = C.normal().transpose();
          n += area * d.length_x * std::abs(m.determinant()) / (A.spacing * B.spacing * C.spacing);
        }
    }
  }
  return 1.1 * n;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

/// Splits a convex planar loop by the plane u . x = t into the parts below and above.
inline void split_loop(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& u, double t,
                       double tol, std::vector<Eigen::Vector3d>& lo,
                       std::vector<Eigen::Vector3d>& hi) {
  lo.clear();
  hi.clear();
  const std::size_t m = loop.size();
  for (std::size_t i = 0; i < m; ++i) {
    const auto& a = loop[i];
    const auto& b = loop[(i + 1) % m];
    const double da = u.dot(a) - t, db = u.dot(b) - t;
    if (da <= tol) lo.push_back(a);
    if (da >= -tol) hi.push_back(a);
    if ((da < -tol && db > tol) || (da > tol && db < -tol)) {
      const Eigen::Vector3d x = a + (b - a) * (da / (da - db));
      lo.push_back(x);
      hi.push_back(x);
    }
  }
  if (lo.size() < 3) lo.clear();
  if (hi.size() < 3) hi.clear();
}

} // namespace detail

/// Joint sets, their persistence (one per set) and the face tag of intact rock: what the
/// general cutter needs besides the domain.
struct cut_sets {
  std::vector<joint_set> sets;
  std::vector<persistence_spec> persistence;
  int intact_tag = 0; ///< tag of rock bridges and construction cuts (the sets' count)
};

namespace detail {

/// Drops the pieces of a trace split thinner than `tol` (a break at an end), so that no face
/// or edge of zero width is made.
inline void drop_thin_pieces(std::vector<double>& breaks, std::vector<char>& open, double t0,
                             double t1, double tol) {
  std::vector<std::size_t> kept;
  for (std::size_t j = 0; j < open.size(); ++j) {
    const double lo = j == 0 ? t0 : breaks[j - 1], hi = j == breaks.size() ? t1 : breaks[j];
    if (hi - lo > tol) kept.push_back(j);
  }
  std::vector<double> b;
  std::vector<char> o{open[kept.empty() ? 0 : kept[0]]};
  for (std::size_t q = 1; q < kept.size(); ++q)
    if (open[kept[q]] != o.back()) {
      b.push_back(breaks[kept[q] - 1]); // a thin piece before it joins the previous one
      o.push_back(open[kept[q]]);
    }
  breaks = std::move(b);
  open = std::move(o);
}

inline void check_cut_sets(const cut_sets& cs) {
  detail::validate_sets(cs.sets);
  detail::require(cs.persistence.size() == cs.sets.size(), "cut_sets.persistence count",
                  cs.persistence.size(), "must be one per joint set");
}

inline std::vector<trace_layout> layouts_of(const cut_sets& cs, const prism_domain& domain,
                                            const Eigen::Vector3d& anchor) {
  const auto corners = domain_corners(domain);
  std::vector<trace_layout> out;
  for (std::size_t k = 0; k < cs.sets.size(); ++k) {
    const Eigen::Vector3d u = trace_direction(cs.sets[k]);
    double t_min = 1e300;
    for (const auto& c : corners)
      t_min = std::min(t_min, u.dot(c));
    out.emplace_back(cs.sets[k], cs.persistence[k], k, anchor, t_min);
  }
  return out;
}

/// The set whose plane a face with outward normal `n` through `x` lies on, or -1: a construction
/// cut that happens to run along a joint plane is that joint.
inline int set_on_plane(const cut_sets& cs, const std::vector<std::size_t>& cutting,
                        const Eigen::Vector3d& n, const Eigen::Vector3d& x, double tol) {
  for (const std::size_t k : cutting) {
    const joint_set& s = cs.sets[k];
    if (std::abs(s.normal().dot(n)) < 1 - 1e-9) continue;
    const double d = (s.normal().dot(x) - s.offset) / s.spacing;
    if (std::abs(d - std::round(d)) * s.spacing <= tol) return static_cast<int>(k);
  }
  return -1;
}

} // namespace detail

/// Cuts the section of `domain` (any simple counter-clockwise polygon) into plane-strain
/// blocks: sets normal to x do not cut it and are skipped; the others must contain the x axis.
inline rock_mass<plane_strain> cut_plane_strain(const cut_sets& cs, const prism_domain& domain,
                                                const cut_options& opt = {}) {
  domain.validate();
  detail::check_cut_sets(cs);
  std::vector<std::size_t> cutting;
  for (std::size_t k = 0; k < cs.sets.size(); ++k) {
    const double nx = cs.sets[k].normal().x();
    if (std::abs(std::abs(nx) - 1.0) < 1e-9) continue;
    detail::require(std::abs(nx) < 1e-9, ("joint set " + std::to_string(k) + " normal x").c_str(),
                    nx,
                    "plane strain needs sets that strike along x or are normal to x; this scene "
                    "is not uniform along x: use the 3D model");
    cutting.push_back(k);
  }
  const auto convex = opt.clip
                          ? convex_pieces(domain.section, cs.intact_tag)
                          : std::vector<tagged_polygon>{
                                {detail::bounding_rectangle(domain.section), {-1, -1, -1, -1}}};
  detail::check_block_budget(
      detail::estimated_pieces(cs.sets, cutting, domain, false, convex.size()), opt.max_blocks,
      detail::bytes_per_block<plane_strain>());
  double extent = 0;
  for (const auto& v : domain.section)
    extent = std::max(extent, v.cwiseAbs().maxCoeff());
  const double tol = 1e-9 * std::max(extent, 1.0);

  std::vector<tagged_polygon> cells;
  std::vector<long> piece_of;
  for (std::size_t q = 0; q < convex.size(); ++q) {
    std::vector<tagged_polygon> cur{convex[q]};
    for (const std::size_t k : cutting) {
      const joint_set& s = cs.sets[k];
      const Eigen::Vector3d n3 = s.normal();
      const geometry::vec2 n(n3.y(), n3.z());
      std::vector<tagged_polygon> next;
      for (auto& c : cur) {
        const auto range = detail::planes_inside(s, detail::as_points(c.outline), 10 * tol);
        tagged_polygon rest = std::move(c), lo, hi;
        for (long i = range[0]; i <= range[1] && !rest.outline.empty(); ++i) {
          detail::split_polygon(rest, n, s.offset + static_cast<double>(i) * s.spacing,
                                static_cast<int>(k), tol, lo, hi);
          if (!lo.outline.empty()) next.push_back(std::move(lo));
          rest = std::move(hi);
        }
        if (!rest.outline.empty()) next.push_back(std::move(rest));
      }
      cur = std::move(next);
    }
    for (auto& c : cur) {
      if (!opt.clip && !geometry::contains(domain.section, geometry::moments(c.outline).centroid))
        continue;
      cells.push_back(std::move(c));
      piece_of.push_back(static_cast<long>(q));
    }
  }
  std::vector<double> areas;
  for (const auto& c : cells)
    areas.push_back(geometry::moments(c.outline).area);
  const double keep = opt.min_fraction * detail::median(areas);
  const auto layouts = detail::layouts_of(cs, domain, opt.anchor);

  rock_mass<plane_strain> out;
  out.sets = cs.sets;
  std::vector<double> breaks;
  std::vector<char> open;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (areas[c] < keep || areas[c] <= 0) {
      if (areas[c] > 0) out.dropped.push_back({cells[c].outline, cells[c].tags});
      continue;
    }
    const auto& p = cells[c];
    block_shape<plane_strain> b;
    for (std::size_t e = 0; e < p.outline.size(); ++e) {
      const geometry::vec2 a = p.outline[e], z = p.outline[(e + 1) % p.outline.size()];
      const Eigen::Vector3d a3(0.0, a.x(), a.y()), z3(0.0, z.x(), z.y());
      int tag = p.tags[e];
      if (tag == cs.intact_tag) {
        const geometry::vec2 d = (z - a).normalized();
        const int on = detail::set_on_plane(cs, cutting, {0.0, d.y(), -d.x()}, a3, 100 * tol);
        if (on >= 0) tag = on;
      }
      b.outline.push_back(a);
      if (tag < 0 || tag == cs.intact_tag || layouts[static_cast<std::size_t>(tag)].persistent()) {
        b.edge_tag.push_back(tag);
        continue;
      }
      const auto& lay = layouts[static_cast<std::size_t>(tag)];
      const double ta = lay.coordinate(a3), tz = lay.coordinate(z3);
      const long plane = lay.plane_of(0.5 * (a3 + z3));
      const bool forward = ta <= tz;
      lay.pieces(plane, std::min(ta, tz), std::max(ta, tz), breaks, open);
      detail::drop_thin_pieces(breaks, open, std::min(ta, tz), std::max(ta, tz), 10 * tol);
      const std::size_t np = open.size();
      for (std::size_t j = 0; j < np; ++j) {
        const std::size_t jj = forward ? j : np - 1 - j; // pieces in the edge's direction
        if (j > 0) {
          const double t = breaks[forward ? j - 1 : np - 1 - j];
          b.outline.push_back(a + (z - a) * ((t - ta) / (tz - ta)));
        }
        b.edge_tag.push_back(open[jj] ? tag : cs.intact_tag);
      }
    }
    out.blocks.push_back(std::move(b));
    out.cells.push_back({piece_of[c], 0, 0});
  }
  return out;
}

namespace detail {

/// A convex section piece extruded over [0, length]: side faces carry the edges' tags, the end
/// faces -1.
inline geometry::polyhedron prism(const tagged_polygon& p, double length) {
  geometry::polyhedron ph;
  auto add = [&ph](std::vector<Eigen::Vector3d> loop, const Eigen::Vector3d& normal, int tag) {
    // Newell's area vector: robust where a convex piece has collinear vertices.
    Eigen::Vector3d area2 = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < loop.size(); ++i)
      area2 += loop[i].cross(loop[(i + 1) % loop.size()]);
    if (area2.dot(normal) < 0) std::reverse(loop.begin(), loop.end());
    geometry::face f;
    f.normal = normal.normalized();
    f.offset = f.normal.dot(loop[0]);
    f.loop = std::move(loop);
    f.tag = tag;
    ph.faces.push_back(std::move(f));
  };
  const auto& s = p.outline;
  const std::size_t n = s.size();
  std::vector<Eigen::Vector3d> lo, hi;
  for (const auto& v : s) {
    lo.emplace_back(0.0, v.x(), v.y());
    hi.emplace_back(length, v.x(), v.y());
  }
  add(lo, -Eigen::Vector3d::UnitX(), -1);
  add(hi, Eigen::Vector3d::UnitX(), -1);
  for (std::size_t e = 0; e < n; ++e) {
    const auto& a = s[e];
    const auto& b = s[(e + 1) % n];
    const geometry::vec2 out2 = geometry::vec2(b.y() - a.y(), a.x() - b.x()).normalized();
    add({lo[e], lo[(e + 1) % n], hi[(e + 1) % n], hi[e]}, {0.0, out2.x(), out2.y()}, p.tags[e]);
  }
  return ph;
}

} // namespace detail

/// Cuts the prism `domain` into 3D blocks by every plane of every set (any orientation).
inline rock_mass<space_3d> cut_3d(const cut_sets& cs, const prism_domain& domain,
                                  const cut_options& opt = {}) {
  domain.validate();
  detail::check_cut_sets(cs);
  std::vector<std::size_t> cutting(cs.sets.size());
  for (std::size_t k = 0; k < cutting.size(); ++k)
    cutting[k] = k;
  const auto convex = opt.clip
                          ? convex_pieces(domain.section, cs.intact_tag)
                          : std::vector<tagged_polygon>{
                                {detail::bounding_rectangle(domain.section), {-1, -1, -1, -1}}};
  detail::check_block_budget(
      detail::estimated_pieces(cs.sets, cutting, domain, true, convex.size()), opt.max_blocks,
      detail::bytes_per_block<space_3d>());
  double extent = domain.length_x;
  for (const auto& v : domain.section)
    extent = std::max(extent, v.cwiseAbs().maxCoeff());
  const double tol = 1e-9 * std::max(extent, 1.0);

  std::vector<geometry::polyhedron> cells;
  std::vector<long> piece_of;
  for (std::size_t q = 0; q < convex.size(); ++q) {
    std::vector<geometry::polyhedron> cur{detail::prism(convex[q], domain.length_x)};
    for (const std::size_t k : cutting) {
      const joint_set& s = cs.sets[k];
      const Eigen::Vector3d n = s.normal();
      std::vector<geometry::polyhedron> next;
      for (auto& c : cur) {
        const auto range = detail::planes_inside(s, detail::as_points(c), 10 * tol);
        geometry::polyhedron rest = std::move(c);
        for (long i = range[0]; i <= range[1] && !rest.faces.empty(); ++i) {
          const double d = s.offset + static_cast<double>(i) * s.spacing;
          auto lo = geometry::clip(rest, n, d, static_cast<int>(k), tol);
          auto hi = geometry::clip(rest, -n, -d, static_cast<int>(k), tol);
          if (!lo.faces.empty()) next.push_back(std::move(lo));
          rest = std::move(hi);
        }
        if (!rest.faces.empty()) next.push_back(std::move(rest));
      }
      cur = std::move(next);
    }
    for (auto& c : cur) {
      if (!opt.clip) {
        const Eigen::Vector3d g = geometry::moments(c).centroid;
        if (g.x() < 0 || g.x() > domain.length_x ||
            !geometry::contains(domain.section, {g.y(), g.z()}))
          continue;
      }
      cells.push_back(std::move(c));
      piece_of.push_back(static_cast<long>(q));
    }
  }
  std::vector<double> volumes;
  for (const auto& c : cells)
    volumes.push_back(geometry::moments(c).volume);
  const double keep = opt.min_fraction * detail::median(volumes);
  const auto layouts = detail::layouts_of(cs, domain, opt.anchor);

  rock_mass<space_3d> out;
  out.sets = cs.sets;
  std::vector<double> breaks;
  std::vector<char> open;
  std::vector<Eigen::Vector3d> lo, hi;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    if (volumes[c] < keep || volumes[c] <= 0) {
      if (volumes[c] > 0) out.dropped.push_back({cells[c]});
      continue;
    }
    block_shape<space_3d> b;
    for (auto& f : cells[c].faces) {
      if (f.tag == cs.intact_tag) {
        const int on = detail::set_on_plane(cs, cutting, f.normal, f.loop[0], 100 * tol);
        if (on >= 0) f.tag = on;
      }
      if (f.tag < 0 || f.tag == cs.intact_tag ||
          layouts[static_cast<std::size_t>(f.tag)].persistent()) {
        b.body.faces.push_back(std::move(f));
        continue;
      }
      const auto& lay = layouts[static_cast<std::size_t>(f.tag)];
      Eigen::Vector3d mid = Eigen::Vector3d::Zero();
      double t0 = 1e300, t1 = -1e300;
      for (const auto& v : f.loop) {
        mid += v;
        t0 = std::min(t0, lay.coordinate(v));
        t1 = std::max(t1, lay.coordinate(v));
      }
      const long plane = lay.plane_of(mid / static_cast<double>(f.loop.size()));
      lay.pieces(plane, t0, t1, breaks, open);
      detail::drop_thin_pieces(breaks, open, t0, t1, 10 * tol);
      // Peel the face from low t to high t at each break.
      const Eigen::Vector3d u = lay.direction();
      const double shift = u.dot(f.loop[0]) - lay.coordinate(f.loop[0]);
      std::vector<Eigen::Vector3d> rest = f.loop;
      for (std::size_t j = 0; j <= breaks.size(); ++j) {
        geometry::face g;
        g.normal = f.normal;
        g.offset = f.offset;
        g.tag = open[j] ? f.tag : cs.intact_tag;
        if (j < breaks.size()) {
          detail::split_loop(rest, u, breaks[j] + shift, tol, lo, hi);
          g.loop = lo;
          rest = hi;
        } else {
          g.loop = rest;
        }
        if (g.loop.size() >= 3) b.body.faces.push_back(std::move(g));
      }
    }
    out.blocks.push_back(std::move(b));
    out.cells.push_back({piece_of[c], 0, 0});
  }
  return out;
}

} // namespace fdem
