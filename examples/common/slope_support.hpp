// Shared plumbing of the slope examples (Figs. 3-6, 13, Table 1): example-specific options, the
// paper's scenes with the DEM settings every example uses, the critical depth with the rigid-body
// check of the mass that moved, block outlines and lump points as gnuplot data, section plots and
// Markdown tables. Not part of the library.
#pragma once

#include "example_support.hpp"

#include "fdem/damping/adaptive_damping.hpp"
#include "fdem/excavation/staged.hpp"
#include "fdem/integrate/density_scaling.hpp"
#include "fdem/lem/polygon_wedge.hpp"
#include "fdem/parallel/run_across.hpp"
#include "fdem/scene/presets.hpp"
#include "fdem/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

namespace example {

// ---- options ------------------------------------------------------------------------------------

/// An example-specific `--name value` option: its help line, where its text goes, and the
/// values it allows (number_in, positive, number_list, one_of: a value outside them is refused
/// with the option's name before anything runs).
struct extra_option {
  std::string name; ///< "--tensile"
  std::string help; ///< "MPa, tensile strength of the joints (default 0.6)"
  std::string* value;
  CLI::Validator allowed;
};

/// example::parse plus `extra` options and, through `more`, anything else CLI11 can add
/// (flags); --help lists them all.
inline options parse_with(int argc, char** argv, const std::string& name,
                          const std::vector<extra_option>& extra,
                          const std::function<void(CLI::App&)>& more = {}) {
  CLI::App app(name);
  options o;
  std::string threads = "auto";
  add_common_options(app, o, threads, name);
  for (const auto& e : extra)
    app.add_option(e.name, *e.value, e.help)->check(e.allowed);
  if (more) more(app);
  parse_app(app, argc, argv, o, threads, name);
  return o;
}

/// A number option's value (its text), naming the option when it is not a number.
inline double number(const std::string& option, const std::string& text) {
  const double v = whole_number(text);
  if (std::isnan(v)) throw std::invalid_argument(option + " = '" + text + "' is not a number");
  return v;
}

/// A comma-separated list option's values (number_list checked the text), in their order.
inline std::vector<double> numbers(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string t; std::getline(ss, t, ',');)
    out.push_back(number(option, t));
  return out;
}

// ---- scenes and DEM settings --------------------------------------------------------------------

constexpr double unit_weight = fdem::presets::unit_weight; ///< gamma [N/m^3], Sect. 4.1

/// The paper's joint with the given cohesion [MPa], friction angle [deg] and tensile strength
/// [MPa] (fdem::presets::joint).
using fdem::presets::joint;

/// The LEM strength of a joint.
inline fdem::lem::joint_strength strength(const fdem::joint_material& j) {
  return {j.cohesion, j.friction_angle};
}

/// How the slope examples build and search their models (the library's presets use the same).
using dem_settings = fdem::presets::dem_settings;

/// A slope at joint inclination theta [deg] whose first `joint_sets` sets (in the order of
/// Sect. 3.1) are `j` and the others the paper's intact rock (fdem::presets::slope).
inline fdem::slope_scene scene(const fdem::slope_geometry& g, double theta_deg,
                               const fdem::joint_material& j, int joint_sets,
                               const dem_settings& d = {}) {
  return fdem::presets::slope(g, theta_deg, j, joint_sets, d);
}

using stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;

/// The model of a scene in Space with the settings' density scaling; `relax.time_step` is set to
/// the step the scaling was made for.
template <class Space = fdem::plane_strain>
fdem::slope_model<Space> build(const fdem::slope_scene& s, const dem_settings& d,
                               fdem::relax_options& relax) {
  auto sm = fdem::make_slope_model<Space>(s);
  if (d.density_scaling) relax.time_step = fdem::scale_density_to_quantile(sm.model);
  return sm;
}

/// The Sect. 4.1 monitoring point (x0, y0, z0) = (24.5, 47.5, 46.3) m.
inline Eigen::Vector3d monitor_point() { return {24.5, 47.5, 46.3}; }

