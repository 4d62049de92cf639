// The `[uncertainty]` table of a scene file: what a Monte Carlo of critical depths varies
// (fdem/stochastic/uncertainty.hpp) and how many realisations it runs. Units are in the key
// names, as everywhere in a scene file (docs/SCENES.md lists the keys); an input whose table is
// absent keeps the scene's own value (a fixed distribution). Needs toml++ (toml_reader.hpp).
#pragma once

#include "fdem/io/scene_file.hpp"
#include "fdem/io/toml_reader.hpp"
#include "fdem/stochastic/uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace fdem::io {

/// A parsed `[uncertainty]` table.
struct uncertainty_document {
  stochastic::uncertainty u;
  std::size_t realisations = 200;
  /// 1-based set whose dip is Eq. 9's theta for the LEM column (0 = no LEM column).
  int lem_set = 1;
  double fragility_step = 0.5; ///< [m] depth step of the fragility curve's table
};

namespace detail {

/// One uncertain input's sub-table: `distribution` and mean / stdev (or cov) / lo / hi in the
/// input's unit (`suffix` "_mpa" with `factor` 1e6, or "_deg"); absent = fixed at `fallback_si`.
/// Normals are truncated to mean -+ 3 stdev unless lo / hi are given, and never outside
/// [`floor_si`, `ceiling_si`) (the physical range: >= 0, and < 90 deg for a friction angle).
inline stochastic::distribution read_input(toml_table_reader& parent, const char* key,
                                           double fallback_si, const char* suffix, double factor,
                                           double floor_si, double ceiling_si) {
  using kind = stochastic::distribution_kind;
  auto t = parent.table(key);
  if (!t) return stochastic::distribution::fixed(fallback_si);
  toml_table_reader& r = *t;
  const char* unit = suffix[1] == 'm' ? "MPa" : "deg";
  const std::string s = suffix;
  const std::string mean_key = "mean" + s, sd_key = "stdev" + s, lo_key = "lo" + s,
                    hi_key = "hi" + s;
  const value_range physical{floor_si / factor, ceiling_si / factor, false, true};
  const auto k =
      static_cast<kind>(r.choice("distribution", 0, {"fixed", "normal", "lognormal", "uniform"}));
  stochastic::distribution d;
  d.kind = k;
  d.mean = r.number(mean_key, fallback_si / factor, physical, unit) * factor;
  if (k == kind::fixed) {
    for (const auto& other : {sd_key, lo_key, hi_key, std::string("cov")})
      if (r.has(other)) r.fail(r.node_of(other), other, "is not read by distribution = \"fixed\"");
    r.finish();
    return d;
  }
  if (k == kind::uniform) {
    for (const char* need : {lo_key.c_str(), hi_key.c_str()})
      if (!r.has(need))
        r.fail_table(std::string(need) + " is required by distribution = \"uniform\"");
    for (const auto& other : {mean_key, sd_key, std::string("cov")})
      if (r.has(other))
        r.fail(r.node_of(other), other,
               "is not read by distribution = \"uniform\" (give lo and hi)");
    d.lo = r.number(lo_key, 0.0, physical, unit) * factor;
    d.hi = r.number(hi_key, 0.0, physical, unit) * factor;
    if (!(d.hi > d.lo)) r.fail(r.node_of(hi_key), hi_key, "must exceed " + lo_key);
    r.finish();
    return stochastic::distribution::uniform(d.lo, d.hi);
  }
  if (r.has(sd_key) == r.has("cov"))
    r.fail_table("give exactly one of " + sd_key + " and cov (the coefficient of variation)");
  if (k == kind::lognormal && !(d.mean > 0))
    r.fail(r.node_of(mean_key), mean_key, "must be > 0 for a lognormal");
  d.stdev = r.has("cov") ? r.number("cov", 0.0, value_range::positive()) * d.mean
                         : r.number(sd_key, 0.0, value_range::positive(), unit) * factor;
  if (!(d.stdev > 0)) r.fail(r.node_of("cov"), "cov", "gives stdev 0 with mean 0");
  const double lo_default =
      k == kind::lognormal ? floor_si : std::max(floor_si, d.mean - 3 * d.stdev);
  const double hi_default = k == kind::lognormal ? ceiling_si : d.mean + 3 * d.stdev;
  d.lo = r.number(lo_key, lo_default / factor, physical, unit) * factor;
  const double hi = r.has(hi_key) ? r.number(hi_key, 0.0, physical, unit) * factor : hi_default;
  d.hi = std::isfinite(ceiling_si) ? std::min(hi, std::nextafter(ceiling_si, 0.0)) : hi;
  if (!(d.hi > d.lo))
    r.fail(r.node_of(r.has(hi_key) ? hi_key : lo_key), r.has(hi_key) ? hi_key : lo_key,
           "leaves no range: the truncation is [" + lo_key + ", " + hi_key + "] = [" +
               number_text(d.lo / factor) + ", " + number_text(d.hi / factor) + "] " + unit);
  if (!(d.mass() >= 1e-9))
    r.fail_table("the truncation [" + number_text(d.lo / factor) + ", " +
                 number_text(d.hi / factor) + "] " + unit +
                 " keeps less than 1e-9 of the distribution's probability");
  r.finish();
  return d;
}

/// A list of 1-based set numbers, each in [1, sets], as flags by position.
inline std::vector<bool> read_sets(toml_table_reader& r, const char* key, std::size_t sets,
                                   std::vector<bool> fallback) {
  const toml::array* a = r.array(key, 0, sets);
  if (!a) return fallback;
  std::vector<bool> flags(sets, false);
  for (std::size_t i = 0; i < a->size(); ++i) {
    const auto* v = (*a)[i].as_integer();
    const std::string name = std::string(key) + "[" + std::to_string(i + 1) + "]";
    if (!v || v->get() < 1 || v->get() > static_cast<long long>(sets))
      r.fail((*a)[i], name,
             "must be a set number (an integer in [1, " + std::to_string(sets) + "])");
    if (flags[static_cast<std::size_t>(v->get() - 1)])
      r.fail((*a)[i], name, "repeats set " + std::to_string(v->get()));
    flags[static_cast<std::size_t>(v->get() - 1)] = true;
  }
  return flags;
}

} // namespace detail

