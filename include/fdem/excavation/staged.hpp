// Staged excavation: each stage removes the blocks in its region and relaxes to a verdict
// before the next; the critical excavation depth is the last stable depth before the first
// failed one, refined by restarting from the last stable state with smaller steps.
#pragma once

#include "fdem/excavation/procedure.hpp"
#include "fdem/excavation/scene_plan.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/slope.hpp"

#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace fdem {

/// What one stage did.
struct stage_record {
  double depth = 0.0;
  int removed = 0;                 ///< blocks this stage removed
  relax_result relax;              ///< the stage's relaxation (verdict, steps, slip points...)
  double monitor_displacement = 0; ///< total displacement of the monitored block [m], if any
};

namespace detail {
template <class SM, class Region> int remove_in(SM& sm, const Region& region) {
  std::vector<int> out;
  for (int b = 0; b < sm.model.num_blocks(); ++b)
    if (sm.model.is_active(b) && region.contains(sm.section_centroid[static_cast<std::size_t>(b)]))
      out.push_back(b);
  if (!out.empty()) sm.model.remove(out);
  return static_cast<int>(out.size());
}
} // namespace detail

/// Removes the active blocks whose centroid lies in `region`; returns how many. `SM` is a
/// slope_model or a scene_model (its `model` and `section_centroid`).
template <class SM> int excavate(SM& sm, const cut& region) {
  // A NaN bound would make contains() false everywhere: a stage that silently removes nothing.
  detail::require(!std::isnan(region.y_face), "cut y_face [m]", region.y_face, "must not be NaN");
  detail::require(!std::isnan(region.z_floor), "cut z_floor [m]", region.z_floor,
                  "must not be NaN");
  return detail::remove_in(sm, region);
}
template <class SM> int excavate(SM& sm, const stage_region& region) {
  detail::require(!std::isnan(region.box.y_face) && !std::isnan(region.box.z_floor),
                  "stage region cut bounds [m]", region.box.y_face, "must not be NaN");
  return detail::remove_in(sm, region);
}

/// Relaxation defaults for slope stages: the failure distance is 10 % of the smallest spacing
/// (a clipped sliver must not set it).
inline relax_options slope_relax_defaults(const slope_scene& s, relax_options opt = {}) {
  if (opt.failure_distance == 0.0)
    opt.failure_distance = 0.1 * std::min({s.spacing[0], s.spacing[1], s.spacing[2]});
  return opt;
}
/// The same for a general scene: a tenth of its smallest spacing.
inline relax_options slope_relax_defaults(const scene& s, relax_options opt = {}) {
  if (opt.failure_distance == 0.0) opt.failure_distance = 0.1 * min_spacing(s);
  return opt;
}

/// One stage: excavate `region` (a cut or a stage_region), start the stage, relax.
template <class SM, class Stepper, class Region>
stage_record run_stage(SM& sm, Stepper& st, double depth, const Region& region,
                       const relax_options& opt, int monitor = -1) {
  detail::require(monitor >= -1 && monitor < sm.model.num_blocks(), "stage monitor block", monitor,
                  "must be -1 (none) or a block index of the model");
  stage_record r;
  r.depth = depth;
  r.removed = excavate(sm, region);
  sm.model.begin_stage();
  r.relax = relax(st, sm.model, slope_relax_defaults(sm.scene, opt));
  if (monitor >= 0) r.monitor_displacement = sm.model.displacement(monitor).norm();
  return r;
}

/// Runs a plan stage by stage (after relaxing the unexcavated slope under gravity, recorded as
/// depth 0); stops after the first stage that is not stable when `stop_at_failure`.
template <class SM, class Stepper, class Plan>
std::vector<stage_record> run_plan(SM& sm, Stepper& st, const Plan& plan,
                                   const relax_options& opt = {}, int monitor = -1,
                                   bool stop_at_failure = true) {
  std::vector<stage_record> out;
  out.push_back(run_stage(sm, st, 0.0, cut{-1e300, 1e300}, opt, monitor));
  if (out.back().relax.verdict != verdict::stable && stop_at_failure) return out;
  for (const auto& s : plan) {
    out.push_back(run_stage(sm, st, s.depth, s.region, opt, monitor));
    if (out.back().relax.verdict != verdict::stable && stop_at_failure) break;
  }
  return out;
}

