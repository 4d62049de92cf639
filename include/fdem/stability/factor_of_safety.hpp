// Factor of safety by strength reduction (as 3DEC, UDEC and FLAC compute it): from one
// equilibrium state, trials with the strengths divided by F (c / F, tan(phi) / F and, by
// default, sigma_t / F), each restarting from the same state, until the F at which the model just
// fails is bracketed to a tolerance. The model's own materials are never changed for good. With
// a checkpoint file every finished trial is kept, and a killed search resumes after it.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/relax.hpp"
#include "fdem/io/checkpoint_file.hpp"
#include "fdem/model/model.hpp"
#include "fdem/parallel/openmp.hpp"
#include "fdem/sweep/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <string>
#include <utility>
#include <vector>

namespace fdem {

/// Settings of a strength-reduction search.
struct fos_options {
  double tolerance = 0.01; ///< stop when [stable F, failed F] is at most this wide
  double start = 1.0;      ///< first trial: the state's own strengths
  /// Bracketing: each trial F is the last one times this (1.5 takes 11 trials to 0.01 for F in
  /// [1, 1.5], where 2 takes 13).
  double expansion = 1.5;
  double max_factor = 64;       ///< no failure up to this F: reported as not found
  double min_factor = 1.0 / 64; ///< the state fails at `start`: search down to this F
  /// F values tried per round: k-section of the bracket (k = 1 is bisection). The trials of a
  /// round are independent and run on separate threads when the search runs across trials; the
  /// result depends on k, never on the thread count.
  int trials_per_round = 2;
  /// Divide the tensile strength by F too (3DEC's and FLAC's strength reduction do by default;
  /// docs/MODEL_CHOICES.md has the measured effect of keeping it).
  bool reduce_tensile = true;
  /// Model material indices whose strength is reduced; empty = every material.
  std::vector<int> materials;
  relax_options relax{}; ///< each trial's relaxation (its verdict decides the trial)
  /// across: the trials of a round on separate threads, each on its own copy of the model and
  /// stepping serially; inside: one after the other with every thread in the stepper; automatic:
  /// across when a round has at least as many trials as there are threads.
  sweep::parallelism parallel = sweep::parallelism::automatic;
  /// Checkpoint file ("" = none): every finished trial is written to it atomically. A search
  /// started with an existing checkpoint of the same model, state, settings and stepper resumes
  /// after its last finished trial, bitwise as if never interrupted (only wall times differ; the
  /// thread count and `parallel` may differ), and one of another search is refused naming what
  /// differs. A finished search's checkpoint returns its result at once.
  std::string checkpoint;

