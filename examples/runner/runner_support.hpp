// Shared plumbing of the `fdem` runner's subcommands: the options every subcommand has, exit
// codes, scene loading, the fixed list of compiled solver combinations and the dispatch onto
// them, the progress line on stderr, and the JSON summary and CSV results (written atomically).
// A new subcommand (cmd_<name>.hpp/.cpp) uses these and registers itself in main.cpp.
#pragma once

#include "../common/example_support.hpp"

#include "fdem/excavation/scene_search.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/io/scene_file.hpp"
#include "fdem/parallel/openmp.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/stability/factor_of_safety.hpp"
#include "fdem/version.hpp"
#if __has_include("fdem/io/vtk.hpp")
#include "fdem/io/vtk.hpp"
#define FDEM_RUNNER_HAS_VTK 1
#else
#define FDEM_RUNNER_HAS_VTK 0
#endif

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <unistd.h>
#include <utility>
#include <vector>

namespace runner {

/// Whether --vtk can write ParaView files (fdem/io/vtk.hpp is present).
constexpr bool vtk_available = FDEM_RUNNER_HAS_VTK != 0;

/// Exit codes of every subcommand.
enum exit_code : int {
  exit_ok = 0,        ///< the model reached an answer
  exit_no_answer = 1, ///< it ran but did not reach one (undecided stage, nothing failed)
  exit_bad_input = 2, ///< the scene or an option was refused; nothing was written
};

/// What the options every subcommand shares set, and the run's clock.
struct runner_context {
  std::string scene_path;
  std::string out; ///< --out; default results/<scene name>
  std::string threads_text = "auto";
  bool quiet = false;
  bool vtk = false;
  std::string command_line; ///< echoed in the JSON summary
  example::stopwatch clock;
  int threads() const { return example::parse_threads(threads_text); }
};

/// Adds SCENE and --out, --threads, --quiet, --vtk to a subcommand.
inline void add_common_options(CLI::App& cmd, runner_context& ctx) {
  cmd.add_option("scene", ctx.scene_path, "scene file (TOML, docs/SCENES.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd.add_option("--out", ctx.out, "directory of the results (default results/<scene name>)");
  cmd.add_option("--threads", ctx.threads_text, "OpenMP threads: N >= 1, or auto (every core)")
      ->check(example::thread_count());
  cmd.add_flag("--quiet", ctx.quiet, "no progress line and no report on stderr");
  cmd.add_flag("--vtk", ctx.vtk, "also write ParaView files (DIR/vtk)");
}

// ---- scenes
// --------------------------------------------------------------------------------------

/// Reads the scene file; throws fdem::io::scene_file_error (bad input) naming what is wrong.
inline fdem::io::scene_document load_scene(runner_context& ctx) {
  auto doc = fdem::io::parse_scene_file(ctx.scene_path);
  fdem::validate(doc.scene);
  if (ctx.vtk && !vtk_available)
    throw fdem::invalid_parameter("fdem: --vtk: this fdem was built without fdem/io/vtk.hpp");
  if (ctx.out.empty()) ctx.out = "results/" + doc.scene.name;
  fdem::parallel::set_threads(ctx.threads());
  return doc;
}

// ---- compiled combinations
// ------------------------------------------------------------------------

/// Type tag.
template <class T> struct tag { using type = T; };

/// One compiled (law, damping) stepper; each runs in plane strain and 3D, in double, with any of
/// the lump rules (corner, gauss, centre: they only change how the model is built).
struct combination {
  fdem::solver_spec::law_type law;
  fdem::solver_spec::damping_type damping;
  const char* law_name;
  const char* damping_name;
};

/// The fixed list (as LIGGGHTS lists its pair-model combinations): a scene asking for another
/// is refused with this list.
inline const std::vector<combination>& compiled_combinations() {
  using s = fdem::solver_spec;
  static const std::vector<combination> list{
      {s::mohr_coulomb, s::local, "mohr_coulomb", "local"},
      {s::mohr_coulomb, s::kinetic, "mohr_coulomb", "kinetic"},
      {s::mohr_coulomb, s::viscous, "mohr_coulomb", "viscous"},
      {s::mohr_coulomb, s::adaptive, "mohr_coulomb", "adaptive"},
      {s::elastic, s::local, "elastic", "local"},
  };
  return list;
}

inline const char* lump_rule_name(fdem::solver_spec::lump_type r) {
  return r == fdem::solver_spec::corner  ? "corner"
         : r == fdem::solver_spec::gauss ? "gauss"
                                         : "centre";
}
inline const char* damping_name(fdem::solver_spec::damping_type d) {
  const char* names[] = {"local", "kinetic", "viscous", "none", "adaptive"};
  return names[static_cast<int>(d)];
}
inline const char* law_name(fdem::solver_spec::law_type l) {
  return l == fdem::solver_spec::mohr_coulomb ? "mohr_coulomb" : "elastic";
}

/// "plane_strain / mohr_coulomb / local / corner / double": what a scene runs.
inline std::string combination_text(const fdem::scene& s) {
  return std::string(fdem::runs_plane_strain(s) ? "plane_strain" : "3d") + " / " +
         law_name(s.solver.law) + " / " + damping_name(s.solver.damping) + " / " +
         lump_rule_name(s.solver.lump_rule) + " / double";
}

/// The compiled list as text, for --help and refusals.
inline std::string combinations_list() {
  std::string out;
  for (const auto& c : compiled_combinations())
    out += std::string(out.empty() ? "" : ", ") + c.law_name + "/" + c.damping_name;
  return "{" + out + "} x {corner, gauss, centre} x {plane_strain, 3d}, double";
}

/// Calls `f(tag<Space>{}, tag<Law>{}, tag<Damping>{})` with the compiled combination the
/// scene asks for; throws fdem::invalid_parameter for a combination that is not compiled.
template <class F> decltype(auto) dispatch(const fdem::scene& s, F&& f) {
  using sp = fdem::solver_spec;
  const bool ps = fdem::runs_plane_strain(s);
  auto in_space = [&](auto law, auto damping) -> decltype(auto) {
    if (ps) return f(tag<fdem::plane_strain>{}, law, damping);
    return f(tag<fdem::space_3d>{}, law, damping);
  };
  if (s.solver.law == sp::mohr_coulomb && s.solver.damping == sp::local)
    return in_space(tag<fdem::mohr_coulomb_law>{}, tag<fdem::local_damping>{});
  if (s.solver.law == sp::mohr_coulomb && s.solver.damping == sp::kinetic)
    return in_space(tag<fdem::mohr_coulomb_law>{}, tag<fdem::kinetic_damping>{});
  if (s.solver.law == sp::mohr_coulomb && s.solver.damping == sp::viscous)
    return in_space(tag<fdem::mohr_coulomb_law>{}, tag<fdem::viscous_damping>{});
  if (s.solver.law == sp::mohr_coulomb && s.solver.damping == sp::adaptive)
    return in_space(tag<fdem::mohr_coulomb_law>{}, tag<fdem::adaptive_damping>{});
  if (s.solver.law == sp::elastic && s.solver.damping == sp::local)
    return in_space(tag<fdem::linear_elastic_law>{}, tag<fdem::local_damping>{});
  throw fdem::invalid_parameter(
      std::string("fdem: solver law = ") + law_name(s.solver.law) +
      ", damping = " + damping_name(s.solver.damping) +
      " is not compiled into this runner; compiled: " + combinations_list());
}

/// Each reinforcement link's forces and state at the end of every stage run (a process runs one
/// subcommand, so one log): reinforcement.csv and the summary's "reinforcement".
struct reinforcement_log {
  example::csv rows{"order,depth_m,verdict,element,link,kind,joint_set,distance_m,y_m,z_m,"
                    "axial_force_kn,shear_force_kn,state"};
  int stages = 0, links = 0;
  std::vector<std::string> set_names; ///< per material: the joint set's name, then intact rock
  std::vector<std::string> last;      ///< per element of the last stage: "name: state, max |N| kN"

  std::string set_name(int material) const {
    return material >= 0 && material < static_cast<int>(set_names.size())
               ? set_names[static_cast<std::size_t>(material)]
               : "material " + std::to_string(material);
  }
  /// Names the scene's materials: its sets in order, then the intact rock.
  void name_sets(const fdem::scene& s) {
    set_names.clear();
    for (const auto& j : s.sets)
      set_names.push_back(j.name);
    set_names.push_back("intact rock");
  }
  template <class Model> void record(const fdem::stage_record& r, const Model& m) {
    if (m.num_links() == 0) return;
    ++stages;
    links = m.num_links();
    last.assign(static_cast<std::size_t>(m.num_reinforcement()), "");
    std::vector<double> peak(static_cast<std::size_t>(m.num_reinforcement()), 0.0);
    std::vector<std::string> worst(static_cast<std::size_t>(m.num_reinforcement()), "elastic");
    for (int l = 0; l < m.num_links(); ++l) {
      const int e = m.link_element(l);
      const auto& el = m.reinforcement(e);
      const int joint = m.link_joint(l);
      const std::string set = joint >= 0 ? set_name(m.contact_material(joint)) : "-";
      const auto f = m.link_flags(l);
      const bool removed = !m.is_active(m.link_block_i(l)) || !m.is_active(m.link_block_j(l));
      const std::string state = removed                          ? "removed"
                                : (f & fdem::link_ruptured) != 0 ? "ruptured"
                                : (f & fdem::link_yielding) != 0 ? "yielding"
                                : (f & fdem::link_slack) != 0    ? "slack"
                                                                 : "elastic";
      double y = 0, z = 0;
      if constexpr (Model::D == 2) {
        y = m.link_position(l).x();
        z = m.link_position(l).y();
      }
      rows.row(stages, r.depth, fdem::to_string(r.relax.verdict), el.name, l,
               m.link_type(l) == fdem::link_kind::tendon ? "tendon" : "crossing", set,
               m.link_distance(l), y, z, m.link_axial_force(l) / 1e3, m.link_shear_force(l) / 1e3,
               state);
      const auto ue = static_cast<std::size_t>(e);
      peak[ue] = std::max(peak[ue], std::abs(m.link_axial_force(l)) / 1e3);
      if (state == "ruptured" || (state == "yielding" && worst[ue] != "ruptured"))
        worst[ue] = state;
    }
    for (std::size_t e = 0; e < last.size(); ++e) {
      std::ostringstream os;
      os << m.reinforcement(static_cast<int>(e)).name << ": " << worst[e] << ", max |N| "
         << std::setprecision(4) << peak[e] << " kN";
      last[e] = os.str();
    }
  }
};
inline reinforcement_log& bolt_log() {
  static reinforcement_log log;
  return log;
}

/// The scene's model in Space, built with the scene's lump rule, density-scaled if asked.
template <class Space> fdem::prepared_scene<Space> prepare(const fdem::scene& s) {
  bolt_log().name_sets(s);
  switch (s.solver.lump_rule) {
  case fdem::solver_spec::gauss:
    return fdem::prepare_scene<Space>(s, fdem::gauss_rule{});
  case fdem::solver_spec::centre:
    return fdem::prepare_scene<Space>(s, fdem::centre_rule{});
  default:
    return fdem::prepare_scene<Space>(s, fdem::corner_rule{});
  }
}

// ---- progress
// ------------------------------------------------------------------------------------

/// The progress line on stderr of a staged run: stage k of n, its depth, its steps (and the run's),
/// the unbalanced-force ratio at the last check, elapsed time and ETA. Shown once the run has
/// taken a second; on a terminal one line refreshed in place at most twice a second, otherwise
/// (a log, a pipe) one line per finished stage; nothing with --quiet. The ETA is the mean wall
/// time of the stages finished so far times the stages left, less the time the current stage has
/// run (stages differ: a failing one runs to its failure distance, so it is a rough figure).
/// n is the plan's stage count, or for a search its estimate (search_stage_estimate: the
/// coarse stages to the deepest depth and one bracket's refinement), shown as "~n"; a search
/// that stops early beats its ETA.
class progress_line {
public:
  /// FDEM_PROGRESS_AFTER_S (seconds >= 0, default 1) moves the one-second threshold (tests: 0).
  explicit progress_line(bool quiet)
      : quiet_(quiet), tty_(::isatty(2) != 0), after_(threshold_from_environment()) {}
  /// The stages the run will take (`estimated`: a search's estimate, not a count).
  void plan(int stages, bool estimated) {
    stages_ = stages;
    estimated_ = estimated;
  }
  /// A stage at `depth` [m] begins.
  void stage_starts(double depth) {
    ++stage_;
    depth_ = depth;
    stage_steps_ = 0;
    ratio_ = NAN;
    if (stage_ == 1) first_began_ = clock_.seconds();
  }
  /// Whether a refresh is due now (the caller then computes the ratio and calls stepped()).
  bool due() const {
    if (quiet_ || !tty_) return false;
    const double t = clock_.seconds();
    return t >= after_ && t - last_ >= 0.5;
  }
  /// `n` steps more of the current stage; `ratio` the force ratio now (NaN: not computed).
  void stepped(long n, double ratio) {
    stage_steps_ += n;
    total_steps_ += n;
    if (std::isfinite(ratio)) ratio_ = ratio;
    if (due()) show(text(), false);
  }
  /// The stage just finished with `r` (its verdict and final force ratio).
  void stage_ends(const fdem::stage_record& r) {
    ratio_ = r.relax.ratio;
    ++finished_;
    finished_seconds_ = clock_.seconds();
    if (quiet_ || finished_seconds_ < after_) return;
    if (tty_)
      show(text(), false);
    else
      show(text() + ": " + fdem::to_string(r.relax.verdict), true);
  }
  /// Ends the line (before other output on stderr).
  void finish() {
    if (shown_ && tty_) std::cerr << "\n";
    shown_ = false;
  }
  double seconds() const { return clock_.seconds(); }
  /// What the line says now (without the elapsed time and ETA when `clock` is false: tests).
  std::string text(bool clock = true) const {
    std::ostringstream os;
    os << "stage " << stage_;
    if (stages_ > 0) os << " of " << (estimated_ ? "~" : "") << stages_;
    if (std::isfinite(depth_)) os << ", depth " << depth_ << " m";
    os << ", steps " << stage_steps_ << " (total " << total_steps_ << ")";
    if (std::isfinite(ratio_)) os << ", force ratio " << std::setprecision(2) << ratio_;
    if (!clock) return os.str();
    os.setf(std::ios::fixed);
    const double t = clock_.seconds();
    os << std::setprecision(1) << ", elapsed " << t << " s";
    if (stages_ > 0 && finished_ > 0) {
      const double per = (finished_seconds_ - first_began_) / finished_;
      const int left = std::max(stages_ - finished_, stage_ > finished_ ? 1 : 0);
      os << std::setprecision(0) << ", ETA " << std::max(0.0, per * left - (t - finished_seconds_))
         << " s";
    }
    return os.str();
  }

private:
  static double threshold_from_environment() {
    const char* text = std::getenv("FDEM_PROGRESS_AFTER_S");
    if (!text) return 1.0;
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end != '\0' || !std::isfinite(v) || v < 0)
      throw fdem::invalid_parameter(std::string("fdem: FDEM_PROGRESS_AFTER_S = '") + text +
                                    "' is invalid: must be a number of seconds >= 0");
    return v;
  }
  void show(const std::string& line, bool new_line) {
    last_ = clock_.seconds();
    if (tty_ && !new_line)
      std::cerr << "\r" << line << "\033[K" << std::flush;
    else
      std::cerr << line << "\n";
    shown_ = tty_;
  }
  bool quiet_, tty_;
  double after_;
  bool shown_ = false, estimated_ = false;
  int stages_ = 0, stage_ = 0, finished_ = 0;
  double depth_ = NAN, ratio_ = NAN, last_ = -1e9, first_began_ = 0, finished_seconds_ = 0;
  long stage_steps_ = 0, total_steps_ = 0;
  example::stopwatch clock_;
};

/// The compiled stepper reporting its steps to a progress line (and, when the line is due, the
/// force ratio it would show); it steps exactly as the stepper it wraps.
template <class Law, class Damping>
class progress_stepper : public fdem::dynamic_relaxation<Law, Damping> {
  using base = fdem::dynamic_relaxation<Law, Damping>;

public:
  progress_stepper(base b, progress_line& line) : base(std::move(b)), line_(&line) {}
  template <class Model, class Hook = fdem::no_hook>
  void do_steps(Model& m, double dt, long n, Hook&& hook = {}, bool diagnose = false) {
    base::do_steps(m, dt, n, std::forward<Hook>(hook), diagnose);
    line_->stepped(n, diagnose && line_->due() ? ratio(m) : NAN);
  }

private:
  /// relax()'s unbalanced-force ratio without the moments: the worst free block's force over
  /// the mean free weight.
  template <class Model> double ratio(const Model& m) const {
    const auto& dg = this->diagnostics();
    double worst = 0;
    for (int b : m.free_blocks())
      worst = std::max(worst, static_cast<double>(dg[3 * static_cast<std::size_t>(b)]));
    const double ref = m.mean_free_weight();
    return ref > 0 ? std::sqrt(worst) / ref : NAN;
  }
  progress_line* line_;
};

#if FDEM_RUNNER_HAS_VTK
/// Writes the model's state as one ParaView stage (DIR/vtk/<name>_*.vtu|vtp, .pvd collections):
/// time = `depth`; a later stage at the same depth replaces that entry.
template <class Model>
void write_vtk_state(const runner_context& ctx, const std::string& name, const Model& m,
                     double depth, const std::string& label) {
  if (!ctx.vtk) return;
  static std::unique_ptr<fdem::io::vtk_writer> writer;
  if (!writer) {
    fdem::io::make_directories(ctx.out + "/vtk");
    writer = std::make_unique<fdem::io::vtk_writer>(ctx.out + "/vtk", name);
  }
  writer->write_stage(m, depth, label);
}
#else
template <class Model>
void write_vtk_state(const runner_context&, const std::string&, const Model&, double,
                     const std::string&) {}
#endif

/// The scene's [fos] table over the defaults (`tolerance`, if finite, overrides its own):
/// tolerance, trials_per_round, expansion, max_factor, reduce_tensile, reduce_intact.
inline fdem::fos_options read_fos_table(const fdem::io::scene_document& doc, double tolerance) {
  using range = fdem::io::value_range;
  auto r = doc.extension("fos");
  fdem::fos_options o;
  o.tolerance = r.number("tolerance", o.tolerance, range::open_closed(0.0, 1.0));
  o.trials_per_round = static_cast<int>(r.integer("trials_per_round", o.trials_per_round, 1, 64));
  o.expansion = r.number("expansion", o.expansion, {1.0, 10.0, true, false});
  o.max_factor = r.number("max_factor", o.max_factor, {1.0, 1e6, true, false});
  o.reduce_tensile = r.boolean("reduce_tensile", o.reduce_tensile);
  const bool reduce_intact = r.boolean("reduce_intact", true);
  r.finish();
  if (std::isfinite(tolerance)) o.tolerance = tolerance;
  if (!reduce_intact) {
    // General scenes put intact_rock after the sets' materials (tag = set count).
    const int sets = static_cast<int>(doc.scene.sets.size());
    for (int k = 0; k < sets; ++k)
      o.materials.push_back(k);
  }
  return o;
}

/// The stage observer of a scene run (fdem::no_stage_observer's contract): moves the progress
/// line from stage to stage and, with --vtk, writes each stage's end state as a ParaView step.
struct stage_reporter {
  const runner_context& ctx;
  progress_line& line;
  std::string name; ///< the scene's: the ParaView files' base name
  void stage_starts(double depth) { line.stage_starts(depth); }
  template <class Model> void operator()(const fdem::stage_record& r, const Model& m) {
    line.stage_ends(r);
    bolt_log().record(r, m);
    write_vtk_state(ctx, name, m, r.depth, fdem::to_string(r.relax.verdict));
  }
};

/// Runs a subcommand body, mapping exceptions to exit codes: bad input (a refused scene or
/// parameter) 2, anything else (an I/O error, a model that could not run) 1.
inline int guarded(const char* command, const std::function<int()>& body) {
  try {
    return body();
  } catch (const fdem::invalid_parameter& e) {
    std::cerr << "fdem " << command << ": " << e.what() << "\n";
    return exit_bad_input;
  } catch (const std::exception& e) {
    std::cerr << "fdem " << command << ": " << e.what() << "\n";
    return exit_no_answer;
  }
}

/// Registers `cmd`'s callback: load the scene, dispatch it onto its compiled combination and
/// call `body(doc, tag<Space>, tag<Law>, tag<Damping>)`, its exit code the subcommand's.
template <class Body>
void on_scene(CLI::App& cmd, runner_context& ctx, int& exit_status, const char* name, Body body) {
  cmd.callback([&ctx, &exit_status, name, body] {
    exit_status = guarded(name, [&] {
      const auto doc = load_scene(ctx);
      return dispatch(doc.scene, [&](auto space, auto law, auto damping) {
        return static_cast<int>(body(doc, space, law, damping));
      });
    });
  });
}

/// Prints a subcommand's report on stdout, ending with its wall time and the files written.
inline void print_report(std::ostringstream& os, double wall,
                         const std::vector<std::string>& files) {
  os << "wall " << wall << " s\nresults ";
  for (std::size_t k = 0; k < files.size(); ++k)
    os << (k ? ", " : "") << files[k];
  os << "\n";
  std::cout << os.str();
}

// ---- JSON and CSV
// --------------------------------------------------------------------------------

/// A JSON value written as text: objects keep their insertion order; NaN and infinities become
/// null (JSON has no such numbers).
class json {
public:
  static json object() { return json("{", "}"); }
  static json array() { return json("[", "]"); }
  static std::string quote(const std::string& s) {
    std::string out = "\"";
    for (const char c : s) {
      if (c == '"' || c == '\\')
        out += std::string("\\") + c;
      else if (c == '\n')
        out += "\\n";
      else if (static_cast<unsigned char>(c) < 0x20) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\u%04x", c);
        out += buf;
      } else
        out += c;
    }
    return out + "\"";
  }
  static std::string number(double v) {
    if (!std::isfinite(v)) return "null";
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }
  json& add(const std::string& key, const std::string& raw) {
    items_.push_back((key.empty() ? "" : quote(key) + ": ") + raw);
    return *this;
  }
  json& str(const std::string& key, const std::string& v) { return add(key, quote(v)); }
  json& num(const std::string& key, double v) { return add(key, number(v)); }
  json& integer(const std::string& key, long long v) { return add(key, std::to_string(v)); }
  json& boolean(const std::string& key, bool v) { return add(key, v ? "true" : "false"); }
  json& sub(const std::string& key, const json& v) { return add(key, v.text()); }
  /// The value as text; nested values are indented under their key.
  std::string text() const {
    std::string out = open_;
    for (std::size_t i = 0; i < items_.size(); ++i) {
      std::string item;
      for (const char c : items_[i])
        item += c == '\n' ? std::string("\n  ") : std::string(1, c);
      out += (i ? ",\n  " : "\n  ") + item;
    }
    return out + (items_.empty() ? "" : "\n") + close_;
  }

private:
  json(std::string open, std::string close) : open_(std::move(open)), close_(std::move(close)) {}
  std::string open_, close_;
  std::vector<std::string> items_;
};