/// The Sect. 4.1 case (Figs. 3-6): the Fig. 2 slope at alpha 45 deg, theta 65 deg, set 1 the
/// paper's joint (phi 30 deg, sigma_t 0.6 MPa) with cohesion `c_mpa`, sets 2 and 3 intact rock.
inline fdem::slope_scene sect41_scene(const dem_settings& d = {}, double c_mpa = 0.13) {
  return scene(fdem::slope_geometry::paper_fig2(fdem::deg(45)), 65, joint(c_mpa), 1, d);
}

/// Runs a plan stage by stage like fdem::run_plan (depth 0 first: the unexcavated slope under
/// gravity, relaxed by `start`'s method), never stopping at a failure, and calls
/// `after(record, model)` after each stage.
template <class Space, class T, class After>
std::vector<fdem::stage_record> run_stages(fdem::slope_model<Space, T>& sm,
                                           const fdem::excavation_plan& plan,
                                           const fdem::relax_options& relax, int monitor,
                                           After&& after, const fdem::initial_state& start = {}) {
  stepper st;
  std::vector<fdem::stage_record> out;
  out.push_back(fdem::run_start(sm, st, relax, start, monitor));
  after(out.back(), sm.model);
  for (const auto& stage : plan) {
    out.push_back(fdem::run_stage(sm, st, stage.depth, stage.region, relax, monitor));
    after(out.back(), sm.model);
  }
  return out;
}

// ---- the mass that moved ------------------------------------------------------------------------

/// The blocks a failed stage moved, seen as one rigid body on its boundary with the rest: its
/// weight, the length (area per metre) of that boundary by joint set, and the LEM factor of
/// safety of sliding on set 1 at theta with no strength on the other sets' boundary (broken or
/// opening). F < 1 says the DEM failed a mass that a rigid-block LEM also fails.
struct moving_mass {
  int blocks = 0;
  double weight = 0;            ///< [N/m]
  std::vector<double> boundary; ///< per joint set [m]
  double fos_sliding_on_set1 = NAN;
};

/// The blocks the last stage that was not stable moved (a stage observer of the search,
/// fdem::no_stage_observer's contract): those displaced in the stage by more than a tenth of its
/// largest displacement. relax()'s own moving_blocks count a tenth of the failure distance, which
/// a stage failed early by the energy criterion (5000 steps with 1000-step windows) has not
/// reached: a Fig. 13 wedge is called failed after 1-2 cm of its 20 cm.
struct failure_motion {
  std::vector<int> blocks;
  template <class Model> void operator()(const fdem::stage_record& r, const Model& m) {
    if (r.relax.verdict == fdem::verdict::stable) return;
    blocks.clear();
    for (int b : m.free_blocks())
      if (m.stage_displacement(b).norm() > 0.1 * r.relax.max_displacement) blocks.push_back(b);
  }
};

/// The mass of `moving` blocks (the failed stage's, failure_motion) on the model at the last
/// stable state, the failed stage's region removed.
template <class Space, class T>
moving_mass moving_mass_of(const fdem::slope_model<Space, T>& sm,
                           const std::vector<int>& moving_blocks, const fdem::cut& failed_region) {
  moving_mass mm;
  const auto& m = sm.model;
  mm.boundary.assign(m.materials().size(), 0.0);
  if (moving_blocks.empty()) return mm;
  // The model holds the last stable state: the failed stage also removed failed_region's blocks.
  std::vector<char> active(static_cast<std::size_t>(m.num_blocks())), moving(active.size());
  for (int b = 0; b < m.num_blocks(); ++b)
    active[static_cast<std::size_t>(b)] =
        m.is_active(b) && !failed_region.contains(sm.section_centroid[static_cast<std::size_t>(b)]);
  for (int b : moving_blocks) {
    moving[static_cast<std::size_t>(b)] = 1;
    ++mm.blocks;
    mm.weight += m.real_mass(b) * sm.scene.gravity;
  }
  if constexpr (Space::dim == 3) mm.weight /= sm.scene.geometry.length_x; // per metre
  for (int c = 0; c < m.num_contacts(); ++c) {
    const auto i = static_cast<std::size_t>(m.contact_block_i(c));
    const auto j = static_cast<std::size_t>(m.contact_block_j(c));
    if (!active[i] || !active[j] || moving[i] == moving[j]) continue;
    double a = 0;
    for (int k = 0; k < Space::points; ++k)
      a += m.point_area(c, k);
    if constexpr (Space::dim == 3) a /= sm.scene.geometry.length_x;
    mm.boundary[static_cast<std::size_t>(m.contact_material(c))] += a;
  }
  const auto& j = sm.scene.materials[0];
  const double th = sm.scene.theta;
  mm.fos_sliding_on_set1 =
      (j.cohesion * mm.boundary[0] + mm.weight * std::cos(th) * std::tan(j.friction_angle)) /
      (mm.weight * std::sin(th));
  return mm;
}

