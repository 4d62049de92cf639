// Staged excavation: each stage removes the blocks in its region and relaxes to a verdict
// before the next; the critical excavation depth is the last stable depth before the first
// failed one, refined by restarting from the last stable state with smaller steps.
#pragma once

#include "fdem/excavation/mechanism.hpp"
#include "fdem/integrate/initial_state.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/excavation_plan.hpp"
#include "fdem/scene/excavation_procedure.hpp"
#include "fdem/scene/scene_effects.hpp"
#include "fdem/scene/slope.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace fdem {

/// What one stage did.
struct stage_record {
  double depth = 0.0;
  int removed = 0;                 ///< blocks this stage removed
  relax_result relax;              ///< the stage's relaxation (verdict, steps, slip points...)
  double monitor_displacement = 0; ///< total displacement of the monitored block [m], if any
  /// Broken and slipping lump points of each material at the stage's end (depth 0: the start
  /// state the excavation begins from).
  std::vector<set_point_state> point_states;
  failure_mechanism mechanism; ///< what moved and slipped, when the stage did not stand
  /// Loose blocks that failed on their own, below the scene's min_failure_volume, taken out of
  /// the model during the stage (their fall is not the slope's failure); empty when none.
  failure_mechanism ignored;
};

/// The stage observer a search or a run has when none is given: does nothing, compiles to nothing.
/// An observer is called as `observe(record, model)` (both const) after every stage relaxed, at
/// the stage's end state; one with a member `stage_starts(double depth)` is also told each
/// stage's depth before the stage begins. Observers only look: they cannot change a run.
struct no_stage_observer {
  template <class Model> void operator()(const stage_record&, const Model&) const {}
};

namespace detail {
template <class Observer, class = void> struct announces_stages : std::false_type {};
template <class Observer>
struct announces_stages<Observer,
                        std::void_t<decltype(std::declval<Observer&>().stage_starts(0.0))>>
    : std::true_type {};
/// Tells `observe` that a stage at `depth` begins, if it wants to know.
template <class Observer> void announce_stage(Observer& observe, double depth) {
  if constexpr (announces_stages<Observer>::value) observe.stage_starts(depth);
}
/// Shows `observe` the stage just finished (nothing for no_stage_observer).
template <class Observer, class Model>
void report_stage(Observer& observe, const stage_record& r, const Model& m) {
  if constexpr (!std::is_same_v<std::decay_t<Observer>, no_stage_observer>) observe(r, m);
}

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

namespace detail {
/// Installs the reinforcement of stage `install_stage` (>= 0; -1: none); newly installed links
/// with a fixed time step (density scaling) rescale the blocks whose own limit they bring below it.
template <class Model>
void install_reinforcement_of(Model& m, int install_stage, const relax_options& opt) {
  if (install_stage >= 0 && m.num_reinforcement() > 0 &&
      m.install_reinforcement(install_stage) > 0 && opt.time_step > 0)
    m.scale_density_for(opt.time_step, opt.time_step_factor);
}
/// Rounds of loose blocks a stage takes out before its failure counts whatever its size.
constexpr int max_loose_rounds = 16;
/// The least moving measure that counts as a failure (scene.search.min_failure_volume; the
/// paper's slopes: 0, every failure counts).
inline double min_failure_volume(const scene& s) { return s.search.min_failure_volume; }
inline double min_failure_volume(const slope_scene&) { return 0.0; }
/// The scene's effects at the stage at `depth` (fdem/scene/scene_effects.hpp); the paper's
/// slopes have none.
template <class SM> void apply_stage_effects(SM& sm, double depth) {
  if constexpr (std::is_same_v<std::decay_t<decltype(sm.scene)>, scene>)
    apply_scene_effects(sm.model, sm.scene, depth);
}
} // namespace detail

/// One stage: excavate `region` (a cut or a stage_region), install the reinforcement of stage
/// `install_stage` (>= 0; -1: none), apply the scene's effects, start the stage, relax. A failure
/// of loose blocks below the scene's min_failure_volume takes them out and relaxes on
/// (stage_record::ignored).
template <class SM, class Stepper, class Region>
stage_record run_stage(SM& sm, Stepper& st, double depth, const Region& region,
                       const relax_options& opt, int monitor = -1, int install_stage = -1) {
  detail::require(monitor >= -1 && monitor < sm.model.num_blocks(), "stage monitor block", monitor,
                  "must be -1 (none) or a block index of the model");
  stage_record r;
  r.depth = depth;
  r.removed = excavate(sm, region);
  detail::install_reinforcement_of(sm.model, install_stage, opt);
  detail::apply_stage_effects(sm, depth);
  sm.model.begin_stage();
  const relax_options o = slope_relax_defaults(sm.scene, opt);
  r.relax = relax(st, sm.model, o);
  const double least = detail::min_failure_volume(sm.scene);
  // A failure of loose blocks below the least volume: they are taken out and the stage relaxes
  // on (displacements still from the stage's start), until it stands or a larger mass moves.
  for (int round = 0; round < detail::max_loose_rounds && least > 0; ++round) {
    if (r.relax.verdict != verdict::failed || r.relax.moving_blocks.empty()) break;
    auto loose = mechanism_of(sm.model, r.relax);
    if (!(loose.measure < least)) break;
    sm.model.remove(r.relax.moving_blocks);
    detail::apply_stage_effects(sm, depth); // the water and the loads on what is left
    r.ignored.blocks.insert(r.ignored.blocks.end(), loose.blocks.begin(), loose.blocks.end());
    r.ignored.measure += loose.measure;
    const long steps_before = r.relax.steps;
    const double wall_before = r.relax.wall_seconds;
    r.relax = relax(st, sm.model, o);
    r.relax.steps += steps_before;
    r.relax.wall_seconds += wall_before;
  }
  if (!r.ignored.blocks.empty()) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    r.ignored.lo = r.ignored.hi = r.ignored.blocks.front().centroid;
    for (const auto& b : r.ignored.blocks) {
      w += b.measure * b.centroid;
      r.ignored.lo = r.ignored.lo.cwiseMin(b.centroid);
      r.ignored.hi = r.ignored.hi.cwiseMax(b.centroid);
    }
    r.ignored.centroid = w / r.ignored.measure;
  }
  if (r.relax.verdict != verdict::stable) r.mechanism = mechanism_of(sm.model, r.relax);
  if (monitor >= 0) r.monitor_displacement = sm.model.displacement(monitor).norm();
  r.point_states = point_states_by_set(sm.model);
  return r;
}