/// The start of every summary: program, versions, command, scene echo and combination.
inline json summary_head(const runner_context& ctx, const fdem::io::scene_document& doc,
                         const std::string& command) {
  json j = json::object();
  j.str("program", "fdem").str("command", command).str("fdem_version", fdem::version());
  j.str("command_line", ctx.command_line).str("scene_file", ctx.scene_path);
  j.str("scene", doc.scene.name).str("preset", doc.preset);
  j.str("combination", combination_text(doc.scene));
  j.integer("threads", fdem::parallel::max_threads());
  std::ostringstream toml_echo;
  toml_echo << doc.root;
  j.str("scene_toml", toml_echo.str()); // the inputs as parsed (defaults are docs/SCENES.md's)
  return j;
}

/// Writes `name` under the output directory atomically (creating the directory).
inline std::string write_result(const runner_context& ctx, const std::string& name,
                                const std::string& text) {
  fdem::io::make_directories(ctx.out);
  const std::string path = ctx.out + "/" + name;
  fdem::io::write_file_atomic(path, text);
  return path;
}

/// The model's size in a summary.
template <class Model> void model_counts(json& j, const Model& m) {
  j.integer("blocks", m.num_blocks()).integer("free_blocks", m.num_free_blocks());
  j.integer("contacts", m.num_contacts());
  j.integer("lump_points", static_cast<long long>(m.num_contacts()) * Model::space::points);
}