  void validate() const {
    detail::require(std::isfinite(tolerance) && tolerance > 0, "fos_options.tolerance", tolerance,
                    "must be > 0");
    detail::require(std::isfinite(start) && start > 0, "fos_options.start", start, "must be > 0");
    detail::require(std::isfinite(expansion) && expansion > 1, "fos_options.expansion", expansion,
                    "must be > 1");
    detail::require(std::isfinite(max_factor) && max_factor > start, "fos_options.max_factor",
                    max_factor, "must be finite and > fos_options.start");
    detail::require(min_factor > 0 && min_factor < start, "fos_options.min_factor", min_factor,
                    "must be in (0, fos_options.start)");
    detail::require(trials_per_round >= 1 && trials_per_round <= 64, "fos_options.trials_per_round",
                    trials_per_round, "must be in [1, 64]");
    relax.validate();
  }
};

/// One trial: the factor its strengths were divided by and what its relaxation found.
struct fos_trial {
  double factor = 0;
  fdem::verdict verdict = verdict::undecided;
  int round = 0;
  long steps = 0;
  double max_displacement = 0; ///< [m] since the trial began
  double wall_seconds = 0;
  std::string reason;
};

/// The factor of safety and how it was found.
struct fos_result {
  bool found = false; ///< bracketed: a stable and a failed F within [min_factor, max_factor]
  double fos = NAN;   ///< the middle of [stable_factor, failed_factor]
  double stable_factor = NAN; ///< the largest F found stable
  double failed_factor = NAN; ///< the smallest F found failed (undecided counts as failed)
  int trials = 0;
  int rounds = 0;
  long steps = 0;
  double wall_seconds = 0;
  sweep::parallelism mode = sweep::parallelism::inside_points;
  std::string reason;
  std::vector<fos_trial> history; ///< every trial, in round order and ascending F in a round
  /// The failed trial at failed_factor, with its mechanism: the moving blocks (relax()'s, or
  /// those past a tenth of the trial's largest displacement when it failed before any block
  /// moved that far) and the slipping points, as indices of the model.
  relax_result failure;
};

/// A material with its strength divided by `factor` (c, tan(phi), and sigma_t if asked).
inline joint_material reduced_strength(joint_material m, double factor, bool reduce_tensile) {
  detail::require(std::isfinite(factor) && factor > 0, "strength reduction factor", factor,
                  "must be > 0");
  m.cohesion /= factor;
  m.friction_angle = std::atan(std::tan(m.friction_angle) / factor);
  if (reduce_tensile) m.tensile_strength /= factor;
  return m;
}

namespace detail {

/// Restores a model's materials and state when it goes out of scope (also on an exception).
template <class Model> class material_guard {
public:
  material_guard(Model& m, const model_state<typename Model::space, typename Model::scalar>& state)
      : m_(m), state_(state), saved_(m.materials()) {}
  ~material_guard() {
    for (std::size_t k = 0; k < saved_.size(); ++k)
      m_.set_material(static_cast<int>(k), saved_[k]);
    m_.restore(state_);
  }
  material_guard(const material_guard&) = delete;
  material_guard& operator=(const material_guard&) = delete;

private:
  Model& m_;
  const model_state<typename Model::space, typename Model::scalar>& state_;
  std::vector<joint_material> saved_;
};

/// A strength-reduction search's settings for its checkpoint: every fos and relaxation setting
/// except the checkpoint path and the parallelism (neither changes a trial), then the stepper's.
template <class Stepper>
io::run_settings fos_settings(const fos_options& o, const std::vector<int>& reduced,
                              const Stepper& st) {
  io::run_settings s;
  s.add("fos.tolerance", o.tolerance);
  s.add("fos.start", o.start);
  s.add("fos.expansion", o.expansion);
  s.add("fos.max_factor", o.max_factor);
  s.add("fos.min_factor", o.min_factor);
  s.add("fos.trials_per_round", o.trials_per_round);
  s.add("fos.reduce_tensile", o.reduce_tensile);
  std::string materials;
  for (const int k : reduced)
    materials += (materials.empty() ? "" : ",") + std::to_string(k);
  s.add("fos.materials", materials);
  io::add_settings(s, "relax.", o.relax);
  io::add_settings(s, st);
  return s;
}

/// One trial on `m`: the state, the reduced strengths on top of `base`, a fresh stage, relax.
template <class Model, class Stepper>
relax_result fos_trial_run(Model& m, Stepper stepper,
                           const model_state<typename Model::space, typename Model::scalar>& state,
                           const std::vector<joint_material>& base, const std::vector<int>& reduced,
                           double factor, const fos_options& opt) {
  m.restore(state);
  for (const int k : reduced)
    m.set_material(k,
                   reduced_strength(base[static_cast<std::size_t>(k)], factor, opt.reduce_tensile));
  m.begin_stage();
  relax_result r = relax(stepper, m, opt.relax);
  // A trial just above the threshold fails by its rising kinetic energy before any block has
  // moved relax()'s absolute `moving` distance: its mechanism is then the blocks that moved more
  // than a tenth of the trial's largest displacement.
  if (r.verdict != verdict::stable && r.moving_blocks.empty() && r.max_displacement > 0)
    for (int b : m.free_blocks())
      if (m.stage_displacement(b).norm() > 0.1 * r.max_displacement) r.moving_blocks.push_back(b);
  return r;
}

} // namespace detail

/// The factor of safety of `m` in `state` (an equilibrium, e.g. a stage's model::save()) by
/// strength reduction: trials at F = start, start * expansion, ... until one fails (or down from
/// start if that fails), then k-section of [stable F, failed F] until it is no wider than the
/// tolerance. Each trial restarts from `state` with a copy of `stepper`. On return `m` holds
/// `state` and its own materials, also after an exception.
template <class Space, class T, class Stepper>
fos_result factor_of_safety(model<Space, T>& m, const Stepper& stepper,
                            const model_state<Space, T>& state, const fos_options& opt = {}) {
  opt.validate();
  const int nm = static_cast<int>(m.materials().size());
  std::vector<int> reduced = opt.materials;
  if (reduced.empty())
    for (int k = 0; k < nm; ++k)
      reduced.push_back(k);
  for (const int k : reduced)
    detail::require(k >= 0 && k < nm, "fos_options.materials entry", k,
                    "must be a material index of the model");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<joint_material> base = m.materials();
  const int threads = parallel::max_threads();
  const std::size_t k = static_cast<std::size_t>(opt.trials_per_round);
  fos_result res;
  res.mode = sweep::choose_parallelism(opt.parallel, k, threads);
  if (threads < 2) res.mode = sweep::parallelism::inside_points;
  detail::material_guard<model<Space, T>> guard(m, state);

  // The checkpoint: the trials finished so far, by factor. The search is replayed from the
  // start and takes a finished trial's result from it instead of relaxing again; its factors
  // are computed the same way, so they match bitwise.
  std::vector<std::pair<double, relax_result>> done_trials;
  double wall_before = 0;
  io::run_settings settings;
  std::uint64_t print = 0;
  if (!opt.checkpoint.empty()) {
    settings = detail::fos_settings(opt, reduced, stepper);
    m.restore(state);
    print = io::fingerprint(m);
    if (const auto payload =
            io::read_checkpoint(opt.checkpoint, "factor_of_safety", settings, print)) {
      io::byte_reader r(*payload, opt.checkpoint);
      wall_before = r.get<double>();
      done_trials.resize(r.get<std::uint64_t>());
      for (auto& [factor, relaxed] : done_trials) {
        factor = r.get<double>();
        relaxed = io::get_relax(r);
      }
      if (!r.done()) r.corrupt();
    }
  }
  auto elapsed = [&]() {
    return wall_before +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // Records a trial just run and rewrites the checkpoint (one thread at a time).
  auto keep = [&](double factor, const relax_result& r) {
    if (opt.checkpoint.empty()) return;
    done_trials.emplace_back(factor, r);
    io::byte_writer w;
    w.put(elapsed());
    w.put<std::uint64_t>(done_trials.size());
    for (const auto& [f, relaxed] : done_trials) {
      w.put(f);
      io::put_relax(w, relaxed);
    }
    io::write_checkpoint(opt.checkpoint, "factor_of_safety", settings, print, w.bytes());
  };
  auto keep_noexcept = [&](double factor, const relax_result& r) -> std::exception_ptr {
    try {
      keep(factor, r);
    } catch (...) {
      return std::current_exception(); // never out of a critical section
    }
    return nullptr;
  };
  // The trials of `factors` not in the checkpoint, with the others' results put in `out`.
  auto to_run = [&](const std::vector<double>& factors, std::vector<relax_result>& out) {
    std::vector<std::size_t> pending;
    for (std::size_t q = 0; q < factors.size(); ++q) {
      const auto it = std::find_if(done_trials.begin(), done_trials.end(),
                                   [&](const auto& f) { return f.first == factors[q]; });
      if (it != done_trials.end())
        out[q] = it->second;
      else
        pending.push_back(q);
    }
    return pending;
  };
  // Across: one model copy per thread (made once), each trial stepping on one thread.
  std::vector<model<Space, T>> copies;
  if (res.mode == sweep::parallelism::across_points)
    copies.assign(static_cast<std::size_t>(std::min<int>(threads, opt.trials_per_round + 1)), m);

  // Runs the trials at `factors` (ascending) as one round; returns their verdicts.
  std::vector<relax_result> closing; // the failed trial that sets failed_factor
  auto round = [&](const std::vector<double>& factors) {
    ++res.rounds;
    std::vector<relax_result> out(factors.size());
    const std::vector<std::size_t> pending = to_run(factors, out);
    std::vector<std::exception_ptr> errors(factors.size());
    if (res.mode == sweep::parallelism::across_points) {
      const long n = static_cast<long>(pending.size());
      const int team = static_cast<int>(copies.size());
      FDEM_OMP(parallel for schedule(dynamic, 1) num_threads(team))
      for (long i = 0; i < n; ++i) {
        const auto q = pending[static_cast<std::size_t>(i)];
        parallel::set_threads(1); // the copy steps on this thread only (no nested team)
        try {
          out[q] = detail::fos_trial_run(copies[static_cast<std::size_t>(parallel::thread_id())],
                                         stepper, state, base, reduced, factors[q], opt);
        } catch (...) {
          errors[q] = std::current_exception(); // never out of the parallel region
        }
        if (!errors[q]) {
          FDEM_OMP(critical(fdem_fos_checkpoint))
          errors[q] = keep_noexcept(factors[q], out[q]);
        }
      }
      for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
    } else {
      for (const std::size_t q : pending) {
        out[q] = detail::fos_trial_run(m, stepper, state, base, reduced, factors[q], opt);
        keep(factors[q], out[q]);
      }
    }
    for (std::size_t q = 0; q < factors.size(); ++q) {
      const auto& r = out[q];
      res.history.push_back({factors[q], r.verdict, res.rounds, r.steps, r.max_displacement,
                             r.wall_seconds, r.reason});
      res.steps += r.steps;
      ++res.trials;
    }
    return out;
  };
  double lo = NAN, hi = NAN; // largest stable, smallest failed
  // Takes a round's verdicts: hi = the smallest failed F, lo = the largest stable F below it
  // (stability need not be monotonic in F; the bracket is the lowest change of verdict).
  auto take = [&](const std::vector<double>& factors, std::vector<relax_result>& out) {
    for (std::size_t q = 0; q < factors.size(); ++q)
      if (out[q].verdict != verdict::stable) {
        if (std::isnan(hi) || factors[q] < hi) {
          hi = factors[q];
          res.failure = std::move(out[q]);
        }
        break;
      }
    for (std::size_t q = 0; q < factors.size(); ++q)
      if (out[q].verdict == verdict::stable && (std::isnan(hi) || factors[q] < hi) &&
          (std::isnan(lo) || factors[q] > lo))
        lo = factors[q];
  };
  auto finish = [&](const std::string& why) {
    res.stable_factor = lo;
    res.failed_factor = hi;
    res.found = !std::isnan(lo) && !std::isnan(hi);
    if (res.found) res.fos = 0.5 * (lo + hi);
    res.reason = why;
    res.wall_seconds = elapsed();
    return res;
  };

  // Bracketing upward: the first round also checks the state itself at `start`.
  double next = opt.start;
  while (std::isnan(hi)) {
    std::vector<double> f;
    const std::size_t want = res.rounds == 0 ? k + 1 : k;
    while (f.size() < want && next <= opt.max_factor * (1 + 1e-12)) {
      f.push_back(next);
      next *= opt.expansion;
    }
    if (f.empty())
      return finish("no failure up to F = " + std::to_string(opt.max_factor) +
                    " (fos_options.max_factor)");
    auto out = round(f);
    take(f, out);
  }
  // Bracketing downward: the state fails at `start` (it is not an equilibrium of its strengths).
  next = opt.start / opt.expansion;
  while (std::isnan(lo)) {
    std::vector<double> f;
    while (f.size() < k && next >= opt.min_factor * (1 - 1e-12)) {
      f.insert(f.begin(), next);
      next /= opt.expansion;
    }
    if (f.empty())
      return finish("fails even at F = " + std::to_string(opt.min_factor) +
                    " (fos_options.min_factor): the state is not an equilibrium");
    auto out = round(f);
    take(f, out);
  }
  // k-section: k equally spaced trials inside the bracket per round.
  while (hi - lo > opt.tolerance * (1 + 1e-9)) {
    std::vector<double> f;
    for (std::size_t q = 1; q <= k; ++q)
      f.push_back(lo + (hi - lo) * static_cast<double>(q) / static_cast<double>(k + 1));
    auto out = round(f);
    take(f, out);
  }
  return finish(std::string(res.failure.verdict == verdict::undecided
                                ? "smallest failed F undecided (counted as failed): "
                                : "smallest failed F: ") +
                res.failure.reason);
}

/// The factor of safety of `m` in its current state (see above).
template <class Space, class T, class Stepper>
fos_result factor_of_safety(model<Space, T>& m, const Stepper& stepper,
                            const fos_options& opt = {}) {
  const auto state = m.save();
  return factor_of_safety(m, stepper, state, opt);
}

} // namespace fdem