// ---- one critical depth -------------------------------------------------------------------------

/// A critical depth with what it cost and the mass that moved when the bracket closed.
struct dem_depth {
  fdem::critical_depth_result result;
  int blocks = 0;
  double build_seconds = 0;
  moving_mass moved;
  double ds() const { return result.found ? result.depth : NAN; } ///< NaN: nothing failed
};

namespace detail {
template <class Damping>
dem_depth critical_depth_with(const fdem::slope_scene& s, const dem_settings& d,
                              const fdem::excavation_procedure& procedure, double max_depth) {
  const stopwatch clock;
  fdem::critical_depth_options o;
  o.procedure = procedure;
  o.step = d.step;
  o.resolution = d.resolution;
  o.max_depth = max_depth;
  o.refine = d.march ? fdem::critical_depth_options::march : fdem::critical_depth_options::bisect;
  o.march_back = d.march_back;
  o.start = d.start;
  o.relax.energy_window_steps = d.energy_window_steps;
  auto sm = build(s, d, o.relax);
  dem_depth out;
  out.blocks = sm.model.num_blocks();
  out.build_seconds = clock.seconds();
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, Damping> st;
  failure_motion motion;
  out.result = fdem::find_critical_depth(sm, st, o, motion);
  if (out.result.found && out.result.failed_depth > 0)
    out.moved =
        moving_mass_of(sm, motion.blocks, procedure.at(s.geometry, out.result.failed_depth));
  return out;
}
} // namespace detail

/// The critical depth of a scene in plane strain with the settings and `procedure`, searched up
/// to `max_depth` (0 = as deep as the procedure goes).
inline dem_depth
critical_depth(const fdem::slope_scene& s, const dem_settings& d,
               const fdem::excavation_procedure& procedure = fdem::excavation_procedure::vertical(),
               double max_depth = 0.0) {
  if (d.adaptive_damping)
    return detail::critical_depth_with<fdem::adaptive_damping>(s, d, procedure, max_depth);
  return detail::critical_depth_with<fdem::local_damping>(s, d, procedure, max_depth);
}

// ---- several critical depths -------------------------------------------------------------------

/// The `--parallel` option of the examples that compute one critical depth per parameter value.
inline const char* damping_help() {
  return "local|adaptive: Cundall's local damping 0.8 (default), or adaptive dynamic relaxation "
         "(viscous at twice a Rayleigh-quotient estimate of the lowest frequency: fewer steps per "
         "stable stage, not every depth the same; docs/PERFORMANCE.md)";
}

inline const char* parallel_help() {
  return "auto|across|inside: the critical depths in parallel, each model stepping on one "
         "thread until the threads run out of depths, then on the threads set free, or one "
         "after the other with every thread inside each (default auto: across with at least as "
         "many depths as threads; the depths do not depend on it)";
}

/// `--parallel auto|across|inside` into `mode` (example::run_jobs reads it).
inline extra_option parallel_option(std::string* mode) {
  return {"--parallel", parallel_help(), mode, one_of({"auto", "across", "inside"})};
}

/// `--damping local|adaptive` into `damping`.
inline extra_option damping_option(std::string* damping) {
  return {"--damping", damping_help(), damping, one_of({"local", "adaptive"})};
}