/// The point-state columns of a stage CSV: set<k>_points, set<k>_broken, set<k>_slipping for
/// each material k = 1..n (the scene's joint sets in order, then its intact rock if any).
inline std::string point_state_header(std::size_t materials) {
  std::string h;
  for (std::size_t k = 1; k <= materials; ++k) {
    const std::string p = ",set" + std::to_string(k);
    h += p + "_points" + p + "_broken" + p + "_slipping";
  }
  return h;
}

/// A stage's point-state columns (point_state_header's), empty columns where it has none.
inline std::string point_state_cells(const std::vector<fdem::set_point_state>& v,
                                     std::size_t materials) {
  std::string c;
  for (std::size_t k = 0; k < materials; ++k)
    c += k < v.size() ? "," + std::to_string(v[k].points) + "," + std::to_string(v[k].broken) +
                            "," + std::to_string(v[k].slipping)
                      : std::string(",,,");
  return c;
}

/// Stages as CSV: one row per stage in the order run, with each set's broken and slipping lump
/// points at the stage's end (the depth-0 row: the start state).
inline std::string stage_csv(const std::vector<fdem::stage_record>& history) {
  std::size_t materials = 0;
  for (const auto& r : history)
    materials = std::max(materials, r.point_states.size());
  example::csv out("order,depth_m,verdict,removed_blocks,steps,force_ratio,kinetic_ratio,"
                   "max_displacement_m,moving_blocks,slip_points,wall_s" +
                   point_state_header(materials));
  int k = 0;
  for (const auto& r : history) {
    std::ostringstream last; // the wall time as csv::row writes numbers, then the set columns
    last << std::setprecision(10) << r.relax.wall_seconds
         << point_state_cells(r.point_states, materials);
    out.row(++k, r.depth, fdem::to_string(r.relax.verdict), r.removed, r.relax.steps, r.relax.ratio,
            r.relax.kinetic_ratio, r.relax.max_displacement, r.relax.moving_blocks.size(),
            r.relax.slipping_points.size(), last.str());
  }
  return out.text();
}