/// Reads the scene's `[uncertainty]` table (docs/SCENES.md). Throws scene_file_error naming the
/// key, its value, what is allowed, and its line and column.
inline uncertainty_document read_uncertainty_table(const scene_document& doc) {
  auto r = doc.extension("uncertainty");
  const auto& sets = doc.scene.sets;
  uncertainty_document out;
  out.realisations = static_cast<std::size_t>(r.integer("realisations", 200, 1, 1000000));
  out.u.seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, 9007199254740992LL));
  out.u.correlation = r.number("correlation", 0.0, {-1.0, 1.0, true, true});
  out.u.sampled_sets =
      detail::read_sets(r, "strength_sets", sets.size(), std::vector<bool>(sets.size(), true));
  out.u.random_offsets = detail::read_sets(r, "offset_sets", sets.size(), {});
  out.lem_set = static_cast<int>(
      r.integer("lem_set", sets.empty() ? 0 : 1, 0, static_cast<long long>(sets.size())));
  out.fragility_step =
      r.number("fragility_step_m", out.fragility_step, value_range::positive(), "m");
  // An input left fixed keeps the first sampled set's own value.
  std::size_t first = 0;
  while (first < out.u.sampled_sets.size() && !out.u.sampled_sets[first])
    ++first;
  if (first == out.u.sampled_sets.size() && r.has("strength_sets") &&
      (r.has("cohesion") || r.has("friction") || r.has("tensile")))
    r.fail(r.node_of("strength_sets"), "strength_sets",
           "is empty, so the strength tables would change nothing");
  const joint_material m = first < sets.size() ? sets[first].material : joint_material{};
  const double inf = INFINITY;
  out.u.cohesion = detail::read_input(r, "cohesion", m.cohesion, "_mpa", 1e6, 0.0, inf);
  out.u.friction_angle =
      detail::read_input(r, "friction", m.friction_angle, "_deg", deg(1), 0.0, deg(90));
  out.u.tensile_strength =
      detail::read_input(r, "tensile", m.tensile_strength, "_mpa", 1e6, 0.0, inf);
  r.finish();
  out.u.validate();
  return out;
}

} // namespace fdem::io
