// Table 4 and Fig. 15: the tilt-table slopes of Sect. 5 (Tables 2-3), tilted from rest in 1 deg
// steps with the state carried, refined at 0.1 deg from the last stable state, and confirmed by
// a bisection from fresh models. Prints the paper-against-fdem table and writes table4.csv, one
// PNG per case (blocks at failure coloured by what they do) and a sensitivity table over the
// geometry the paper does not give (docs/TILT.md).
#include "common/example_support.hpp"
#include "common/slope_support.hpp"

#include "fdem/integrate/tilt.hpp"
#include "fdem/io/vtk.hpp"
#include "fdem/scene/tilt_table.hpp"

#include <algorithm>
#include <iostream>
#include <optional>
#include <sstream>

using namespace fdem;

namespace {

struct paper_row {
  double exp_min, exp_max, dem, lem;
  const char* mode;
};
// Table 4 (deg) and the modes of Sect. 5's text.
constexpr paper_row paper[5] = {{22.14, 24.2, 23, 26, "toppling"},
                                {25, 26.3, 25.5, 26, "sliding"},
                                {9.8, 11.6, 10, 26, "toppling"},
                                {23, 24.9, 23.5, 26, "sliding"},
                                {19.5, 21.8, 21, 26, "combined"}};

constexpr double to_deg = 180.0 / 3.14159265358979323846;

tilt_options tilt_settings() {
  tilt_options t;
  t.relax.max_steps = 400000;
  t.relax.energy_window_steps = 1000;
  return t;
}

struct case_outcome {
  tilt_result march;
  double fresh = NAN;
  long fresh_steps = 0;
  model<plane_strain> m;
};

/// The march of slope `s`; with `fresh`, the fresh-model bisection too; with a `vtk_dir`, the
/// stable angles and the state at failure as ParaView files (timestep = beta in degrees).
case_outcome run_case(const tilt_slope& s, bool fresh, const std::string& vtk_dir = {}) {
  auto m = build_tilt_model(s);
  dynamic_relaxation<mohr_coulomb_law, local_damping> st;
  const auto opt = tilt_settings();
  std::optional<io::vtk_writer> vtk;
  if (!vtk_dir.empty()) vtk.emplace(vtk_dir, s.name);
  auto r = tilt_until_failure(st, m, opt, [&](const tilt_stage& stage, const auto& model) {
    if (vtk && stage.relax.verdict == verdict::stable)
      vtk->write_stage(model, stage.beta * to_deg, "stable");
  });
  if (vtk && r.failed)
    vtk->write_stage(m, r.failure_angle * to_deg,
                     std::string("failed: ") + to_string(r.kinematics.mode));
  double f = NAN;
  long fs = 0;
  if (fresh && r.failed) {
    auto m2 = build_tilt_model(s);
    // A bracket 0.5 deg wider than the march's on each side: four bisections to 0.1 deg.
    f = bisect_failure_angle(st, m2, r.last_stable - 0.5 * opt.coarse_step,
                             r.failure_angle + 0.5 * opt.coarse_step, opt, &fs);
  }
  return {std::move(r), f, fs, std::move(m)};
}

void plot_case(const case_outcome& o, const tilt_slope& s, const std::string& base,
               const std::string& title) {
  const auto& k = o.march.kinematics;
  io::write_file_atomic(base + "_initial.dat",
                        example::outlines(o.m, [](int b) { return b == 0 ? NAN : 0.0; }));
  // Outlines drawn where the blocks are at failure, displacements magnified to be seen.
  std::ostringstream moved;
  moved.precision(8);
  const double scale = 5.0;
  for (int b = 1; b < o.m.num_blocks(); ++b) {
    const auto& ol = o.m.shape(b).outline;
    const auto c = o.m.centroid(b);
    const auto u = o.m.displacement(b);
    const double th = o.m.rotation(b)(0);
    const int cls = k.motion.empty() ? 0 : static_cast<int>(k.motion[static_cast<std::size_t>(b)]);
    for (std::size_t i = 0; i <= ol.size(); ++i) {
      const auto p = ol[i % ol.size()];
      const Eigen::Vector2d r = p - c;
      const Eigen::Vector2d q = p + scale * (u + th * Eigen::Vector2d(-r.y(), r.x()));
      moved << q.x() << "," << q.y() << "," << cls << "\n";
    }
    moved << "\n";
  }
  io::write_file_atomic(base + "_moved.dat", moved.str());
  const double L = s.total_length(), H = s.height;
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900," << static_cast<int>(900 * (H + 0.25) / (L + 0.3))
     << " font ',10'\nset output '" << base << ".png'\n"
     << "set title \"" << title << "\"\nset size ratio -1\n"
     << "set xrange [" << -0.15 << ":" << L + 0.15 << "]\nset yrange [-0.05:" << H + 0.2 << "]\n"
     << "set xlabel 'y along the table (m), downhill to the left'\nset ylabel 'z (m)'\n"
     << "set key top right opaque\nset datafile separator ','\n"
     << "set object 1 rect from " << -0.15 << ",-0.05 to " << L + 0.15
     << ",0 fc rgb 'gray80' fs solid noborder\n"
     << "plot ";
  // One curve per class that some block shows (an empty one would only warn).
  const char* colour[3] = {"gray50", "blue", "red"};
  std::string file = "'" + base + "_moved.dat'";
  for (const auto w : {block_motion::stays, block_motion::slides, block_motion::rotates}) {
    const int i = static_cast<int>(w);
    if (std::count(k.motion.begin() + 1, k.motion.end(), w) == 0) continue;
    gp << file << " using 1:($3==" << i << "?$2:1/0) with lines lw 2 lc rgb '" << colour[i]
       << "' title '" << to_string(w) << "'";
    file = ", ''";
  }
  gp << ", '" << base << "_initial.dat' using 1:2 with lines lw 0.5 dt 3 lc rgb 'gray60' title "
     << "'at rest'\n";
  example::gnuplot(base + ".gp", gp.str());
}

/// A run of the sensitivity table: one case with one choice changed.
struct variant {
  int case_number;
  std::string knob, value;
  tilt_slope slope;
};

/// The choices the paper does not pin down (docs/TILT.md), each changed alone from the preset.
std::vector<variant> sensitivity_variants() {
  std::vector<variant> v;
  for (int c = 1; c <= 5; ++c) {
    const auto base = paper_tilt_case(c);
    for (const double h : {0.4, 0.6}) {
      auto s = base;
      s.height = h;
      v.push_back({c, "height_m", example::fixed(h, 1), s});
    }
    const bool stepped_big = c == 2 || c == 5;
    // Shorter and longer slopes (more columns); a staircase of five big layers needs 0.5 m.
    for (const double l : {stepped_big ? 0.5 : 0.4, 0.8}) {
      auto s = base;
      s.front.length = l;
      v.push_back({c, "front_length_m", example::fixed(l, 1), s});
    }
    if (base.front.joints == tilt_joints::stepped) {
      auto s = base;
      s.front.front = tilt_front::flush;
      v.push_back({c, "front_shape", "flush", s});
    }
    auto s = base;
    s.interface.normal_stiffness = 10e9;
    s.interface.shear_stiffness = 4e9;
    v.push_back({c, "kn_gpa_per_m", "10", s});
  }
  for (const double l : {0.15, 0.45}) {
    auto s = paper_tilt_case(5);
    s.back->length = l;
    v.push_back({5, "back_length_m", example::fixed(l, 2), s});
  }
  auto s = paper_tilt_case(5);
  s.back->block_length = s.back->block_height = medium_block().length;
  v.push_back({5, "back_blocks", "medium 0.1", s});
  return v;
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string sens_text, parallel_text = "across";
  const auto opt = example::parse_with(
      argc, argv, "table4",
      {{"--sensitivity", "1 = also run the geometry sensitivity table (default 1; 0 with --quick)",
        &sens_text, example::one_of({"0", "1"})},
       example::parallel_option(&parallel_text)});
  example::apply_threads(opt);
  const bool sensitivity = sens_text.empty() ? !opt.quick : sens_text == "1";
  const std::string dir = opt.out;
  const auto variants = sensitivity ? sensitivity_variants() : std::vector<variant>{};
  // Jobs 0-4: the five cases with their fresh bisections; then the sensitivity runs.
  const std::size_t n = 5 + variants.size();
  std::vector<std::optional<case_outcome>> outcome(n);
  std::vector<double> cost(n, 1.0);
  for (std::size_t i = 0; i < 5; ++i)
    cost[i] = 4.0;
  const auto mode = example::run_jobs(n, cost, parallel_text, [&](std::size_t i) {
    const bool main_case = i < 5;
    const auto s = main_case ? paper_tilt_case(static_cast<int>(i) + 1) : variants[i - 5].slope;
    outcome[i].emplace(run_case(s, main_case, main_case ? dir + "/vtk" : std::string()));
    if (main_case) {
      const auto& o = *outcome[i];
      example::say("case " + std::to_string(i + 1) + ": failed at " +
                   example::fixed(o.march.failure_angle * to_deg, 1) + " deg (" + o.march.reason +
                   "), " + to_string(o.march.kinematics.mode) + ", " +
                   std::to_string(o.march.steps) + " steps over " +
                   std::to_string(o.march.stages.size()) + " angles; fresh bisection " +
                   example::fixed(o.fresh * to_deg, 1) + " deg (" + std::to_string(o.fresh_steps) +
                   " steps); dt " + example::fixed(o.march.stages.back().relax.dt * 1e6, 1) +
                   " us, " + std::to_string(o.m.num_blocks() - 1) + " blocks\n");
    }
  });
  example::csv out("case,exp_min_deg,exp_max_deg,dem_paper_deg,lem_deg,fdem_deg,mode");
  example::text_table t;
  t.head = {"case", "experiment (deg)", "paper DEM",        "LEM", "fdem (deg)", "fresh bisection",
            "mode", "paper mode",       "against the range"};
  for (int c = 1; c <= 5; ++c) {
    const auto& o = *outcome[static_cast<std::size_t>(c - 1)];
    const auto& p = paper[c - 1];
    const double f = o.march.failure_angle * to_deg;
    const std::string md = to_string(o.march.kinematics.mode);
    out.row(c, p.exp_min, p.exp_max, p.dem, p.lem, example::fixed(f, 1), md);
    const bool in = f >= p.exp_min - 1e-9 && f <= p.exp_max + 1e-9;
    std::ostringstream range;
    range << p.exp_min << "-" << p.exp_max;
    t.add({std::to_string(c), range.str(), example::fixed(p.dem, 1), example::fixed(p.lem, 0),
           example::fixed(f, 1), example::fixed(o.fresh * to_deg, 1), md, p.mode,
           in ? "inside"
              : (f < p.exp_min ? "below by " + example::fixed(p.exp_min - f, 2)
                               : "above by " + example::fixed(f - p.exp_max, 2))});
    plot_case(o, paper_tilt_case(c), dir + "/fig15_case" + std::to_string(c),
              "Case " + std::to_string(c) + " at failure, beta " + example::fixed(f, 1) +
                  " deg: " + md + " (displacements x5)");
  }
  out.write(dir + "/table4.csv");
  std::cout << "\nTable 4: failure angles of the tilt-table slopes (plane strain, 0.5 m high, "
               "0.6 m long; first failed angle of a 0.1 deg march)\n";
  t.print();
  if (sensitivity) {
    example::csv sens("case,knob,value,fdem_deg,base_deg,change_deg,mode");
    example::text_table ts;
    ts.head = {"case", "choice", "value", "fdem (deg)", "change (deg)", "mode"};
    for (std::size_t i = 5; i < n; ++i) {
      const auto& v = variants[i - 5];
      const auto& o = outcome[i]->march;
      const double f = o.failed ? o.failure_angle * to_deg : NAN;
      const double base =
          outcome[static_cast<std::size_t>(v.case_number - 1)]->march.failure_angle * to_deg;
      const std::string md = to_string(o.kinematics.mode);
      sens.row(v.case_number, v.knob, v.value, example::fixed(f, 1), example::fixed(base, 1),
               example::fixed(f - base, 1), md);
      ts.add({std::to_string(v.case_number), v.knob, v.value, example::fixed(f, 1),
              (f >= base ? "+" : "") + example::fixed(f - base, 1), md});
    }
    sens.write(dir + "/table4_sensitivity.csv");
    std::cout << "\nSensitivity: each choice changed alone from the preset (docs/TILT.md)\n";
    ts.print();
  }
  std::cout << "CSV " << dir << "/table4.csv" << (sensitivity ? ", table4_sensitivity.csv" : "")
            << ", plots " << dir << "/fig15_case*.png, ParaView " << dir
            << "/vtk/case*_blocks.pvd\njobs: " << fdem::sweep::to_string(mode)
            << "; wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "table4: " << e.what() << "\n";
  return 2;
}