/// The name of material k of a scene's model: its set's, or "intact_rock" past the sets (the
/// general cutter's rock bridges and construction cuts).
inline std::string material_label(const fdem::scene& s, int k) {
  return k < static_cast<int>(s.sets.size()) ? s.sets[static_cast<std::size_t>(k)].name
                                             : std::string("intact_rock");
}

/// The start state of a scene's run (its depth-0 stage `r0`): how it was reached, in how many
/// steps and seconds, and each set's lump points, broken and slipping (with fractions), so that
/// a damaged start is seen before any answer is trusted.
inline json start_state_json(const fdem::scene& s, const fdem::stage_record& r0) {
  const fdem::initial_state& start = s.solver.start;
  json j = json::object();
  j.str("initial_state", fdem::to_string(start.method));
  if (start.method == fdem::initial_state::ramped)
    j.integer("gravity_ramp_steps", start.ramp_steps);
  j.str("verdict", fdem::to_string(r0.relax.verdict));
  j.integer("steps", r0.relax.steps).num("wall_seconds", r0.relax.wall_seconds);
  json sets = json::array();
  for (const auto& p : r0.point_states) {
    json e = json::object();
    e.integer("set", p.material + 1).str("name", material_label(s, p.material));
    e.str("material", p.name).integer("points", p.points);
    e.integer("broken", p.broken).num("broken_fraction", p.broken_fraction());
    e.integer("slipping", p.slipping).num("slipping_fraction", p.slipping_fraction());
    sets.add("", e.text());
  }
  j.sub("sets", sets);
  return j;
}

