// Scene-driven runs: what the paper examples do to get a critical depth (build, density scaling,
// the scene's relaxation and search settings, find_critical_depth with the march) from nothing but
// a scene, so that a runner gets exactly the examples' Ds; and the scene's stages one by one with
// a hook after each (a stage's equilibrium snapshot for the factor of safety, VTK output).
#pragma once

#include "fdem/damping/adaptive_damping.hpp"
#include "fdem/damping/damping_policy.hpp"
#include "fdem/excavation/scene_reinforcement.hpp"
#include "fdem/excavation/staged.hpp"
#include "fdem/integrate/density_scaling.hpp"
#include "fdem/integrate/dynamic_relaxation.hpp"
#include "fdem/law/contact_law.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/excavation_plan.hpp"

#include <chrono>
#include <type_traits>
#include <utility>
#include <vector>

namespace fdem {

/// The stepper a scene asks for with the compiled law and damping: the scene's damping
/// coefficient goes to local (alpha), viscous (1/s) or adaptive (ratio to critical) damping.
template <class Law = mohr_coulomb_law, class Damping = local_damping>
dynamic_relaxation<Law, Damping> scene_stepper(const scene& s) {
  dynamic_relaxation<Law, Damping> st;
  if constexpr (std::is_same_v<Damping, local_damping>)
    st.damping.alpha = s.solver.damping_coefficient;
  if constexpr (std::is_same_v<Damping, viscous_damping>)
    st.damping.mass_coefficient = s.solver.damping_coefficient;
  if constexpr (std::is_same_v<Damping, adaptive_damping>)
    st.damping.ratio = s.solver.damping_coefficient;
  return st;
}

/// The critical-depth options of a scene (scene.search, scene.solver.relax, the excavation's
/// max depth), with `relax` as the relaxation settings (e.g. with the density-scaled step).
inline critical_depth_options search_options(const scene& s, const relax_options& relax) {
  critical_depth_options o;
  o.procedure = s.excavation.kind == excavation_spec::horizontal_layers
                    ? excavation_procedure::horizontal(s.excavation.final_depth)
                    : excavation_procedure::vertical();
  o.step = s.search.step;
  o.resolution = s.search.resolution;
  o.max_depth = s.excavation.max_depth;
  o.refine = s.search.march ? critical_depth_options::march : critical_depth_options::bisect;
  o.march_back = s.search.march_back;
  o.start = s.solver.start;
  o.relax = relax;
  return o;
}

/// A scene's model ready to run: built, density-scaled when the scene asks for it, and the
/// relaxation settings with the step the scaling was made for.
template <class Space, class T = double> struct prepared_scene {
  scene_model<Space, T> sm;
  relax_options relax;
  double build_seconds = 0;
};

template <class Space, class T = double, class Rule = corner_rule>
prepared_scene<Space, T> prepare_scene(const scene& s, const Rule& rule = Rule{}) {
  const auto t0 = std::chrono::steady_clock::now();
  relax_options relax = s.solver.relax;
  auto sm = build_scene_model<Space, T>(s, rule);
  // The reinforcement: added, installed stage by stage on a copy (a bad element is refused
  // here, before anything runs), and the elements of stage 0 installed before the scaling.
  add_scene_bolts(sm);
  dry_run_scene_bolts(sm);
  sm.model.install_reinforcement(0);
  if (s.solver.density_scaling) relax.time_step = scale_density_to_quantile(sm.model);
  return {std::move(sm), relax,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()};
}

/// Runs the scene's plan stage by stage (depth 0 first: the unexcavated scene under gravity,
/// relaxed by the scene's solver.start) up
/// to plan stage `last` (-1: the whole plan; 0: depth 0 only), never stopping at a failure unless
/// `stop_at_failure`; `observe` (no_stage_observer's contract) sees each stage at its end state
/// (a snapshot of it is `model.save()`).
template <class Space, class T, class Stepper, class Observer = no_stage_observer>
std::vector<stage_record> run_stages(prepared_scene<Space, T>& p, Stepper& st,
                                     Observer&& observe = Observer{}, bool stop_at_failure = false,
                                     int last = -1) {
  std::vector<stage_record> out;
  const auto& model = p.sm.model;
  auto stage = [&](double depth, const stage_region* region) {
    detail::announce_stage(observe, depth);
    const int index = static_cast<int>(out.size()); // the stage's reinforcement installs here
    out.push_back(region ? run_stage(p.sm, st, depth, *region, p.relax, -1, index)
                         : run_start(p.sm, st, p.relax, p.sm.scene.solver.start, -1, index));
    detail::report_stage(observe, out.back(), model);
    return !stop_at_failure || out.back().relax.verdict == verdict::stable;
  };
  if (!stage(0.0, nullptr)) return out;
  const auto plan = excavation_plan_of(p.sm.scene);
  const std::size_t n = last < 0 ? plan.size() : std::min(plan.size(), std::size_t(last));
  for (std::size_t k = 0; k < n; ++k)
    if (!stage(plan[k].depth, &plan[k].region)) break;
  return out;
}

/// The stages a scene's critical-depth search runs when its first failure closes the bracket
/// (search_stage_estimate; a polygon plan: its stages and depth 0): a progress line's n.
template <class Space, class T>
int critical_depth_stage_estimate(const prepared_scene<Space, T>& p) {
  const scene& s = p.sm.scene;
  if (s.excavation.kind == excavation_spec::polygons)
    return static_cast<int>(excavation_plan_of(s).size()) + 1;
  return search_stage_estimate(p.sm, search_options(s, p.relax));
}

/// The critical depth of a prepared scene: find_critical_depth with the scene's search, or for
/// a polygon excavation its stages in order until the first that is not stable (Ds is the last
/// stable stage's label, the bracket up to the failed one's). `observe` sees every stage run
/// (no_stage_observer's contract).
template <class Space, class T, class Stepper, class Observer = no_stage_observer>
critical_depth_result critical_depth(prepared_scene<Space, T>& p, Stepper& st,
                                     Observer&& observe = Observer{}) {
  const scene& s = p.sm.scene;
  if (s.excavation.kind != excavation_spec::polygons) {
    // The search bisects depths: there is no stage index to install a later element at.
    for (int e = 0; e < p.sm.model.num_reinforcement(); ++e)
      detail::require(p.sm.model.reinforcement(e).install_stage == 0, "reinforcement install_stage",
                      p.sm.model.reinforcement(e).install_stage,
                      ("must be 0 for a critical-depth search of columns or layers (it bisects "
                       "depths; stages are only numbered for kind = \"polygons\" and fdem run), "
                       "element " +
                       p.sm.model.reinforcement(e).name)
                          .c_str());
    return find_critical_depth(p.sm, st, search_options(s, p.relax),
                               std::forward<Observer>(observe));
  }
  const auto t0 = std::chrono::steady_clock::now();
  critical_depth_result res;
  const auto history = run_stages(p, st, std::forward<Observer>(observe), true);
  for (const auto& r : history) {
    res.steps += r.relax.steps;
    ++res.stages;
  }
  res.history = history;
  const auto& last = history.back();
  if (last.relax.verdict == verdict::stable) {
    res.depth = res.failed_depth = last.depth;
    res.reason = "no failure up to the last stage (" + std::to_string(last.depth) + " m)";
  } else {
    res.found = last.relax.verdict != verdict::undecided || history.size() > 1;
    res.failure = last.relax;
    res.failed_depth = last.depth;
    res.depth = history.size() > 1 ? history[history.size() - 2].depth : 0.0;
    res.reason = std::string(last.relax.verdict == verdict::undecided
                                 ? "first stage not shown stable (undecided, counted as failed): "
                                 : "first failed stage: ") +
                 last.relax.reason;
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

/// A critical depth with the model it ran on.
template <class Space, class T = double> struct scene_depth {
  critical_depth_result result;
  int blocks = 0, contacts = 0;
  double build_seconds = 0;
  double ds() const { return result.found ? result.depth : NAN; } ///< NaN: nothing failed
};

/// The critical depth of a scene in `Space` with the compiled `Law` and `Damping`: exactly what
/// the paper examples run (examples/common/slope_support.hpp's critical_depth) when the scene is
/// a preset (fdem/scene/presets.hpp).
template <class Space, class Law = mohr_coulomb_law, class Damping = local_damping,
          class T = double>
scene_depth<Space, T> critical_depth(const scene& s) {
  auto p = prepare_scene<Space, T>(s);
  auto st = scene_stepper<Law, Damping>(s);
  scene_depth<Space, T> out;
  out.blocks = p.sm.model.num_blocks();
  out.contacts = p.sm.model.num_contacts();
  out.build_seconds = p.build_seconds;
  out.result = critical_depth(p, st);
  return out;
}

} // namespace fdem