/// Stage 0: the unexcavated model (nothing removed), with the reinforcement of stage
/// `install_stage` installed (-1: none), relaxed under gravity by `start`'s method
/// (relax_initial_state), recorded as depth 0 with its start state.
template <class SM, class Stepper>
stage_record run_start(SM& sm, Stepper& st, const relax_options& opt,
                       const initial_state& start = {}, int monitor = -1, int install_stage = -1) {
  detail::require(monitor >= -1 && monitor < sm.model.num_blocks(), "stage monitor block", monitor,
                  "must be -1 (none) or a block index of the model");
  stage_record r;
  detail::install_reinforcement_of(sm.model, install_stage, opt);
  detail::apply_stage_effects(sm, 0.0);
  sm.model.begin_stage();
  r.relax = relax_initial_state(st, sm.model, slope_relax_defaults(sm.scene, opt), start);
  if (r.relax.verdict != verdict::stable) r.mechanism = mechanism_of(sm.model, r.relax);
  if (monitor >= 0) r.monitor_displacement = sm.model.displacement(monitor).norm();
  r.point_states = point_states_by_set(sm.model);
  return r;
}

/// Runs a plan stage by stage (after relaxing the unexcavated slope under gravity by `start`'s
/// method, recorded as depth 0); stops after the first stage that is not stable when
/// `stop_at_failure`.
template <class SM, class Stepper, class Plan>
std::vector<stage_record> run_plan(SM& sm, Stepper& st, const Plan& plan,
                                   const relax_options& opt = {}, int monitor = -1,
                                   bool stop_at_failure = true, const initial_state& start = {}) {
  std::vector<stage_record> out;
  out.push_back(run_start(sm, st, opt, start, monitor));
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
  int march_back = 1;    ///< coarse stable stages to back off before marching (`march` only)
  initial_state start{}; ///< how the unexcavated model (depth 0) is brought to equilibrium
  /// Checkpoint file ("" = none): written atomically after every finished stage; a search
  /// started with an existing checkpoint of the same model, settings and stepper type resumes
  /// from its last finished stage, bitwise as if never interrupted, and one of another search
  /// is refused. A finished search's checkpoint returns its result at once.
  std::string checkpoint;

  void validate() const {
    detail::require(march_back >= 0, "critical_depth_options.march_back", march_back,
                    "must be >= 0");
    detail::require_positive("critical depth step [m]", step);
    detail::require_positive("critical depth resolution [m]", resolution);
    detail::require_non_negative("critical depth max_depth [m]", max_depth);
    detail::require(monitor >= -1, "critical_depth_options.monitor", monitor,
                    "must be -1 (none) or a block index");
    start.validate();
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

/// A critical-depth search's model for its checkpoint: the model (io::fingerprint, state
/// included), what the excavation removes (the blocks in the region at 65 depths from 0 to the
/// deepest stage) and the blocks' section centroids.
template <class SM>
std::uint64_t search_fingerprint(const SM& sm, const critical_depth_options& o) {
  std::uint64_t h = io::fingerprint(sm.model);
  auto mix = [&h](const auto& v) { h = io::fnv1a(&v, sizeof(v), h); };
  const double deepest = deepest_stage(sm, o);
  mix(deepest);
  for (int k = 0; k <= 64; ++k) {
    const auto region = stage_region_at(sm, o, deepest * k / 64.0);
    for (std::size_t b = 0; b < sm.section_centroid.size(); ++b)
      if (region.contains(sm.section_centroid[b])) mix(b);
  }
  for (const auto& c : sm.section_centroid)
    mix(c);
  return h;
}

/// A critical-depth search's settings for its checkpoint: every search and relaxation setting
/// except the checkpoint path, then the stepper's (io::add_settings).
template <class Stepper>
io::run_settings search_settings(const critical_depth_options& o, const Stepper& st) {
  io::run_settings s;
  s.add("search.procedure", o.procedure.kind == excavation_procedure::horizontal_layer
                                ? "horizontal_layer"
                                : "vertical_column");
  s.add("search.final_depth", o.procedure.final_depth);
  s.add("search.step", o.step);
  s.add("search.resolution", o.resolution);
  s.add("search.max_depth", o.max_depth);
  s.add("search.monitor", o.monitor);
  s.add("search.refine", o.refine == critical_depth_options::march ? "march" : "bisect");
  s.add("search.march_back", o.march_back);
  s.add("search.initial_state", to_string(o.start.method));
  s.add("search.gravity_ramp_steps", o.start.ramp_steps);
  io::add_settings(s, "relax.", o.relax);
  io::add_settings(s, st);
  return s;
}

inline void put_point_states(io::byte_writer& w, const std::vector<set_point_state>& v) {
  w.put<std::uint64_t>(v.size());
  for (const auto& p : v) {
    w.put(p.material);
    w.put(p.name);
    w.put(p.points);
    w.put(p.broken);
    w.put(p.slipping);
  }
}

inline std::vector<set_point_state> get_point_states(io::byte_reader& r) {
  std::vector<set_point_state> v(r.get<std::uint64_t>());
  for (auto& p : v) {
    p.material = r.get<int>();
    p.name = r.get_string();
    p.points = r.get<int>();
    p.broken = r.get<int>();
    p.slipping = r.get<int>();
  }
  return v;
}

inline void put_result(io::byte_writer& w, const critical_depth_result& r) {
  w.put(r.found);
  w.put(r.depth);
  w.put(r.failed_depth);
  w.put(r.stages);
  w.put(r.steps);
  w.put(r.wall_seconds);
  w.put(r.reason);
  w.put<std::uint64_t>(r.history.size());
  for (const auto& s : r.history) {
    w.put(s.depth);
    w.put(s.removed);
    io::put_relax(w, s.relax);
    w.put(s.monitor_displacement);
    put_point_states(w, s.point_states);
  }
  io::put_relax(w, r.failure);
}

inline critical_depth_result get_result(io::byte_reader& r) {
  critical_depth_result x;
  x.found = r.get<bool>();
  x.depth = r.get<double>();
  x.failed_depth = r.get<double>();
  x.stages = r.get<int>();
  x.steps = r.get<long>();
  x.wall_seconds = r.get<double>();
  x.reason = r.get_string();
  x.history.resize(r.get<std::uint64_t>());
  for (auto& s : x.history) {
    s.depth = r.get<double>();
    s.removed = r.get<int>();
    s.relax = io::get_relax(r);
    s.monitor_displacement = r.get<double>();
    s.point_states = get_point_states(r);
  }
  x.failure = io::get_relax(r);
  return x;
}

} // namespace detail

/// The stages a search runs when its first failure closes the bracket (for a progress line's
/// "stage k of n", not a limit): depth 0, the coarse stages to the deepest stage, and one
/// bracket's refinement (a march: (march_back + 1) step / resolution stages from the oldest kept
/// stable state; a bisection: log2(step / resolution)). A march that holds where the coarse
/// stage failed marches on and runs more.
template <class SM> int search_stage_estimate(const SM& sm, const critical_depth_options& opt) {
  opt.validate();
  const double deepest = detail::deepest_stage(sm, opt);
  const double top = opt.max_depth > 0 ? std::min(opt.max_depth, deepest) : deepest;
  const double coarse = std::ceil(top / opt.step - 1e-9);
  double refine = 0;
  if (opt.step > opt.resolution + 1e-9)
    refine = opt.refine == critical_depth_options::march
                 ? std::ceil((opt.march_back + 1) * opt.step / opt.resolution - 1e-9)
                 : std::ceil(std::log2(opt.step / opt.resolution) - 1e-9);
  return static_cast<int>(std::min(1 + coarse + refine, 3 * max_excavation_stages));
}

/// Excavates stage by stage until the first stage that is not stable, then refines the bracket
/// [last stable, first failed] until it is no wider than the resolution: by bisection, each
/// trial restarting from the last stable state, or by marching (critical_depth_options::refine).
/// A stage that removes no block is stable by construction. `observe` (no_stage_observer's
/// contract) sees every stage the search runs, at its end state, in the order run (a resumed
/// search: the stages run after the checkpoint); it cannot change the search.
template <class SM, class Stepper, class Observer = no_stage_observer>
critical_depth_result find_critical_depth(SM& sm, Stepper& st,
                                          const critical_depth_options& opt = {},
                                          Observer&& observe = Observer{}) {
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
  const auto& model = sm.model; // what the observer sees
  auto record = [&](stage_record r) {
    res.steps += r.relax.steps;
    ++res.stages;
    res.history.push_back(std::move(r));
    detail::report_stage(observe, res.history.back(), model);
    return res.history.back().relax.verdict == verdict::stable;
  };
  auto stage = [&](double depth) {
    detail::announce_stage(observe, depth);
    return run_stage(sm, st, depth, detail::stage_region_at(sm, opt, depth), opt.relax,
                     opt.monitor);
  };
  double stable = 0.0, failed = -1.0, march_from = 0.0, wall_before = 0.0;
  using state_type = decltype(sm.model.save());
  using space_type = typename std::decay_t<decltype(sm.model)>::space;
  using scalar_type = typename std::decay_t<decltype(sm.model)>::scalar;
  state_type saved;
  // The last march_back + 1 stable coarse states, oldest first (march only).
  std::vector<std::pair<double, state_type>> recent;
  // Where the search stands after its last finished stage: a checkpoint resumes there.
  enum phase_type : int { coarse, coarse_done, marching, march_done, bisecting, finished };
  phase_type phase = coarse;
  const std::uint64_t print = opt.checkpoint.empty() ? 0 : detail::search_fingerprint(sm, opt);
  const io::run_settings settings =
      opt.checkpoint.empty() ? io::run_settings{} : detail::search_settings(opt, st);
  auto finish = [&]() {
    res.wall_seconds =
        wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  };
  auto checkpoint = [&](phase_type p) {
    phase = p;
    if (opt.checkpoint.empty()) return;
    io::byte_writer w;
    w.put(static_cast<int>(phase));
    w.put(stable);
    w.put(failed);
    w.put(march_from);
    detail::put_result(w, finish());
    io::put_state(w, sm.model.save());
    io::put_state(w, saved);
    w.put<std::uint64_t>(recent.size());
    for (const auto& [depth, state] : recent) {
      w.put(depth);
      io::put_state(w, state);
    }
    io::write_checkpoint(opt.checkpoint, "critical_depth", settings, print, w.bytes());
  };
  bool resumed = false;
  if (!opt.checkpoint.empty())
    if (const auto payload =
            io::read_checkpoint(opt.checkpoint, "critical_depth", settings, print)) {
      io::byte_reader r(*payload, opt.checkpoint);
      const int p = r.get<int>();
      if (p < coarse || p > finished) r.corrupt();
      phase = static_cast<phase_type>(p);
      stable = r.get<double>();
      failed = r.get<double>();
      march_from = r.get<double>();
      res = detail::get_result(r);
      wall_before = res.wall_seconds;
      sm.model.restore(io::get_state<space_type, scalar_type>(r));
      saved = io::get_state<space_type, scalar_type>(r);
      recent.resize(r.get<std::uint64_t>());
      for (auto& [depth, state] : recent) {
        depth = r.get<double>();
        state = io::get_state<space_type, scalar_type>(r);
      }
      if (!r.done()) r.corrupt();
      resumed = true;
    }
  if (!resumed) {
    // The unexcavated slope must stand under its own weight. For horizontal layers the whole
    // front wedge ahead of the final face starts in place: depth 0 means no layer removed yet.
    detail::announce_stage(observe, 0.0);
    if (!record(run_start(sm, st, opt.relax, opt.start, opt.monitor))) {
      res.failure = res.history.back().relax;
      const bool undecided = res.failure.verdict == verdict::undecided;
      res.found = !undecided;
      res.reason = undecided ? "the unexcavated slope did not reach equilibrium within the step "
                               "budget (undecided): raise relax.max_steps or the tolerance"
                             : "the slope fails under its own weight before any excavation";
      checkpoint(finished);
      return finish();
    }
    saved = sm.model.save();
    recent = {{0.0, saved}};
    checkpoint(coarse);
  }
  if (phase == finished) return finish();
  // Coarse stages at most `resolution` apart are already the progressive excavation that the
  // march would retrace: rerunning march_back + 1 of them from a saved state would repeat the
  // same stages to the same verdicts (the stepper is deterministic), so there is no march.
  const bool march_refine =
      opt.refine == critical_depth_options::march && opt.step > opt.resolution + 1e-9;
  // Stages every `by` from the current (stable) state at depth `stable` until the first that is
  // not stable (sets `failed`) or the deepest stage, then the phase is `done`; with
  // `keep_recent`, stable states go to `recent` too.
  auto advance = [&](double by, bool keep_recent, phase_type done) {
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
        checkpoint(done);
        return;
      }
      checkpoint(d >= top ? done : phase);
      if (d >= top) return;
    }
  };
  if (phase == coarse) advance(opt.step, march_refine, coarse_done);
  if (phase == coarse_done) {
    if (failed < 0) {
      res.depth = stable;
      res.failed_depth = stable;
      res.reason = "no failure up to the deepest stage (" + std::to_string(top) + " m)";
      checkpoint(finished);
      return finish();
    }
    phase = bisecting;
    if (march_refine && failed - recent.front().first > opt.resolution + 1e-9) {
      // From the oldest kept stable state, stages every `resolution` until the first that is
      // not stable; one that holds where the coarse stage failed (another path) marches on.
      stable = recent.front().first;
      sm.model.restore(recent.front().second);
      saved = recent.front().second;
      march_from = stable;
      phase = marching;
    }
  }
  if (phase == marching) advance(opt.resolution, false, march_done);
  if (phase == march_done) {
    if (failed < 0) {
      res.depth = stable;
      res.failed_depth = stable;
      res.reason = "no failure up to the deepest stage (" + std::to_string(top) +
                   " m) when marching from " + std::to_string(march_from) + " m";
      checkpoint(finished);
      return finish();
    }
    phase = bisecting;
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
    checkpoint(bisecting);
  }
  sm.model.restore(saved);
  res.found = true;
  res.depth = stable;
  res.failed_depth = failed;
  res.reason = std::string(res.failure.verdict == verdict::undecided
                               ? "first stage not shown stable (undecided, counted as failed): "
                               : "first failed stage: ") +
               res.failure.reason;
  checkpoint(finished);
  return finish();
}

} // namespace fdem