/// The start state as text: how it was reached, then one line per set.
inline std::string start_state_text(const fdem::scene& s, const fdem::stage_record& r0) {
  std::ostringstream os;
  os << "start state (" << fdem::to_string(s.solver.start.method)
     << "): " << fdem::to_string(r0.relax.verdict) << " in " << r0.relax.steps << " steps\n";
  os << std::fixed << std::setprecision(1);
  for (const auto& p : r0.point_states)
    os << "  set " << p.material + 1 << " (" << material_label(s, p.material) << ", " << p.name
       << "): " << p.points << " points, " << p.broken << " broken (" << 100 * p.broken_fraction()
       << " %), " << p.slipping << " slipping (" << 100 * p.slipping_fraction() << " %)\n";
  return os.str();
}

/// Stages as a JSON array of {depth_m, verdict, steps, reason}.
inline json stage_verdicts(const std::vector<fdem::stage_record>& history) {
  json a = json::array();
  for (const auto& r : history) {
    json e = json::object();
    e.num("depth_m", r.depth).str("verdict", fdem::to_string(r.relax.verdict));
    e.integer("steps", r.relax.steps).str("reason", r.relax.reason);
    a.add("", e.text());
  }
  return a;
}

/// Writes reinforcement.csv (every link at the end of every stage) and adds the summary's
/// "reinforcement" entry; nothing when the scene has no installed element.
inline void write_reinforcement(const runner_context& ctx, json& j,
                                std::vector<std::string>& files) {
  const auto& log = bolt_log();
  if (log.stages == 0) return;
  files.push_back(write_result(ctx, "reinforcement.csv", log.rows.text()));
  json r = json::object();
  r.integer("links", log.links).integer("stages_recorded", log.stages);
  r.str("csv", "reinforcement.csv");
  json last = json::array();
  for (const auto& e : log.last)
    last.add("", json::quote(e));
  r.sub("last_stage", last);
  j.sub("reinforcement", r);
}

} // namespace runner
