// Probability of failure of a vertical cut: a Monte Carlo over the joints' cohesion and friction
// (lognormal and truncated normal, correlated), their tensile strength and the joint sets'
// plane positions (uniform over a spacing), one DEM critical depth per realisation, run as a
// resumable sweep (so --shard K/N and mpirun apply). Each realisation's slope holds the
// triangular wedge of its own Eq. 9 depth (as Fig. 13's do). Writes the realisations
// (probability_points.csv: inputs, Ds and its bracket, Eq. 9's Ds), the fragility curves
// P(Ds < D) of the DEM and of Eq. 9 on the same inputs with 95 % Wilson bands
// (probability_fragility.csv) and the quantiles of Ds, and plots both (probability.png).
#include "common/sweep_support.hpp"

#include "fdem/lem/plane_failure.hpp"
#include "fdem/stochastic/fragility.hpp"
#include "fdem/stochastic/uncertainty.hpp"

#include <algorithm>
#include <iostream>
#include <sstream>

using namespace fdem;

namespace {

constexpr double alpha_deg = 45;

/// The study's settings, from the command line.
struct study {
  stochastic::uncertainty u;
  double theta_deg = 65;
  int sets = 1;
  std::size_t realisations = 200;

  /// The settings that change a realisation's row.
  std::string signature() const {
    std::ostringstream os;
    os.precision(10);
    auto d = [&](const char* n, const stochastic::distribution& x) {
      os << "; " << n << " " << to_string(x.kind) << " " << x.mean << " " << x.stdev << " [" << x.lo
         << ", " << x.hi << "]";
    };
    os << "; probability theta " << theta_deg << " alpha " << alpha_deg << " sets " << sets
       << " seed " << u.seed;
    d("c", u.cohesion);
    d("phi", u.friction_angle);
    d("t", u.tensile_strength);
    os << "; rho " << u.correlation << "; offsets ";
    for (std::size_t k = 0; k < 3; ++k)
      os << (k < u.random_offsets.size() && u.random_offsets[k]);
    return os.str();
  }
};

/// Eq. 9's critical depth of realisation r (theta > phi always holds: phi is truncated below
/// theta, checked at start).
double eq9_depth(const study& st, const stochastic::realisation& r) {
  return lem::critical_depth_triangle(deg(st.theta_deg), {r.cohesion, r.friction_angle},
                                      example::unit_weight)
      .depth;
}

/// The slope of realisation r: tall enough for its own Eq. 9 wedge.
slope_geometry geometry_of(const study& st, const stochastic::realisation& r) {
  return slope_geometry::holding_triangle(deg(alpha_deg), deg(st.theta_deg), eq9_depth(st, r));
}

std::vector<std::string> columns() {
  return {"cohesion_mpa", "phi_deg",  "tensile_mpa", "shift1",       "shift2", "shift3",
          "ds_lem_m",     "height_m", "ds_dem_m",    "failed_dem_m", "stages", "steps"};
}

} // namespace

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string n_text, sets_text, theta_text, seed_text,
      c_mean = "0.13", c_cov = "0.25", phi_mean = "30", phi_sd = "3", rho = "-0.5", t_mean = "0.6",
      t_sd = "0.1", offsets = "on";
  const auto cli = example::parse_sweep_cli(
      argc, argv, "probability",
      {{"--realisations", "number of realisations (default 200; 12 with --quick)", &n_text,
        example::number_in(1, 1e6)},
       {"--sets", "1 (set 1 jointed, the others intact) or 3 (all jointed); default 1", &sets_text,
        example::one_of({"1", "3"})},
       {"--theta", "deg, dip of set 1 (default 65)", &theta_text,
        example::number_in(0, 90, true, true, "deg")},
       {"--seed", "seed of the study (default 1): realisation i is the same for any rank count",
        &seed_text, example::number_in(0, 9e15)},
       {"--cohesion-mean", "MPa, mean joint cohesion (lognormal, truncated to [0.5, 2] x mean)",
        &c_mean, example::positive("MPa")},
       {"--cohesion-cov", "coefficient of variation of the cohesion (default 0.25)", &c_cov,
        example::positive()},
       {"--phi-mean", "deg, mean joint friction angle (normal, truncated to +-3 sd)", &phi_mean,
        example::number_in(0, 90, false, true, "deg")},
       {"--phi-sd", "deg, its standard deviation (default 3)", &phi_sd, example::positive("deg")},
       {"--rho", "correlation of the cohesion and friction scores (default -0.5)", &rho,
        example::number_in(-1, 1, true, true)},
       {"--tensile-mean", "MPa, mean joint tensile strength (normal, truncated to +-3 sd, >= 0)",
        &t_mean, example::non_negative("MPa")},
       {"--tensile-sd", "MPa, its standard deviation (default 0.1)", &t_sd,
        example::positive("MPa")},
       {"--offsets", "on|off: the jointed sets' planes uniform over one spacing (default on)",
        &offsets, example::one_of({"on", "off"})}});
  study st;
  st.realisations = cli.base.quick ? 12 : 200;
  if (!n_text.empty()) {
    const double n = example::number("--realisations", n_text);
    if (!(n >= 1 && n <= 1e6 && n == std::floor(n)))
      throw std::invalid_argument("--realisations " + n_text +
                                  " must be a whole number in [1, 1e6]");
    st.realisations = static_cast<std::size_t>(n);
  }
  if (!sets_text.empty()) {
    if (sets_text != "1" && sets_text != "3")
      throw std::invalid_argument("--sets " + sets_text + " must be 1 or 3");
    st.sets = sets_text == "1" ? 1 : 3;
  }
  if (!theta_text.empty()) st.theta_deg = example::number("--theta", theta_text);
  if (!seed_text.empty()) {
    const double s = example::number("--seed", seed_text);
    if (!(s >= 0 && s <= 9e15 && s == std::floor(s)))
      throw std::invalid_argument("--seed " + seed_text + " must be a whole number >= 0");
    st.u.seed = static_cast<std::uint64_t>(s);
  }
  if (offsets != "on" && offsets != "off")
    throw std::invalid_argument("--offsets " + offsets + " must be on or off");
  const double cm = example::number("--cohesion-mean", c_mean) * 1e6;
  const double pm = example::number("--phi-mean", phi_mean),
               ps = example::number("--phi-sd", phi_sd);
  const double tm = example::number("--tensile-mean", t_mean) * 1e6,
               ts = example::number("--tensile-sd", t_sd) * 1e6;
  st.u.cohesion = stochastic::distribution::lognormal(
      cm, cm * example::number("--cohesion-cov", c_cov), 0.5 * cm, 2 * cm);
  st.u.friction_angle = stochastic::distribution::normal(
      deg(pm), deg(ps), deg(std::max(0.0, pm - 3 * ps)), deg(pm + 3 * ps));
  st.u.tensile_strength =
      stochastic::distribution::normal(tm, ts, std::max(0.0, tm - 3 * ts), tm + 3 * ts);
  st.u.correlation = example::number("--rho", rho);
  st.u.sampled_sets.assign(static_cast<std::size_t>(st.sets), true);
  st.u.random_offsets.assign(static_cast<std::size_t>(st.sets), offsets == "on");
  st.u.validate();
  if (!(deg(st.theta_deg) > st.u.friction_angle.hi && st.theta_deg < 90))
    throw std::invalid_argument("--theta " + example::fixed(st.theta_deg) +
                                " must exceed the largest friction angle (" +
                                example::fixed(pm + 3 * ps) + " deg) and be below 90");

  auto c = cli;
  c.extra_signature = st.signature();
  std::vector<double> index;
  for (std::size_t i = 0; i < st.realisations; ++i)
    index.push_back(static_cast<double>(i));
  const auto r = example::run_points(
      c, "probability", sweep::grid({{"realisation", index}}), columns(),
      [&](const sweep::point& p, const sweep::point_context&) {
        const auto real =
            stochastic::sample(st.u, static_cast<std::uint64_t>(p.get("realisation")));
        const auto g = geometry_of(st, real);
        const auto base = example::scene(g, st.theta_deg, example::joint(0.1, 30), st.sets, c.dem);
        const auto dem = example::dem_row(stochastic::apply(base, st.u, real), c);
        return std::vector<double>{real.cohesion / 1e6,
                                   real.friction_angle / deg(1),
                                   real.tensile_strength / 1e6,
                                   real.shift(0),
                                   real.shift(1),
                                   real.shift(2),
                                   eq9_depth(st, real),
                                   g.height(),
                                   dem[0],
                                   dem[1],
                                   dem[3],
                                   dem[4]};
      },
      [&](const sweep::point& p) { // ~ blocks: the slope's area
        const auto g = geometry_of(
            st, stochastic::sample(st.u, static_cast<std::uint64_t>(p.get("realisation"))));
        return g.height() * g.width;
      });

  std::vector<double> ds_dem, ds_lem;
  double deepest = 0;
  for (std::size_t k = 0; k < st.realisations; ++k) {
    ds_dem.push_back(r.value(k, "ds_dem_m"));
    ds_lem.push_back(r.value(k, "ds_lem_m"));
    deepest = std::max({deepest, r.value(k, "height_m")});
  }
  const std::string dir = c.base.out;
  example::csv frag("depth_m,p_dem,p_dem_lo,p_dem_hi,p_lem,p_lem_lo,p_lem_hi");
  for (double d = 0; d <= deepest + 1e-9; d += 0.5) {
    const auto pd = stochastic::failure_probability(ds_dem, d),
               pl = stochastic::failure_probability(ds_lem, d);
    frag.row(d, pd.p, pd.lo, pd.hi, pl.p, pl.lo, pl.hi);
  }
  frag.write(dir + "/probability_fragility.csv");

  double plot_to = 0; // past the deepest critical depth
  for (std::size_t k = 0; k < st.realisations; ++k)
    for (double d : {ds_dem[k], ds_lem[k]})
      if (std::isfinite(d)) plot_to = std::max(plot_to, 10 * std::ceil(d / 10 + 0.5));
  if (plot_to == 0) plot_to = deepest;
  const std::string label = st.sets == 1 ? "set 1 jointed" : "sets 1-3 jointed";
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1400,600 font ',11'\n"
     << "set output '" << dir << "/probability.png'\n"
     << "set datafile separator ','\nset multiplot layout 1,2 title 'Probability of failure of a "
        "vertical cut: theta "
     << st.theta_deg << " deg, " << label << ", " << st.realisations << " realisations'\n"
     << "set xlabel 'excavation depth D (m)'\nset ylabel 'P(failure | D) = P(Ds < D)'\n"
     << "set key right bottom\nset grid\nset yrange [0:1]\nset xrange [0:" << plot_to << "]\n"
     << "plot '" << dir << "/probability_fragility.csv' skip 1 using 1:3:4 with filledcurves "
     << "fc rgb '#a0c0ff' fs transparent solid 0.5 title 'DEM 95 % Wilson band', "
     << "'' skip 1 using 1:2 with lines lw 2 lc rgb 'blue' title 'fdem DEM', "
     << "'' skip 1 using 1:6:7 with filledcurves fc rgb '#ffc0a0' fs transparent solid 0.5 "
     << "title 'LEM 95 % band', '' skip 1 using 1:5 with lines lw 2 dt 2 lc rgb 'red' "
     << "title 'LEM Eq. 9, same inputs'\n"
     << "set xlabel 'critical depth Ds (m)'\nset ylabel 'realisations per 2 m'\nset yrange [0:*]\n"
     << "set key right top\nset style fill solid 0.6\nset boxwidth 0.9\nset xrange [0:" << plot_to
     << "]\nbin(x) = 2 * floor(x / 2)\n"
     << "plot '" << dir << "/probability_points.csv' skip 1 using (bin($10) + 0.5):(1) smooth "
     << "frequency with boxes lc rgb 'blue' title 'fdem DEM', '' skip 1 using (bin($8) + 1.5):(1) "
        "smooth frequency with boxes lc rgb 'red' title 'LEM Eq. 9'\n"
     << "unset multiplot\n";
  example::gnuplot(dir + "/probability.gp", gp.str());

  std::size_t dem_none = 0;
  for (double d : ds_dem)
    dem_none += std::isnan(d);
  std::cout << "Probability of failure: theta " << st.theta_deg << " deg, alpha " << alpha_deg
            << " deg, " << label << ", " << st.realisations << " realisations (seed " << st.u.seed
            << "), block spacing " << c.dem.spacing << " m, resolution " << c.dem.resolution
            << " m\n";
  if (dem_none > 0)
    std::cout << dem_none << " realisation(s) did not fail in the DEM up to their slope's crest\n";
  // Ds is the deepest stable depth; the DEM's true critical depth lies in (Ds, failed], so the
  // bracket's midpoint is its unbiased estimate at the search's resolution.
  std::vector<double> mid_dem;
  for (std::size_t k = 0; k < st.realisations; ++k)
    mid_dem.push_back(0.5 * (ds_dem[k] + r.value(k, "failed_dem_m")));
  example::text_table t{{"quantile", "fdem DEM Ds [m]", "DEM bracket midpoint [m]", "LEM Eq. 9 [m]",
                         "Ds vs LEM", "midpoint vs LEM"},
                        {}};
  for (double q : {0.05, 0.25, 0.5, 0.75, 0.95}) {
    const double a = stochastic::depth_quantile(ds_dem, q),
                 m = stochastic::depth_quantile(mid_dem, q),
                 b = stochastic::depth_quantile(ds_lem, q);
    t.add({example::fixed(100 * q, 0) + " %", example::fixed(a), example::fixed(m),
           example::fixed(b), example::percent(a, b), example::percent(m, b)});
  }
  t.print();
  std::cout << "\n";
  example::text_table f{{"D [m]", "P DEM (95 % band)", "P LEM (95 % band)"}, {}};
  for (double d : {20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0}) {
    const auto pd = stochastic::failure_probability(ds_dem, d),
               pl = stochastic::failure_probability(ds_lem, d);
    auto cell = [](const stochastic::proportion& p) {
      return example::fixed(p.p, 3) + " (" + example::fixed(p.lo, 3) + "-" +
             example::fixed(p.hi, 3) + ")";
    };
    f.add({example::fixed(d, 0), cell(pd), cell(pl)});
  }
  f.print();
  std::cout << "wrote " << dir
            << "/probability_points.csv, probability_fragility.csv, "
               "probability.png\nwall time: "
            << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "probability: " << e.what() << "\n";
  return 2;
}
