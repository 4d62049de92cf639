// Random jointed-rock scenes for the property-based tests (test_fuzz_geometry.cpp): a seeded,
// platform-independent generator of domains and joint sets, and the invariants every generated
// model must satisfy. A case is named by its seed alone, so a failure replays exactly with
// FDEM_FUZZ_SEED=<seed>.
#pragma once

#include <fdem/fdem.hpp>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace fuzz {

constexpr double pi = 3.14159265358979323846;

/// splitmix64: the same stream on every platform (std::uniform_real_distribution is not).
struct rng {
  std::uint64_t state;
  explicit rng(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform(double lo = 0.0, double hi = 1.0) {
    return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53;
  }
  /// Log-uniform in [lo, hi].
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int integer(int lo, int hi) { // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return uniform() < p; }
};

/// Environment integer `name`, or `fallback` when unset.
inline long env_long(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

/// The seeds to run: FDEM_FUZZ_SEED=S alone replays case S; otherwise FDEM_FUZZ_CASES (or
/// `cases`) consecutive seeds from `first`.
inline std::vector<std::uint64_t> seeds(std::uint64_t first, long cases) {
  if (const char* s = std::getenv("FDEM_FUZZ_SEED"); s && *s)
    return {static_cast<std::uint64_t>(std::strtoull(s, nullptr, 10))};
  const long n = env_long("FDEM_FUZZ_CASES", cases);
  std::vector<std::uint64_t> out;
  for (long k = 0; k < n; ++k)
    out.push_back(first + static_cast<std::uint64_t>(k));
  return out;
}

/// One random scene: a prismatic domain, its joint sets and how cells become blocks.
struct scene {
  std::uint64_t seed = 0;
  bool three_d = false;
  fdem::prism_domain domain;
  std::vector<fdem::joint_set> sets;
  fdem::generation_options options;
  std::string notes; ///< what the generator chose (near-parallel pairs, planes through vertices)

  std::string describe() const {
    std::ostringstream os;
    os.precision(17);
    os << (three_d ? "3D" : "plane strain") << (options.clip ? ", clipped" : ", whole cells")
       << " (min_fraction " << options.min_fraction << "), length_x " << domain.length_x
       << ", section";
    for (const auto& v : domain.section)
      os << " (" << v.x() << ", " << v.y() << ")";
    for (const auto& s : sets)
      os << "; set dip " << s.dip * 180 / pi << " dd " << s.dip_direction * 180 / pi << " spacing "
         << s.spacing << " offset " << s.offset;
    os << "; " << notes;
    return os.str();
  }
};

/// The section of the domain: a rectangle, a random convex polygon, the paper's slope section,
/// or (whole cells only, which need no convexity) a star-shaped non-convex polygon.
inline fdem::geometry::polygon random_section(rng& r, double size, bool convex,
                                              std::string& notes) {
  using fdem::geometry::vec2;
  const int kind = r.integer(0, convex ? 2 : 3);
  if (kind == 0) {
    notes += "rectangle; ";
    return fdem::rectangle(0.0, 0.0, size, size * r.uniform(0.3, 1.0));
  }
  if (kind == 2) {
    notes += "slope section; ";
    fdem::slope_geometry g;
    g.alpha = fdem::deg(r.uniform(30, 75));
    g.width = size;
    g.slope_run = size * r.uniform(0.3, 1.0);
    g.base = r.chance(0.3) ? 0.0 : size * r.uniform(0.05, 0.3);
    if (g.height() > 2 * size) g.slope_run = 2 * size / std::tan(g.alpha);
    return g.section();
  }
  const int n = r.integer(3, 8);
  std::vector<double> angle;
  for (int k = 0; k < n; ++k)
    angle.push_back(r.uniform(0, 2 * pi));
  std::sort(angle.begin(), angle.end());
  const double aspect = r.uniform(0.3, 1.0);
  fdem::geometry::polygon p;
  for (int k = 0; k < n; ++k) {
    const double radius = kind == 1 ? 0.5 * size : 0.5 * size * r.uniform(0.3, 1.0);
    p.emplace_back(0.5 * size + radius * std::cos(angle[static_cast<std::size_t>(k)]),
                   0.5 * size * aspect +
                       radius * aspect * std::sin(angle[static_cast<std::size_t>(k)]));
  }
  if (fdem::geometry::signed_area(p) <= 1e-3 * size * size ||
      (kind == 1 && !fdem::geometry::is_convex_ccw(p)))
    return fdem::rectangle(0.0, 0.0, size, size * aspect); // degenerate draw: fall back
  notes += kind == 1 ? "convex polygon; " : "star polygon; ";
  return p;
}

/// A unit normal in the upper half-space (z >= 0) as a joint set's dip and dip direction.
inline void set_normal(fdem::joint_set& s, const Eigen::Vector3d& n_in) {
  Eigen::Vector3d n = n_in.normalized();
  if (n.z() < 0) n = -n;
  s.dip = std::acos(std::min(1.0, n.z()));
  s.dip_direction = std::atan2(n.y(), n.x());
}

/// A random direction in the upper half-space, often an axis or a plane's axis (planes along
/// the domain's faces), sometimes vertical.
inline Eigen::Vector3d random_direction(rng& r, bool in_yz) {
  if (r.chance(0.15)) {
    const double y = r.chance(0.5) ? 1.0 : 0.0; // a vertical or horizontal plane
    return in_yz ? Eigen::Vector3d(0, y, 1 - y) : Eigen::Vector3d::Unit(r.integer(0, 2));
  }
  if (in_yz) {
    const double a = r.uniform(-pi / 2, pi / 2);
    return {0.0, std::sin(a), std::cos(a)};
  }
  const double z = r.uniform(0, 1), phi = r.uniform(0, 2 * pi), s = std::sqrt(1 - z * z);
  return {s * std::cos(phi), s * std::sin(phi), z};
}

/// `n` turned by `angle` about an axis normal to it (in the y-z plane for a plane-strain set).
inline Eigen::Vector3d turned(const Eigen::Vector3d& n, double angle, rng& r, bool in_yz) {
  Eigen::Vector3d axis = in_yz
                             ? Eigen::Vector3d::UnitX()
                             : n.cross(random_direction(r, false) + Eigen::Vector3d(0.3, 0.2, 0.1));
  if (axis.norm() < 1e-6) axis = n.unitOrthogonal();
  return Eigen::AngleAxisd(angle, axis.normalized()) * n;
}

/// A random scene from `seed`: 2 in-plane sets (plus up to 2 normal to x, which plane strain
/// ignores) or 3 sets in 3D; near-parallel pairs down to 0.5 deg; spacings 1/50..1 of the
/// domain (capped so the model has at most `max_blocks` cells); planes through domain vertices.
inline scene random_scene(std::uint64_t seed, double max_blocks_2d = 400,
                          double max_blocks_3d = 150) {
  rng r(seed);
  scene sc;
  sc.seed = seed;
  sc.three_d = r.chance(0.4);
  sc.options.clip = r.chance(0.6);
  sc.options.min_fraction = r.chance(0.5) ? 0.0 : r.uniform(0.0, 0.2);
  const double size = r.log_uniform(0.1, 100.0); // any scale: every tolerance must be relative
  sc.domain.section = random_section(r, size, sc.options.clip, sc.notes);
  if (r.chance(0.3)) { // far from the origin, as mapped coordinates are
    const fdem::geometry::vec2 shift(r.uniform(-1, 1), r.uniform(-1, 1));
    const double far = size * r.log_uniform(1.0, 1e4);
    for (auto& v : sc.domain.section)
      v += far * shift;
    sc.notes += "shifted by " + std::to_string(far) + " m; ";
  }
  sc.domain.length_x = sc.three_d ? size * r.uniform(0.2, 1.0) : 1.0;
  const bool in_yz = !sc.three_d;
  const int cutting = sc.three_d ? 3 : 2;
  std::vector<Eigen::Vector3d> normals;
  for (int k = 0; k < cutting; ++k) {
    Eigen::Vector3d n = random_direction(r, in_yz);
    if (k > 0 && r.chance(0.35)) { // a near-parallel pair, down to 0.5 deg
      const double angle = fdem::deg(r.log_uniform(0.5, 5.0));
      n = turned(normals[static_cast<std::size_t>(r.integer(0, k - 1))], angle, r, in_yz);
      sc.notes += "near-parallel pair at " + std::to_string(angle * 180 / pi) + " deg; ";
    }
    normals.push_back(n);
  }
  // Linear independence: the generator refuses |det| <= 1e-6; redraw until clearly independent
  // (a near-parallel pair at 0.5 deg has |det| ~ 9e-3 and is kept).
  auto det = [&]() {
    if (in_yz) return std::abs(normals[0].y() * normals[1].z() - normals[0].z() * normals[1].y());
    Eigen::Matrix3d m;
    for (int k = 0; k < 3; ++k)
      m.row(k) = normals[static_cast<std::size_t>(k)].normalized().transpose();
    return std::abs(m.determinant());
  };
  for (int tries = 0; det() < 5e-3 && tries < 100; ++tries)
    normals[static_cast<std::size_t>(1 + tries % (cutting - 1))] = random_direction(r, in_yz);
  // Spacings log-uniform in [size/50, size], then the coarsest sets widened until the cell count
  // fits the budget (the finest set keeps its spacing).
  std::vector<double> spacing;
  for (int k = 0; k < cutting; ++k)
    spacing.push_back(size * r.log_uniform(1.0 / 50, 1.0));
  const double measure = sc.domain.area() * sc.domain.length_x;
  const double budget = sc.three_d ? max_blocks_3d : max_blocks_2d;
  for (int pass = 0; pass < 60; ++pass) {
    double cell = det() == 0 ? 1 : 1.0 / det();
    for (double s : spacing)
      cell *= s;
    if (measure / cell <= budget) break;
    auto finest = std::min_element(spacing.begin(), spacing.end());
    for (auto it = spacing.begin(); it != spacing.end(); ++it)
      if (it != finest || pass > 30) *it = std::min(*it * 1.25, 4 * size);
  }
  for (int pass = 0; pass < 40; ++pass) { // too coarse for a few cells: refine every set
    double cell = 1.0 / det();
    for (double s : spacing)
      cell *= s;
    if (measure / cell >= 6 || measure / cell * 1.25 > budget) break;
    for (double& s : spacing)
      s *= 0.8;
  }
  const auto corners = fdem::detail::domain_corners(sc.domain);
  for (int k = 0; k < cutting; ++k) {
    fdem::joint_set s;
    set_normal(s, normals[static_cast<std::size_t>(k)]);
    s.spacing = spacing[static_cast<std::size_t>(k)];
    s.name = "set " + std::to_string(k);
    if (r.chance(0.35)) { // a plane through a vertex of the domain
      s.offset = s.normal().dot(
          corners[static_cast<std::size_t>(r.integer(0, static_cast<int>(corners.size()) - 1))]);
      sc.notes += s.name + " through a domain vertex; ";
    } else {
      s.offset = r.uniform(0, s.spacing);
    }
    sc.sets.push_back(s);
  }
  if (!sc.three_d) // sets normal to x do not cut the section: plane strain must ignore them
    for (int k = r.integer(0, 2); k > 0; --k) {
      fdem::joint_set s;
      s.dip = pi / 2;
      s.dip_direction = r.chance(0.5) ? 0.0 : pi;
      s.spacing = size * r.uniform(0.1, 1.0);
      s.name = "x-normal set";
      sc.sets.insert(sc.sets.begin() + r.integer(0, static_cast<int>(sc.sets.size())), s);
    }
  return sc;
}

/// Replaces the section of both descriptions by its bounding box.
inline void geometry_fallback(scene& sc, fdem::scene& general) {
  fdem::geometry::vec2 lo = sc.domain.section[0], hi = lo;
  for (const auto& v : sc.domain.section) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  sc.domain.section = fdem::rectangle(lo.x(), lo.y(), hi.x(), hi.y());
  general.section = sc.domain.section;
  sc.notes += "(section not simple: its bounding box); ";
}

/// A random general scene (the cutter of fdem/rockmass/cut.hpp, through build.hpp): 1-6 sets
/// (in-plane ones for plane strain), non-convex sections, non-persistent sets with regular or
/// random traces, near-parallel pairs; spacings capped so the model has at most `max_blocks`.
/// `sc.sets` holds the sets as joint sets (for the tag checks), `general` the scene itself.
inline scene random_general_scene(std::uint64_t seed, fdem::scene& general,
                                  double max_blocks_2d = 400, double max_blocks_3d = 120) {
  rng r(seed ^ 0x5eed5eed5eedull);
  scene sc;
  sc.seed = seed;
  sc.three_d = r.chance(0.4);
  sc.options.clip = r.chance(0.7);
  sc.options.min_fraction = r.chance(0.5) ? 0.0 : r.uniform(0.0, 0.2);
  const double size = r.log_uniform(0.5, 100.0);
  sc.domain.section = random_section(r, size, !sc.options.clip ? false : r.chance(0.3), sc.notes);
  sc.domain.length_x = sc.three_d ? size * r.uniform(0.2, 1.0) : 1.0;
  const bool in_yz = !sc.three_d;
  const int count = r.integer(1, sc.three_d ? 4 : 4);
  const double measure = sc.domain.area() * sc.domain.length_x;
  const double budget = sc.three_d ? max_blocks_3d : max_blocks_2d;
  const auto corners = fdem::detail::domain_corners(sc.domain);
  general = fdem::scene{};
  general.name = "fuzz";
  general.section = sc.domain.section;
  general.length_x = sc.domain.length_x;
  general.clip = sc.options.clip;
  general.min_fraction = sc.options.min_fraction;
  general.dimension =
      sc.three_d ? fdem::dimension_choice::three_d : fdem::dimension_choice::plane_strain;
  std::vector<Eigen::Vector3d> normals;
  for (int k = 0; k < count; ++k) {
    Eigen::Vector3d n = random_direction(r, in_yz);
    if (k > 0 && r.chance(0.3)) {
      const double angle = fdem::deg(r.log_uniform(0.5, 5.0));
      n = turned(normals[static_cast<std::size_t>(r.integer(0, k - 1))], angle, r, in_yz);
      sc.notes += "near-parallel pair at " + std::to_string(angle * 180 / pi) + " deg; ";
    }
    normals.push_back(n);
  }
  // Each set's spacing keeps the planes it alone puts in the domain, times the others', near the
  // budget: spacing >= size * count / budget^(1/dim) roughly.
  const double floor_spacing = size * std::pow(static_cast<double>(count), 0.5) /
                               std::pow(budget, sc.three_d ? 1.0 / 3 : 0.5);
  for (int k = 0; k < count; ++k) {
    fdem::scene_joint_set j;
    fdem::joint_set tmp;
    set_normal(tmp, normals[static_cast<std::size_t>(k)]);
    j.name = "set " + std::to_string(k);
    j.dip = tmp.dip;
    j.dip_direction = tmp.dip_direction;
    j.spacing = std::max(size * r.log_uniform(1.0 / 50, 1.0), floor_spacing * r.uniform(1.0, 2.0));
    if (r.chance(0.35)) {
      j.offset = tmp.normal().dot(
          corners[static_cast<std::size_t>(r.integer(0, static_cast<int>(corners.size()) - 1))]);
      sc.notes += j.name + " through a domain vertex; ";
    } else {
      j.offset = r.uniform(0, j.spacing);
    }
    if (r.chance(0.4)) {
      j.persistence.fraction = r.uniform(0.3, 0.95);
      j.persistence.trace_length = size * r.log_uniform(0.05, 0.5);
      j.persistence.layout =
          r.chance(0.5) ? fdem::persistence_spec::regular : fdem::persistence_spec::random;
      j.persistence.seed = r.next();
      sc.notes += j.name + " persistence " + std::to_string(j.persistence.fraction) + "; ";
    }
    general.sets.push_back(j);
    tmp.spacing = j.spacing;
    tmp.offset = j.offset;
    tmp.name = j.name;
    sc.sets.push_back(tmp);
  }
  (void)measure;
  try { // a draw the scene refuses (a section that is not simple) falls back to its bounding box
    fdem::validate(general);
  } catch (const fdem::invalid_parameter&) {
    geometry_fallback(sc, general);
  }
  sc.notes += "general cutter; ";
  return sc;
}

} // namespace fuzz
