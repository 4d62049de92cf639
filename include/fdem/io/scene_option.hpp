// A scene option is one type that brings everything a scene-file key or table needs: reading it
// (with refusals by key, line and column), validating what it read, describing it for
// `fdem check`, naming its part of the compiled combination and choosing the compiled types that
// run it. The options are registered once, in order, in fdem/io/scene_options.hpp; the file
// reader, the runner's check and its dispatch walk that list. Needs toml++.
#pragma once

#include "fdem/effects/block_loads.hpp"
#include "fdem/io/toml_reader.hpp"
#include "fdem/scene/scene.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fdem::io {

/// A parsed scene file: the scene, and the extension tables other programs read ([fos],
/// [tilt], [uncertainty]), kept with their source positions for a toml_table_reader.
struct scene_document {
  fdem::scene scene;
  std::string source;                  ///< the file's path (or the name given to a string)
  std::string preset;                  ///< the preset the file started from ("" = none)
  toml::table root;                    ///< the whole parsed file (for extension readers)
  std::vector<std::string> extensions; ///< extension tables present

  bool has_extension(const std::string& name) const { return root.contains(name); }
  /// A reader of extension table `name` (empty table when absent: every getter's default).
  toml_table_reader extension(const std::string& name) const {
    static const toml::table empty;
    const auto* t = root.get_as<toml::table>(name);
    return toml_table_reader(t ? *t : empty, name);
  }
};

/// What a built model says about the scene, for the options' checks that need blocks (a stage
/// polygon that removes none, a load that touches none): each block's section centroid (y, z)
/// and its measure (m^2 in plane strain, m^3 in 3D), and whether it is free.
struct scene_facts {
  std::vector<Eigen::Vector2d> centroids;
  std::vector<double> measures;
  std::vector<bool> free;
  bool plane_strain = true;
  /// What the scene's effects would load on the model as built (fdem::scene_effect_report).
  effects_report effects;
};

/// What `fdem check` prints of the options: rows (a label and its text, in list order) and
/// warnings (a scene that runs but does not do what it seems to ask).
struct option_report {
  std::vector<std::pair<std::string, std::string>> rows;
  std::vector<std::string> warnings;
  void row(std::string label, std::string text) {
    rows.emplace_back(std::move(label), std::move(text));
  }
  void warn(std::string text) { warnings.push_back(std::move(text)); }
};

/// A number as `fdem check` prints it (3 significant digits).
inline std::string check_number(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

/// The compiled types a run uses, grown option by option in dispatch: the space, the contact
/// law and the damping (void: not chosen yet).
template <class Space = void, class Law = void, class Damping = void> struct compiled_types {
  using space = Space;
  using law = Law;
  using damping = Damping;
  template <class S> using with_space = compiled_types<S, Law, Damping>;
  template <class L, class D> using with_solver = compiled_types<Space, L, D>;
};

/// What every option does unless it says otherwise: no keys, nothing to validate or describe, no
/// part of the combination, and no choice of compiled types.
struct scene_option_defaults {
  static void read(toml_table_reader&, scene_document&) {}
  static void validate(const fdem::scene&) {}
  static void describe(const fdem::scene&, const scene_facts*, option_report&) {}
  static void name_combination(const fdem::scene&, std::vector<std::string>&) {}
  /// Calls `f(c')` with `c` grown by the types this option chooses; returns f's exit code.
  template <class C, class F> static int dispatch(const fdem::scene&, C c, F&& f) { return f(c); }
};

/// The options of a scene file, in the order they are read, validated and described.
template <class... Options> struct option_list {};

/// Calls `f(option)` with a default-constructed value of each option type, in order.
template <class... Options, class F> void for_each_option(option_list<Options...>, F&& f) {
  (f(Options{}), ...);
}

/// Chains the options' dispatch: each grows the compiled types and hands them to the next; the
/// last calls `f(compiled_types<...>{})`.
template <class C, class F> int dispatch_options(option_list<>, const fdem::scene&, C c, F&& f) {
  return f(c);
}
template <class First, class... Rest, class C, class F>
int dispatch_options(option_list<First, Rest...>, const fdem::scene& s, C c, F&& f) {
  return First::dispatch(
      s, c, [&](auto next) { return dispatch_options(option_list<Rest...>{}, s, next, f); });
}

/// Every option's validation, in list order (after fdem::validate of the core description).
template <class List> void validate_options(List list, const fdem::scene& s) {
  for_each_option(list, [&](auto option) { decltype(option)::validate(s); });
}

/// Every option's rows and warnings for `fdem check`; `facts` null: without a built model.
template <class List>
option_report describe_options(List list, const fdem::scene& s, const scene_facts* facts) {
  option_report r;
  for_each_option(list, [&](auto option) { decltype(option)::describe(s, facts, r); });
  return r;
}

/// The compiled combination a scene runs, "plane_strain / mohr_coulomb / local / corner /
/// double": every option's part in list order, then the scalar type.
template <class List> std::string combination_of(List list, const fdem::scene& s) {
  std::vector<std::string> parts;
  for_each_option(list, [&](auto option) { decltype(option)::name_combination(s, parts); });
  parts.emplace_back("double");
  std::string out;
  for (const auto& p : parts)
    out += (out.empty() ? "" : " / ") + p;
  return out;
}

} // namespace fdem::io