/// Runs `job(i)` for every i in [0, n), the largest `cost[i]` first: across the threads, each
/// job's model stepping on one thread until no job is left to start, when the threads set free
/// go to the jobs still running (fdem::parallel::run_across), or one after the other with every
/// thread inside each job, as `mode_text` says (auto|across|inside:
/// fdem::sweep::choose_parallelism). On 2 cores two serial models run at full speed each, where
/// one model's steps on two threads pay two barriers a step (1.6x, not 2x, on a 2525-block
/// slope); so across, and the last, largest job on both cores once the others are done. The
/// stepper's results do not depend on the thread count. A job that throws does not stop the
/// others; the first failure in index order is rethrown once all have run. Returns the mode used.
template <class Job>
fdem::sweep::parallelism run_jobs(std::size_t n, const std::vector<double>& cost,
                                  const std::string& mode_text, Job&& job) {
  fdem::detail::require(cost.size() == n, "run_jobs cost entries", cost.size(),
                        "must be one per job");
  const int threads = fdem::parallel::max_threads();
  const auto mode =
      fdem::sweep::choose_parallelism(fdem::sweep::parse_parallelism(mode_text), n, threads);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return cost[a] > cost[b]; });
  std::vector<std::string> errors(n);
  auto run_one = [&](std::size_t i) {
    try {
      job(i);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  };
  if (mode == fdem::sweep::parallelism::across_points)
    fdem::parallel::run_across(n, threads, [&](std::size_t q) { run_one(order[q]); });
  else
    for (const std::size_t i : order)
      run_one(i);
  for (std::size_t i = 0; i < n; ++i)
    if (!errors[i].empty()) throw std::runtime_error(errors[i]);
  return mode;
}

/// Writes `text` to std::cout at once (whole lines from parallel jobs).
inline void say(const std::string& text) {
  static std::mutex lock;
  const std::lock_guard<std::mutex> g(lock);
  std::cout << text << std::flush;
}

// ---- gnuplot data and plots ---------------------------------------------------------------------

/// Block outlines in the cross-section (y, z) as gnuplot data (comma-separated, like the CSVs):
/// one closed polygon per block whose `value(b)` is finite, that value as the third column,
/// blank lines between blocks.
template <class Space, class T>
std::string outlines(const fdem::model<Space, T>& m, const std::function<double(int)>& value) {
  static_assert(Space::dim == 2, "outlines: plane-strain models");
  std::ostringstream os;
  os.precision(8);
  for (int b = 0; b < m.num_blocks(); ++b) {
    const double v = value(b);
    if (!std::isfinite(v)) continue;
    const auto& o = m.shape(b).outline;
    for (std::size_t i = 0; i <= o.size(); ++i)
      os << o[i % o.size()].x() << "," << o[i % o.size()].y() << "," << v << "\n";
    os << "\n";
  }
  return os.str();
}

/// The outlines of the active blocks (value 0).
template <class Space, class T> std::string active_outlines(const fdem::model<Space, T>& m) {
  return outlines(m, [&](int b) { return m.is_active(b) ? 0.0 : NAN; });
}

/// Every lump point of the active contacts: y, z and 1 if it is at the Coulomb limit (a slip
/// point of Figs. 4 and 6), else 0.
template <class Space, class T> csv slip_points(const fdem::model<Space, T>& m) {
  static_assert(Space::dim == 2, "slip_points: plane-strain models");
  csv out("y_m,z_m,slipping");
  for (int c : m.active_contacts())
    for (int k = 0; k < Space::points; ++k) {
      const auto p = m.point_position(c, k);
      out.row(p.x(), p.y(), (m.point_flags(c, k) & fdem::point_slipping) ? 1 : 0);
    }
  return out;
}

/// The start of a gnuplot script for a PNG of the cross-section (equal axes).
inline std::string section_preamble(const std::string& png, const std::string& title,
                                    const fdem::slope_geometry& g, int width_px = 1000) {
  std::ostringstream os;
  const double h = g.top() + 4, w = g.width + 4;
  const int height_px = static_cast<int>(std::max(400.0, width_px * h / w * 0.95));
  os << "set terminal pngcairo size " << width_px << "," << height_px << " font ',10'\n"
     << "set output '" << png << "'\n"
     << "set title \"" << title << "\"\n"
     << "set size ratio -1\nset xrange [-2:" << w << "]\nset yrange [-2:" << h << "]\n"
     << "set xlabel 'y (m)'\nset ylabel 'z (m)'\nset key top left opaque\n"
     << "set datafile separator ','\n";
  return os.str();
}

