// Shared plumbing of the `fdem` runner's subcommands: the options every subcommand has, exit
// codes, scene loading, the fixed list of compiled solver combinations and the dispatch onto
// them, the progress line on stderr, and the JSON summary and CSV results (written atomically).
// A new subcommand (cmd_<name>.hpp/.cpp) uses these and registers itself in main.cpp.
#pragma once

#include "../common/example_support.hpp"

#include "fdem/excavation/scene_search.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/io/scene_file.hpp"
#include "fdem/io/scene_options.hpp"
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

/// Reads the scene file and validates it (the core description, then every option); throws
/// fdem::io::scene_file_error or fdem::invalid_parameter (bad input) naming what is wrong.
inline fdem::io::scene_document load_scene(runner_context& ctx) {
  auto doc = fdem::io::parse_scene_file(ctx.scene_path);
  fdem::validate(doc.scene);
  fdem::io::validate_options(fdem::io::scene_options{}, doc.scene);
  if (ctx.vtk && !vtk_available)
    throw fdem::invalid_parameter("fdem: --vtk: this fdem was built without fdem/io/vtk.hpp");
  if (ctx.out.empty()) ctx.out = "results/" + doc.scene.name;
  fdem::parallel::set_threads(ctx.threads());
  return doc;
}

// ---- compiled combinations
// ------------------------------------------------------------------------

/// "plane_strain / mohr_coulomb / local / corner / double": what a scene runs (every option's
/// part, fdem/io/scene_options.hpp).
inline std::string combination_text(const fdem::scene& s) {
  return fdem::io::combination_of(fdem::io::scene_options{}, s);
}

/// The compiled list as text, for --help and refusals.
inline std::string combinations_list() { return fdem::io::compiled_solvers_text(); }