/// Settings of the critical-depth search.
struct critical_depth_options {
  excavation_procedure procedure = excavation_procedure::vertical();
  double step = 4.0;       ///< coarse depth step [m]
  double resolution = 1.0; ///< refine until [stable, failed] is at most this wide [m]
  double max_depth = 0.0;  ///< 0 = as deep as the procedure goes
  relax_options relax{};
  int monitor = -1; ///< block whose displacement each stage records
  /// How the bracket [last stable, first failed] of the coarse stages is refined. `bisect`
  /// halves it, each trial from the last stable state: right when stability falls monotonically
  /// with depth. `march` restarts from the stable state `march_back` coarse stages before the
  /// last stable one and advances by `resolution` to the first failure. It also finds a failure
  /// that the coarse step jumped over within those stages: in a blocky slope stability is not
  /// monotonic, a joint plane's wedge being heaviest when the cut first exposes its toe.
  /// Coarse stages no wider than the resolution are that march already: their bracket stands
  /// (marching again would rerun the same stages to the same verdicts).
  enum refine_type { bisect, march };
  refine_type refine = bisect;
  int march_back = 1; ///< coarse stable stages to back off before marching (`march` only)

  void validate() const {
    detail::require(march_back >= 0, "critical_depth_options.march_back", march_back,
                    "must be >= 0");
    detail::require_positive("critical depth step [m]", step);
    detail::require_positive("critical depth resolution [m]", resolution);
    detail::require_non_negative("critical depth max_depth [m]", max_depth);
    detail::require(monitor >= -1, "critical_depth_options.monitor", monitor,
                    "must be -1 (none) or a block index");
    relax.validate();
  }
};

/// The critical excavation depth and how it was found.
struct critical_depth_result {
  bool found = false;        ///< a failed stage was met within max_depth
  double depth = 0.0;        ///< Ds: the last stable depth [m]
  double failed_depth = 0.0; ///< the first failed depth [m] (bracket [depth, failed_depth])
  int stages = 0;            ///< relaxations run (including refinement)
  long steps = 0;            ///< time steps over all stages
  double wall_seconds = 0.0;
  std::string reason;
  std::vector<stage_record> history; ///< every stage in the order run
  relax_result failure;              ///< the failed stage that closed the bracket
};

namespace detail {
/// The deepest stage and the region of a stage: from the options' procedure on a slope model,
/// from the scene's excavation on a scene model (critical_depth_options::procedure unused).
template <class Space, class T>
double deepest_stage(const slope_model<Space, T>& sm, const critical_depth_options& opt) {
  return opt.procedure.max_depth(sm.scene.geometry);
}
template <class Space, class T>
cut stage_region_at(const slope_model<Space, T>& sm, const critical_depth_options& opt,
                    double depth) {
  return opt.procedure.at(sm.scene.geometry, depth);
}
template <class Space, class T>
double deepest_stage(const scene_model<Space, T>& sm, const critical_depth_options&) {
  return excavation_max_depth(sm.scene);
}
template <class Space, class T>
stage_region stage_region_at(const scene_model<Space, T>& sm, const critical_depth_options&,
                             double depth) {
  return excavation_region(sm.scene, depth);
}
} // namespace detail