/// Writes `<base>.csv` (the slip points of the model's current state), `<base>_blocks.dat`
/// (active block outlines) and `<base>.png` (slip points over the outlines) with `title`.
template <class Space, class T>
void slip_plot(const fdem::model<Space, T>& m, const fdem::slope_geometry& g,
               const std::string& base, const std::string& title) {
  slip_points(m).write(base + ".csv");
  fdem::io::write_file_atomic(base + "_blocks.dat", active_outlines(m));
  std::ostringstream gp;
  gp << section_preamble(base + ".png", title, g) << "plot '" << base
     << "_blocks.dat' using 1:2 with lines lw 0.5 lc rgb 'gray70' title 'blocks', '" << base
     << ".csv' skip 1 using 1:($3 > 0 ? 1/0 : $2) with points pt 7 ps 0.3 lc rgb 'gray45' "
     << "title 'lump points', '' skip 1 using 1:($3 > 0 ? $2 : 1/0) with points pt 7 ps 0.8 "
     << "lc rgb 'red' title 'slip points'\n";
  gnuplot(base + ".gp", gp.str());
}

// ---- tables -------------------------------------------------------------------------------------

/// A table printed as Markdown (readable as text and when pasted into a page).
struct text_table {
  std::vector<std::string> head;
  std::vector<std::vector<std::string>> rows;
  void add(std::vector<std::string> r) { rows.push_back(std::move(r)); }
  void print(std::ostream& os = std::cout) const {
    std::vector<std::size_t> w(head.size(), 3);
    for (std::size_t i = 0; i < head.size(); ++i)
      w[i] = std::max(w[i], head[i].size());
    for (const auto& r : rows)
      for (std::size_t i = 0; i < r.size() && i < w.size(); ++i)
        w[i] = std::max(w[i], r[i].size());
    auto line = [&](const std::vector<std::string>& r) {
      os << "|";
      for (std::size_t i = 0; i < w.size(); ++i) {
        const std::string c = i < r.size() ? r[i] : "";
        os << " " << c << std::string(w[i] - c.size(), ' ') << " |";
      }
      os << "\n";
    };
    line(head);
    os << "|";
    for (std::size_t i = 0; i < w.size(); ++i)
      os << std::string(w[i] + 2, '-') << "|";
    os << "\n";
    for (const auto& r : rows)
      line(r);
  }
};

/// A number with fixed decimals; NaN prints as `none`.
inline std::string fixed(double v, int decimals = 1) {
  if (!std::isfinite(v)) return "none";
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

/// "83, 56 / 12, 0.98": the moved mass's blocks, its boundary on set 1 and on the other sets [m],
/// and its F; "-" when no stage failed.
inline std::string moved_text(const moving_mass& m) {
  if (m.blocks == 0) return "-";
  double others = 0;
  for (std::size_t k = 1; k < m.boundary.size(); ++k)
    others += m.boundary[k];
  return std::to_string(m.blocks) + ", " + fixed(m.boundary[0], 0) + " / " + fixed(others, 0) +
         ", " + fixed(m.fos_sliding_on_set1, 2);
}

/// "+1.2 %" of a value against a reference; "-" when either is missing.
inline std::string percent(double v, double reference) {
  if (!std::isfinite(v) || !std::isfinite(reference) || reference == 0) return "-";
  std::ostringstream os;
  os.setf(std::ios::fixed | std::ios::showpos);
  os.precision(1);
  os << 100.0 * (v / reference - 1.0) << " %";
  return os.str();
}

/// Sets the OpenMP thread count from --threads (0 = leave the default).
inline void apply_threads(const options& o) { fdem::parallel::set_threads(o.threads); }

} // namespace example