/// Calls `f(fdem::io::compiled_types<Space, Law, Damping>{})` with the compiled types the
/// scene's options choose (fdem::io::dispatch_options); throws fdem::invalid_parameter for a
/// combination that is not compiled. `f` returns an exit code.
template <class F> int dispatch(const fdem::scene& s, F&& f) {
  return fdem::io::dispatch_options(fdem::io::scene_options{}, s, fdem::io::compiled_types<>{},
                                    std::forward<F>(f));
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

/// What a built model says about the scene, for the options' checks (fdem::io::scene_facts).
template <class Space> fdem::io::scene_facts scene_facts_of(const fdem::prepared_scene<Space>& p) {
  const auto& m = p.sm.model;
  fdem::io::scene_facts facts;
  facts.plane_strain = Space::dim == 2;
  facts.centroids = p.sm.section_centroid;
  for (int b = 0; b < m.num_blocks(); ++b) {
    facts.measures.push_back(m.measure(b));
    facts.free.push_back(!m.is_fixed(b));
  }
  facts.effects = fdem::scene_effect_report(m, p.sm.scene);
  return facts;
}

/// Prints the options' warnings on the built model to stderr (what `fdem check` lists), unless
/// quiet: a run goes on, but the user learns that a stage or a load does nothing.
template <class Space>
void print_option_warnings(const char* command, const fdem::scene& s,
                           const fdem::prepared_scene<Space>& p, bool quiet) {
  if (quiet) return;
  const auto facts = scene_facts_of(p);
  for (const auto& w : fdem::io::describe_options(fdem::io::scene_options{}, s, &facts).warnings)
    std::cerr << "fdem " << command << ": warning: " << w << "\n";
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
/// `mechanism`: per block, 1 moving in the stage's failure, 2 a loose block taken out (the
/// blocks' "mechanism" array; empty: none written).
template <class Model>
void write_vtk_state(const runner_context& ctx, const std::string& name, const Model& m,
                     double depth, const std::string& label,
                     std::vector<std::int32_t> mechanism = {}) {
  if (!ctx.vtk) return;
  static std::unique_ptr<fdem::io::vtk_writer> writer;
  if (!writer) {
    fdem::io::make_directories(ctx.out + "/vtk");
    writer = std::make_unique<fdem::io::vtk_writer>(ctx.out + "/vtk", name);
  }
  writer->write_stage(m, depth, label, std::move(mechanism));
}
#else
template <class Model>
void write_vtk_state(const runner_context&, const std::string&, const Model&, double,
                     const std::string&, std::vector<std::int32_t> = {}) {}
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

/// With --vtk and a scene with water: its phreatic surface as DIR/vtk/<name>_water.vtp (the
/// polyline z_w(y) over the section, extruded along x in 3D).
inline void write_water_surface(const runner_context& ctx, const fdem::scene& s) {
#if FDEM_RUNNER_HAS_VTK
  const auto* w = fdem::scene_water(s);
  if (!ctx.vtk || !w) return;
  double y0 = HUGE_VAL, y1 = -HUGE_VAL;
  for (const auto& v : s.section) {
    y0 = std::min(y0, v.x());
    y1 = std::max(y1, v.x());
  }
  fdem::io::make_directories(ctx.out + "/vtk");
  fdem::io::write_file_atomic(ctx.out + "/vtk/" + s.name + "_water.vtp",
                              fdem::io::water_surface_vtp(w->tables.back(), y0, y1, s.length_x,
                                                          !fdem::runs_plane_strain(s)));
#else
  (void)ctx;
  (void)s;
#endif
}

/// A stage's per-block marks for ParaView: its mechanism's blocks 1, its loose blocks 2.
template <class Model>
std::vector<std::int32_t> mechanism_marks(const fdem::stage_record& r, const Model& m) {
  std::vector<std::int32_t> marks(static_cast<std::size_t>(m.num_blocks()), 0);
  for (const auto& b : r.mechanism.blocks)
    marks[static_cast<std::size_t>(b.block)] = 1;
  for (const auto& b : r.ignored.blocks)
    marks[static_cast<std::size_t>(b.block)] = 2;
  return marks;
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
    if (ctx.vtk)
      write_vtk_state(ctx, name, m, r.depth, fdem::to_string(r.relax.verdict),
                      mechanism_marks(r, m));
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
/// call `body(doc, fdem::io::compiled_types<Space, Law, Damping>{})`, its exit code the
/// subcommand's.
template <class Body>
void on_scene(CLI::App& cmd, runner_context& ctx, int& exit_status, const char* name, Body body) {
  cmd.callback([&ctx, &exit_status, name, body] {
    exit_status = guarded(name, [&] {
      const auto doc = load_scene(ctx);
      return dispatch(doc.scene, [&](auto types) { return static_cast<int>(body(doc, types)); });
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

/// The name of material k of a scene's model: its set's, or "intact_rock" past the sets (the
/// general cutter's rock bridges and construction cuts).
inline std::string material_label(const fdem::scene& s, int k) {
  return k < static_cast<int>(s.sets.size()) ? s.sets[static_cast<std::size_t>(k)].name
                                             : std::string("intact_rock");
}

/// A mechanism's slipping points by set, "set1:12;intact_rock:3" (CSV: no commas).
inline std::string slip_sets_text(const fdem::failure_mechanism& m, const fdem::scene& s) {
  std::string out;
  for (const auto& e : m.slips)
    out +=
        (out.empty() ? "" : ";") + material_label(s, e.material) + ":" + std::to_string(e.points);
  return out;
}

/// A number for a CSV cell, empty when NaN (no value).
inline std::string csv_number(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

/// The unit of a scene's block measures in outputs.
inline const char* measure_unit(const fdem::scene& s) {
  return fdem::runs_plane_strain(s) ? "m^3 per m of x (plane strain: the blocks' area)" : "m^3";
}

/// Stages as CSV: one row per stage in the order run, with each set's broken and slipping lump
/// points at the stage's end (the depth-0 row: the start state). A stage that did not stand names
/// its mechanism: the moving blocks' volume and centre, and the slipping points by set; loose
/// blocks taken out below search.min_failure_volume_m3 are counted with their volume.
inline std::string stage_csv(const std::vector<fdem::stage_record>& history, const fdem::scene& s) {
  std::size_t materials = 0;
  for (const auto& r : history)
    materials = std::max(materials, r.point_states.size());
  example::csv out("order,depth_m,verdict,removed_blocks,steps,force_ratio,kinetic_ratio,"
                   "max_displacement_m,moving_blocks,slip_points,wall_s" +
                   point_state_header(materials) +
                   ",moving_volume_m3,moving_x_m,moving_y_m,moving_z_m,slip_sets,ignored_blocks,"
                   "ignored_volume_m3");
  int k = 0;
  for (const auto& r : history) {
    const auto& m = r.mechanism;
    const bool failed = r.relax.verdict != fdem::verdict::stable;
    std::ostringstream last; // the wall time as csv::row writes numbers, then the set columns
    last << std::setprecision(10) << r.relax.wall_seconds
         << point_state_cells(r.point_states, materials);
    out.row(++k, r.depth, fdem::to_string(r.relax.verdict), r.removed, r.relax.steps, r.relax.ratio,
            r.relax.kinetic_ratio, r.relax.max_displacement, r.relax.moving_blocks.size(),
            r.relax.slipping_points.size(), last.str(), csv_number(failed ? m.measure : NAN),
            csv_number(m.centroid.x()), csv_number(m.centroid.y()), csv_number(m.centroid.z()),
            slip_sets_text(m, s), r.ignored.blocks.size(), csv_number(r.ignored.measure));
  }
  return out.text();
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

/// A point (x, y, z) as a JSON array (x null in plane strain).
inline std::string json_point(const Eigen::Vector3d& p) {
  return "[" + json::number(p.x()) + ", " + json::number(p.y()) + ", " + json::number(p.z()) + "]";
}

/// Blocks listed one by one in a mechanism's JSON (the largest displacements first).
constexpr std::size_t mechanism_blocks_listed = 100;

/// A mechanism as JSON: the moving mass (count, volume, centre, bounds), its blocks (up to
/// mechanism_blocks_listed, largest displacement first) and the slipping points by set.
inline json mechanism_json(const fdem::failure_mechanism& m, const fdem::scene& s) {
  json j = json::object();
  j.integer("moving_blocks", static_cast<long long>(m.blocks.size()));
  j.num("volume_m3", m.measure).str("volume_unit", measure_unit(s));
  j.add("centroid_m", json_point(m.centroid));
  j.add("bounds_m", "[" + json_point(m.lo) + ", " + json_point(m.hi) + "]");
  auto blocks = m.blocks;
  std::stable_sort(blocks.begin(), blocks.end(),
                   [](const auto& a, const auto& b) { return a.displacement > b.displacement; });
  if (blocks.size() > mechanism_blocks_listed) blocks.resize(mechanism_blocks_listed);
  std::string list;
  for (const auto& b : blocks) {
    json e = json::object();
    e.integer("block", b.block).num("volume_m3", b.measure);
    e.add("centroid_m", json_point(b.centroid)).num("displacement_m", b.displacement);
    list += (list.empty() ? "" : ", ") + e.text();
  }
  j.integer("blocks_listed", static_cast<long long>(blocks.size()));
  j.add("blocks", "[" + list + "]");
  j.integer("slip_points", m.slipping_points);
  std::string sets;
  for (const auto& e : m.slips) {
    json one = json::object();
    one.str("set", material_label(s, e.material)).integer("material", e.material);
    one.integer("points", e.points);
    sets += (sets.empty() ? "" : ", ") + one.text();
  }
  j.add("slip_sets", "[" + sets + "]");
  return j;
}

/// One line of a report naming a mechanism: "12 moving blocks, 35.2 m^3 per m of x (...) about
/// (y 3.1, z 12.4) m; slipping on set1 (40 points), set2 (3 points)".
inline std::string mechanism_text(const fdem::failure_mechanism& m, const fdem::scene& s) {
  std::ostringstream os;
  os << std::setprecision(3);
  os << m.blocks.size() << " moving block" << (m.blocks.size() == 1 ? "" : "s");
  if (!m.blocks.empty()) {
    os << " of " << m.measure << " " << (fdem::runs_plane_strain(s) ? "m^3 per m" : "m^3")
       << " about (";
    if (!std::isnan(m.centroid.x())) os << "x " << m.centroid.x() << ", ";
    os << "y " << m.centroid.y() << ", z " << m.centroid.z() << ") m";
  }
  os << "; " << m.slipping_points << " slipping point" << (m.slipping_points == 1 ? "" : "s");
  std::string sets;
  for (const auto& e : m.slips)
    sets += (sets.empty() ? "" : ", ") + material_label(s, e.material) + " (" +
            std::to_string(e.points) + ")";
  if (!sets.empty()) os << " on " << sets;
  return os.str();
}

/// The line saying a stage's loose blocks were taken out ("" when none).
inline std::string ignored_text(const fdem::stage_record& r, const fdem::scene& s) {
  if (r.ignored.blocks.empty()) return "";
  std::ostringstream os;
  os << std::setprecision(3) << r.ignored.blocks.size() << " loose block"
     << (r.ignored.blocks.size() == 1 ? "" : "s") << " of " << r.ignored.measure << " "
     << (fdem::runs_plane_strain(s) ? "m^3 per m" : "m^3")
     << " failed on their own and were taken out (below search.min_failure_volume_m3 = "
     << s.search.min_failure_volume << ")";
  return os.str();
}

/// Stages as a JSON array of {depth_m, verdict, steps, reason}, with the mechanism of a stage that
/// did not stand and the loose blocks a stage took out.
inline json stage_verdicts(const std::vector<fdem::stage_record>& history, const fdem::scene& s) {
  json a = json::array();
  for (const auto& r : history) {
    json e = json::object();
    e.num("depth_m", r.depth).str("verdict", fdem::to_string(r.relax.verdict));
    e.integer("steps", r.relax.steps).str("reason", r.relax.reason);
    if (r.relax.verdict != fdem::verdict::stable)
      e.sub("mechanism", mechanism_json(r.mechanism, s));
    if (!r.ignored.blocks.empty()) {
      json ig = mechanism_json(r.ignored, s);
      ig.num("min_failure_volume_m3", s.search.min_failure_volume);
      e.sub("ignored_loose_blocks", ig);
    }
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