/// Excavates stage by stage until the first stage that is not stable, then refines the bracket
/// [last stable, first failed] until it is no wider than the resolution: by bisection, each
/// trial restarting from the last stable state, or by marching (critical_depth_options::refine).
/// A stage that removes no block is stable by construction.
template <class SM, class Stepper>
critical_depth_result find_critical_depth(SM& sm, Stepper& st,
                                          const critical_depth_options& opt = {}) {
  opt.validate();
  const auto t0 = std::chrono::steady_clock::now();
  const double deepest = detail::deepest_stage(sm, opt);
  const double top = opt.max_depth > 0 ? std::min(opt.max_depth, deepest) : deepest;
  // A procedure that cannot reach its own deepest stage (say a horizontal-layer final depth of
  // 0 or beyond the slope) is refused now, not after the depth-0 relaxation has run.
  detail::stage_region_at(sm, opt, top);
  detail::require(top / opt.step <= max_excavation_stages, "critical depth step [m]", opt.step,
                  "gives more than 1e5 coarse stages (max_excavation_stages)");
  detail::require(opt.refine != critical_depth_options::march ||
                      top / opt.resolution <= max_excavation_stages,
                  "critical depth resolution [m]", opt.resolution,
                  "gives more than 1e5 march stages (max_excavation_stages)");
  detail::require(opt.monitor < sm.model.num_blocks(), "critical_depth_options.monitor",
                  opt.monitor, "must be -1 (none) or a block index of the model");
  critical_depth_result res;
  auto record = [&](stage_record r) {
    res.steps += r.relax.steps;
    ++res.stages;
    res.history.push_back(std::move(r));
    return res.history.back().relax.verdict == verdict::stable;
  };
  auto stage = [&](double depth) {
    return run_stage(sm, st, depth, detail::stage_region_at(sm, opt, depth), opt.relax,
                     opt.monitor);
  };
  auto finish = [&]() {
    res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  // The unexcavated slope must stand under its own weight. For horizontal layers the whole
  // front wedge ahead of the final face starts in place: depth 0 means no layer removed yet.
  if (!record(run_stage(sm, st, 0.0, cut{-1e300, 1e300}, opt.relax, opt.monitor))) {
    res.failure = res.history.back().relax;
    const bool undecided = res.failure.verdict == verdict::undecided;
    res.found = !undecided;
    res.reason = undecided ? "the unexcavated slope did not reach equilibrium within the step "
                             "budget (undecided): raise relax.max_steps or the tolerance"
                           : "the slope fails under its own weight before any excavation";
    return finish();
  }
  double stable = 0.0, failed = -1.0;
  auto saved = sm.model.save();
  // Coarse stages at most `resolution` apart are already the progressive excavation that the
  // march would retrace: rerunning march_back + 1 of them from a saved state would repeat the
  // same stages to the same verdicts (the stepper is deterministic), so there is no march.
  const bool march_refine =
      opt.refine == critical_depth_options::march && opt.step > opt.resolution + 1e-9;
  // The last march_back + 1 stable coarse states, oldest first (march only).
  std::vector<std::pair<double, decltype(saved)>> recent{{0.0, saved}};
  // Stages every `by` from the current (stable) state at depth `stable` until the first that is
  // not stable (sets `failed`) or the deepest stage; with `keep_recent`, stable states go to
  // `recent` too.
  auto advance = [&](double by, bool keep_recent) {
    failed = -1.0;
    for (double d = std::min(stable + by, top); d <= top + 1e-9; d = std::min(d + by, top)) {
      if (record(stage(d))) {
        stable = d;
        saved = sm.model.save();
        if (keep_recent) {
          recent.emplace_back(d, saved);
          if (recent.size() > static_cast<std::size_t>(opt.march_back) + 1)
            recent.erase(recent.begin());
        }
      } else {
        failed = d;
        res.failure = res.history.back().relax;
        return;
      }
      if (d >= top) return;
    }
  };
  advance(opt.step, march_refine);
  if (failed < 0) {
    res.depth = stable;
    res.failed_depth = stable;
    res.reason = "no failure up to the deepest stage (" + std::to_string(top) + " m)";
    return finish();
  }
  if (march_refine && failed - recent.front().first > opt.resolution + 1e-9) {
    // From the oldest kept stable state, stages every `resolution` until the first that is not
    // stable; one that holds where the coarse stage failed (another path) marches on.
    stable = recent.front().first;
    sm.model.restore(recent.front().second);
    saved = recent.front().second;
    const double march_from = stable;
    advance(opt.resolution, false);
    if (failed < 0) {
      res.depth = stable;
      res.failed_depth = stable;
      res.reason = "no failure up to the deepest stage (" + std::to_string(top) +
                   " m) when marching from " + std::to_string(march_from) + " m";
      return finish();
    }
  }
  while (failed - stable > opt.resolution + 1e-9) {
    sm.model.restore(saved);
    const double d = 0.5 * (stable + failed);
    if (record(stage(d))) {
      stable = d;
      saved = sm.model.save();
    } else {
      failed = d;
      res.failure = res.history.back().relax;
    }
  }
  sm.model.restore(saved);
  res.found = true;
  res.depth = stable;
  res.failed_depth = failed;
  res.reason = std::string(res.failure.verdict == verdict::undecided
                               ? "first stage not shown stable (undecided, counted as failed): "
                               : "first failed stage: ") +
               res.failure.reason;
  return finish();
}

} // namespace fdem
