// `fdem probability SCENE [--fresh] [--shard K/N | --merge-shards N]`: a Monte Carlo of the
// scene's critical depth over the inputs its [uncertainty] table varies (joint cohesion and
// friction, correlated; tensile strength; plane offsets), one critical-depth search per
// realisation, run as a resumable sweep (a rerun resumes; realisation i draws the same inputs on
// any thread count). Beside the DEM, Eq. 9 on the same inputs (the LEM's triangular wedge on
// set `lem_set`'s dip). Writes probability_points.csv (per realisation: inputs, Eq. 9's Ds, the
// DEM's Ds and bracket, each joint set's broken and slipping points at the start),
// probability_fragility.csv (P(Ds < D) with 95 % Wilson bands, DEM and LEM) and probability.json
// (quantiles of Ds with the order-statistic band of the median).
#include "cmd_probability.hpp"

#include "fdem/io/uncertainty_file.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/stochastic/fragility.hpp"
#include "fdem/sweep/shard.hpp"
#include "fdem/sweep/sweep.hpp"

#include <cstdint>

namespace runner {

namespace {

struct probability_request {
  bool fresh = false;
  std::string shard;
  std::size_t merge_shards = 0;
};

/// The scene's settings as one line (FNV-1a of the parsed TOML without `realisations`, so that
/// more realisations resume the earlier ones): a file written under other settings is set aside.
std::string settings_signature(const fdem::io::scene_document& doc) {
  toml::table copy = doc.root;
  if (auto* t = copy["uncertainty"].as_table()) t->erase("realisations");
  std::ostringstream text;
  text << copy;
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : text.str())
    h = (h ^ c) * 1099511628211ULL;
  std::ostringstream os;
  os << "fdem " << fdem::version() << "; probability; scene " << std::hex << h;
  return os.str();
}

/// Eq. 9's critical depth [m] of realisation r on set `lem_set`'s dip (NaN: no wedge slides).
double eq9_depth(const fdem::scene& s, int lem_set, const fdem::scene& realised) {
  const auto& set = realised.sets[static_cast<std::size_t>(lem_set - 1)];
  const auto& m = set.material;
  if (!(set.dip > 0 && set.dip < fdem::deg(90))) return NAN;
  const auto r =
      fdem::lem::critical_depth_triangle(set.dip, {m.cohesion, m.friction_angle}, s.unit_weight);
  return r.exists ? r.depth : NAN;
}

/// A depth with one decimal ("none": nothing failed, or no LEM column).
std::string metres(double v) {
  if (!std::isfinite(v)) return "none";
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << v;
  return os.str();
}

template <class Space, class Law, class Damping>
int probability(const fdem::io::scene_document& doc, const probability_request& rq,
                runner_context& ctx) {
  const auto& s = doc.scene;
  const auto ud = fdem::io::read_uncertainty_table(doc);
  const auto& u = ud.u;
  const std::size_t nsets = s.sets.size();

  std::vector<double> index;
  for (std::size_t i = 0; i < ud.realisations; ++i)
    index.push_back(static_cast<double>(i));
  std::vector<std::string> columns{"cohesion_mpa", "phi_deg", "tensile_mpa"};
  for (std::size_t k = 0; k < nsets; ++k)
    columns.push_back("shift" + std::to_string(k + 1));
  for (const char* c : {"ds_lem_m", "ds_dem_m", "failed_dem_m", "stages", "steps"})
    columns.emplace_back(c);
  for (std::size_t k = 0; k < nsets; ++k)
    for (const char* c : {"_start_points", "_start_broken", "_start_slipping"})
      columns.push_back("set" + std::to_string(k + 1) + c);
  fdem::io::make_directories(ctx.out);
  fdem::sweep::sweep_spec spec{"probability", ctx.out + "/probability_points.csv",
                               fdem::sweep::grid({{"realisation", index}}), columns};
  fdem::sweep::sweep_options o;
  o.threads = fdem::parallel::max_threads();
  o.fresh = rq.fresh;
  o.signature = settings_signature(doc);
  o.log = ctx.quiet ? nullptr : &std::cerr;
  o.carriage_return = ::isatty(2) != 0;
  if (!ctx.quiet)
    std::cerr << "fdem probability: " << s.name << ": " << combination_text(s) << ", "
              << ud.realisations << " realisations (seed " << u.seed << ")\n";

  const auto problem = [&](const fdem::sweep::point& p, const fdem::sweep::point_context&) {
    const auto real = fdem::stochastic::sample(u, static_cast<std::uint64_t>(p.get("realisation")));
    const fdem::scene si = fdem::stochastic::apply(s, u, real);
    auto prepared = prepare<Space>(si);
    auto stepper = fdem::scene_stepper<Law, Damping>(si);
    const auto r = fdem::critical_depth(prepared, stepper);
    std::vector<double> row{real.cohesion / 1e6, real.friction_angle / fdem::deg(1),
                            real.tensile_strength / 1e6};
    for (std::size_t k = 0; k < nsets; ++k)
      row.push_back(real.shift(k));
    row.push_back(ud.lem_set > 0 ? eq9_depth(s, ud.lem_set, si) : NAN);
    row.push_back(r.found ? r.depth : NAN);
    row.push_back(r.found ? r.failed_depth : NAN);
    row.push_back(static_cast<double>(r.stages));
    row.push_back(static_cast<double>(r.steps));
    // The start state (depth 0) of this realisation, per joint set.
    for (std::size_t k = 0; k < nsets; ++k) {
      const bool have = !r.history.empty() && k < r.history.front().point_states.size();
      const auto p0 = have ? r.history.front().point_states[k] : fdem::set_point_state{};
      row.push_back(have ? p0.points : NAN);
      row.push_back(have ? p0.broken : NAN);
      row.push_back(have ? p0.slipping : NAN);
    }
    return row;
  };

  if (rq.merge_shards > 0) {
    fdem::sweep::merge_shards(spec, rq.merge_shards, {}, o.signature);
    std::cout << "merged " << rq.merge_shards << " shard(s) into " << spec.csv_path << "\n";
  }
  const bool sharded = !rq.shard.empty();
  const auto shard = sharded ? fdem::sweep::parse_shard(rq.shard) : fdem::sweep::shard_id{};
  const auto run_spec = sharded ? fdem::sweep::shard_spec(spec, shard, {}) : spec;
  const auto res = fdem::sweep::run_sweep(run_spec, problem, o);
  if (!res.complete) {
    for (const auto& e : res.errors)
      std::cerr << "fdem probability: " << e << "\n";
    std::cerr << "fdem probability: " << res.remaining
              << " realisation(s) without a result; rerun to resume\n";
    return exit_no_answer;
  }
  if (sharded) {
    std::cout << "shard " << shard.index << "/" << shard.count << " complete in "
              << run_spec.csv_path << "; when every shard is, run with --merge-shards "
              << shard.count << "\n";
    return exit_ok;
  }

  std::vector<double> ds_dem, ds_lem, mid_dem;
  for (std::size_t k = 0; k < ud.realisations; ++k) {
    ds_dem.push_back(res.value(k, "ds_dem_m"));
    ds_lem.push_back(res.value(k, "ds_lem_m"));
    mid_dem.push_back(0.5 * (ds_dem.back() + res.value(k, "failed_dem_m")));
  }
  const double deepest = fdem::excavation_max_depth(s);
  example::csv frag("depth_m,p_dem,p_dem_lo,p_dem_hi,p_lem,p_lem_lo,p_lem_hi");
  for (int i = 0; i * ud.fragility_step <= deepest + 1e-9; ++i) {
    const double d = i * ud.fragility_step;
    const auto pd = fdem::stochastic::failure_probability(ds_dem, d),
               pl = fdem::stochastic::failure_probability(ds_lem, d);
    frag.row(d, pd.p, pd.lo, pd.hi, pl.p, pl.lo, pl.hi);
  }

  std::size_t dem_none = 0, lem_none = 0;
  for (std::size_t k = 0; k < ud.realisations; ++k) {
    dem_none += std::isnan(ds_dem[k]);
    lem_none += std::isnan(ds_lem[k]);
  }
  auto j = summary_head(ctx, doc, "probability");
  json study = json::object();
  study.integer("realisations", static_cast<long long>(ud.realisations))
      .integer("seed", static_cast<long long>(u.seed))
      .integer("lem_set", ud.lem_set)
      .integer("dem_no_failure", static_cast<long long>(dem_none))
      .integer("lem_no_failure", static_cast<long long>(lem_none))
      .integer("resumed", static_cast<long long>(res.resumed))
      .integer("computed", static_cast<long long>(res.computed));
  j.sub("study", study);
  json quant = json::array();
  std::ostringstream t;
  t << "quantile   DEM Ds [m]   DEM bracket midpoint [m]   Eq. 9 [m]\n";
  for (const double q : {0.05, 0.25, 0.5, 0.75, 0.95}) {
    const double a = fdem::stochastic::depth_quantile(ds_dem, q),
                 m = fdem::stochastic::depth_quantile(mid_dem, q),
                 b = ud.lem_set > 0 ? fdem::stochastic::depth_quantile(ds_lem, q) : NAN;
    json e = json::object();
    e.num("q", q).num("ds_dem_m", a).num("midpoint_dem_m", m).num("ds_lem_m", b);
    quant.add("", e.text());
    t << std::setw(6) << 100 * q << " %" << std::setw(13) << metres(a) << std::setw(27) << metres(m)
      << std::setw(12) << metres(b) << "\n";
  }
  j.sub("quantiles", quant);
  const auto band = fdem::stochastic::quantile_band(ds_dem, 0.5);
  json med = json::object();
  med.num("median_dem_m", fdem::stochastic::depth_quantile(ds_dem, 0.5))
      .add("band_95_m", "[" + json::number(band.first) + ", " + json::number(band.second) + "]");
  if (ud.lem_set > 0) {
    const auto lb = fdem::stochastic::quantile_band(ds_lem, 0.5);
    med.num("median_lem_m", fdem::stochastic::depth_quantile(ds_lem, 0.5))
        .add("band_lem_95_m", "[" + json::number(lb.first) + ", " + json::number(lb.second) + "]");
  }
  j.sub("median", med);
  j.num("wall_seconds", ctx.clock.seconds());
  const std::string fcsv = write_result(ctx, "probability_fragility.csv", frag.text());
  const std::string js = write_result(ctx, "probability.json", j.text() + "\n");

  std::ostringstream os;
  os << s.name << ": " << ud.realisations << " realisations (" << res.resumed << " resumed, "
     << res.computed << " computed), median DEM Ds "
     << metres(fdem::stochastic::depth_quantile(ds_dem, 0.5)) << " m (95 % band "
     << metres(band.first) << "-" << metres(band.second) << " m)";
  if (ud.lem_set > 0)
    os << ", Eq. 9 " << metres(fdem::stochastic::depth_quantile(ds_lem, 0.5)) << " m";
  os << "\n";
  if (dem_none > 0) os << dem_none << " realisation(s) did not fail up to the plan's last stage\n";
  std::cout << os.str();
  std::cout << t.str();
  std::cout << "results " << spec.csv_path << ", " << fcsv << ", " << js << "\n";
  return exit_ok;
}

} // namespace

void add_probability_command(CLI::App& app, runner_context& ctx, int& exit_status) {
  auto* cmd = app.add_subcommand(
      "probability", "the probability of failure: a Monte Carlo of the critical depth over the "
                     "scene's [uncertainty] table (docs/SCENES.md)");
  add_common_options(*cmd, ctx);
  static probability_request rq;
  cmd->add_flag("--fresh", rq.fresh, "start over instead of resuming probability_points.csv");
  auto* shard = cmd->add_option("--shard", rq.shard,
                                "K/N: run shard K of N into probability_points.shard-K-of-N.csv");
  cmd->add_option("--merge-shards", rq.merge_shards,
                  "N: check and merge the N shard files, then write the curves")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000000}))
      ->excludes(shard);
  cmd->callback([&ctx, &exit_status] {
    exit_status = guarded("probability", [&ctx] {
      const auto doc = load_scene(ctx);
      if (!rq.shard.empty()) fdem::sweep::parse_shard(rq.shard); // refused before any run
      return dispatch(doc.scene, [&](auto types) {
        using C = decltype(types);
        return probability<typename C::space, typename C::law, typename C::damping>(doc, rq, ctx);
      });
    });
  });
}

} // namespace runner
