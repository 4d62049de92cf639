// Bad input: every parameter out of its domain is refused with fdem::invalid_parameter
// whose message names the parameter and the bad value, before it can turn into a NaN, a hang or
// a silent wrong answer; conditions that are legitimate but have no answer (LEM theta <= phi, a
// model with nothing fixed) are reported, not thrown.
#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

using Catch::Contains;
using fdem::deg;

namespace {

constexpr double nan_ = std::numeric_limits<double>::quiet_NaN();
constexpr double inf_ = std::numeric_limits<double>::infinity();

using shape2 = fdem::block_shape<fdem::plane_strain>;
using model2 = fdem::model<fdem::plane_strain>;

shape2 rect(double y0, double z0, double y1, double z1, int tag = 0) {
  return {fdem::rectangle(y0, z0, y1, z1), {tag, tag, tag, tag}};
}

/// The paper's three sets for theta = 65 deg, 2 m spacing (3D-independent).
std::vector<fdem::joint_set> paper_sets() {
  fdem::slope_scene s;
  return s.joint_sets();
}

fdem::prism_domain square_domain(double size = 10.0, double length_x = 10.0) {
  return {fdem::rectangle(0, 0, size, size), length_x};
}

/// A block on a fixed base (the smallest runnable model).
model2 small_model() {
  model2 m({rect(-1, -1, 2, 0), rect(0, 0, 1, 1)}, {fdem::joint_material{}}, 2650.0);
  m.fix(0);
  return m;
}

/// Applies `mutate` to a copy of `base` and requires `validate(copy)` to throw invalid_parameter
/// whose message contains `name` and `value`.
template <class T, class Mutate, class Validate>
void require_refused(const T& base, Mutate mutate, Validate validate, const std::string& name,
                     const std::string& value) {
  T bad = base;
  mutate(bad);
  INFO("expecting a message naming '" << name << "' = " << value);
  REQUIRE_THROWS_AS(validate(bad), fdem::invalid_parameter);
  REQUIRE_THROWS_WITH(validate(bad), Contains(name) && Contains(name + " = " + value));
}

} // namespace

TEST_CASE("joint sets that are not linearly independent are refused", "[bad_input]") {
  const auto dom = square_domain();
  SECTION("3D: two parallel sets") {
    auto sets = paper_sets();
    sets[1].dip_direction = sets[0].dip_direction;
    sets[1].dip = sets[0].dip;
    REQUIRE_THROWS_WITH(fdem::generate_3d(sets, dom),
                        Contains("det(n1, n2, n3)") && Contains("linearly independent"));
  }
  SECTION("3D: three vertical sets (all normals in one plane)") {
    auto sets = paper_sets();
    for (std::size_t k = 0; k < 3; ++k) {
      sets[k].dip = deg(90);
      sets[k].dip_direction = deg(60.0 * static_cast<double>(k));
    }
    REQUIRE_THROWS_WITH(fdem::generate_3d(sets, dom), Contains("linearly independent"));
  }
  SECTION("plane strain: the two sets cutting the section are parallel") {
    auto sets = paper_sets();
    sets[1].dip_direction = sets[0].dip_direction;
    sets[1].dip = sets[0].dip;
    REQUIRE_THROWS_WITH(fdem::generate_plane_strain(sets, dom),
                        Contains("det(n1, n2)") && Contains("linearly independent"));
  }
  SECTION("3D needs exactly three sets") {
    auto sets = paper_sets();
    sets.pop_back();
    REQUIRE_THROWS_WITH(fdem::generate_3d(sets, dom),
                        Contains("number of joint sets = 2") && Contains("exactly three"));
  }
}

TEST_CASE("zero, negative or NaN spacing is refused, naming the set", "[bad_input]") {
  const auto dom = square_domain();
  for (double s : {0.0, -2.0, nan_, inf_}) {
    auto sets = paper_sets();
    sets[1].spacing = s;
    std::ostringstream v;
    v << s;
    INFO("spacing " << s);
    REQUIRE_THROWS_AS(fdem::generate_3d(sets, dom), fdem::invalid_parameter);
    REQUIRE_THROWS_WITH(fdem::generate_3d(sets, dom),
                        Contains("joint_set.spacing [m] = " + v.str()) && Contains("set2"));
    REQUIRE_THROWS_WITH(fdem::generate_plane_strain(sets, dom), Contains("spacing"));
  }
}

TEST_CASE("NaN or Inf in any joint-set, material or domain parameter is refused", "[bad_input]") {
  const fdem::joint_set set = paper_sets()[0];
  auto check_set = [](const fdem::joint_set& s) { s.validate(); };
  for (double bad : {nan_, inf_, -inf_}) {
    std::ostringstream os;
    os << bad;
    const std::string v = os.str();
    require_refused(
        set, [&](fdem::joint_set& s) { s.dip_direction = bad; }, check_set,
        "joint_set.dip_direction [rad]", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.dip = bad; }, check_set, "joint_set.dip [rad]", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.offset = bad; }, check_set, "joint_set.offset [m]", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.material.normal_stiffness = bad; }, check_set,
        "joint_material.normal_stiffness", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.material.shear_stiffness = bad; }, check_set,
        "joint_material.shear_stiffness", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.material.friction_angle = bad; }, check_set,
        "joint_material.friction_angle [rad]", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.material.cohesion = bad; }, check_set,
        "joint_material.cohesion", v);
    require_refused(
        set, [&](fdem::joint_set& s) { s.material.tensile_strength = bad; }, check_set,
        "joint_material.tensile_strength", v);
    // The domain: a vertex and the extrusion length.
    const fdem::prism_domain dom = square_domain();
    auto check_dom = [](const fdem::prism_domain& d) { d.validate(); };
    require_refused(
        dom, [&](fdem::prism_domain& d) { d.section[2].y() = bad; }, check_dom,
        "prism_domain.section vertex z", v);
    require_refused(
        dom, [&](fdem::prism_domain& d) { d.length_x = bad; }, check_dom,
        "prism_domain.length_x [m]", v);
    // Density, through the model constructor.
    REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1)}, {fdem::joint_material{}}, bad),
                        Contains("density [kg/m^3] = " + v));
  }
  // A bad material inside a model names its index.
  std::vector<fdem::joint_material> mats(2);
  mats[1].cohesion = nan_;
  REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1)}, mats, 2650.0),
                      Contains("joint_material.cohesion = nan") && Contains("material 1"));
}

TEST_CASE("negative stiffness, density or strength is refused", "[bad_input]") {
  const fdem::joint_material mat{};
  auto check = [](const fdem::joint_material& m) { m.validate(); };
  require_refused(
      mat, [](fdem::joint_material& m) { m.normal_stiffness = -1e9; }, check,
      "joint_material.normal_stiffness", "-1000000000");
  require_refused(
      mat, [](fdem::joint_material& m) { m.shear_stiffness = 0.0; }, check,
      "joint_material.shear_stiffness", "0");
  require_refused(
      mat, [](fdem::joint_material& m) { m.cohesion = -1.0; }, check, "joint_material.cohesion",
      "-1");
  require_refused(
      mat, [](fdem::joint_material& m) { m.tensile_strength = -0.5; }, check,
      "joint_material.tensile_strength", "-0.5");
  REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1)}, {mat}, -2650.0),
                      Contains("density [kg/m^3] = -2650"));
  REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1)}, {mat}, 0.0), Contains("density [kg/m^3] = 0"));
}

TEST_CASE("a friction angle of 90 deg or more is refused", "[bad_input]") {
  for (double phi_deg : {90.0, 90.5, 120.0, -1.0}) {
    fdem::joint_material m;
    m.friction_angle = deg(phi_deg);
    INFO("phi = " << phi_deg << " deg");
    REQUIRE_THROWS_WITH(m.validate(), Contains("joint_material.friction_angle [rad] = ") &&
                                          Contains("[0, pi/2)"));
  }
  fdem::joint_material ok;
  ok.friction_angle = deg(89.999);
  REQUIRE_NOTHROW(ok.validate());
  // The LEM refuses it too.
  REQUIRE_THROWS_WITH(fdem::lem::critical_depth_triangle(deg(60), {1e5, deg(90)}, 26e3),
                      Contains("strength.friction_angle"));
}

TEST_CASE("an empty domain is refused", "[bad_input]") {
  auto check = [](const fdem::prism_domain& d) { d.validate(); };
  const fdem::prism_domain dom = square_domain();
  require_refused(
      dom, [](fdem::prism_domain& d) { d.section.resize(2); }, check,
      "prism_domain.section vertex count", "2");
  require_refused(
      dom,
      [](fdem::prism_domain& d) {
        d.section = {{0, 0}, {1, 1}, {2, 2}};
      },
      check, "prism_domain.section signed area [m^2]", "0");
  require_refused(
      dom, [](fdem::prism_domain& d) { std::reverse(d.section.begin(), d.section.end()); }, check,
      "prism_domain.section signed area [m^2]", "-100");
  require_refused(
      dom, [](fdem::prism_domain& d) { d.length_x = 0; }, check, "prism_domain.length_x [m]", "0");
  // A domain smaller than one cell that holds no cell centroid: no blocks, and the model says so.
  const auto rm = fdem::generate_plane_strain(paper_sets(), square_domain(0.1));
  REQUIRE(rm.blocks.empty());
  REQUIRE_THROWS_WITH(model2(rm, 2650.0),
                      Contains("number of blocks = 0") && Contains("empty domain"));
}

TEST_CASE("a domain with more blocks than the limit is refused with the estimate", "[bad_input]") {
  auto estimate_in = [](const std::string& msg) {
    std::smatch m;
    REQUIRE(std::regex_search(msg, m,
                              std::regex("about ([0-9.e+]+) blocks, above the limit "
                                         "of ([0-9.e+]+)")));
    return std::make_pair(std::stod(m[1].str()), std::stod(m[2].str()));
  };
  SECTION("generation_options.max_blocks") {
    // A 40 x 40 m section cut by the paper's 2 m sets: the true count, then a limit below it.
    const auto sets = paper_sets();
    const auto dom = square_domain(40.0);
    const std::size_t actual = fdem::generate_plane_strain(sets, dom).blocks.size();
    REQUIRE(actual > 300);
    fdem::generation_options opt;
    opt.max_blocks = 100;
    std::string msg;
    try {
      fdem::generate_plane_strain(sets, dom, opt);
    } catch (const fdem::invalid_parameter& e) {
      msg = e.what();
    }
    INFO(msg);
    REQUIRE_THAT(msg, Contains("generation_options.max_blocks"));
    const auto [estimate, limit] = estimate_in(msg);
    CHECK(limit == 100);
    // The estimate (area / cell area, +10 %, +4) is an upper estimate of the real count.
    CHECK(estimate >= static_cast<double>(actual));
    CHECK(estimate <= 1.2 * static_cast<double>(actual) + 10);
    // The same options with a limit above the count generate normally.
    opt.max_blocks = 2 * actual;
    CHECK(fdem::generate_plane_strain(sets, dom, opt).blocks.size() == actual);
  }
  SECTION("the available memory (MemAvailable)") {
    // 10 km cube at 1 cm spacing: ~1e18 cells, more than any memory; refused before allocating.
    auto sets = paper_sets();
    for (auto& s : sets)
      s.spacing = 0.01;
    const fdem::prism_domain dom{fdem::rectangle(0, 0, 1e4, 1e4), 1e4};
    std::string msg;
    try {
      fdem::generate_3d(sets, dom);
    } catch (const fdem::invalid_parameter& e) {
      msg = e.what();
    }
    INFO(msg);
    REQUIRE_THAT(msg, Contains("that fit in the available memory") && Contains("GiB needed"));
    const auto [estimate, limit] = estimate_in(msg);
    CHECK(estimate > 1e18);
    // The limit is 80 % of MemAvailable at 4 KiB a block; MemAvailable moves while we run, so
    // compare to within a factor of 2.
    double avail_kb = 0;
    std::ifstream in("/proc/meminfo");
    std::string key;
    double kb = 0;
    while (in >> key >> kb) {
      if (key == "MemAvailable:") avail_kb = kb;
      in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
    }
    if (avail_kb > 0) {
      const double expected = 0.8 * avail_kb * 1024.0 / 4096.0;
      CHECK(limit > 0.5 * expected);
      CHECK(limit < 2.0 * expected);
    }
  }
}

TEST_CASE("an excavation stage outside the domain is refused", "[bad_input]") {
  const fdem::slope_geometry g = fdem::slope_geometry::paper_fig2(deg(45));
  const auto vertical = fdem::excavation_procedure::vertical();
  REQUIRE_NOTHROW(vertical.at(g, g.height())); // 50 m
  REQUIRE_THROWS_WITH(vertical.at(g, 51),
                      Contains("excavation depth [m] = 51") && Contains("outside the domain"));
  REQUIRE_THROWS_WITH(vertical.at(g, -1), Contains("excavation depth [m] = -1"));
  REQUIRE_THROWS_WITH(vertical.at(g, nan_), Contains("excavation depth [m] = nan"));
  REQUIRE_THROWS_WITH(fdem::excavation_procedure::horizontal(55).at(g, 1),
                      Contains("horizontal-layer final depth [m] = 55") &&
                          Contains("outside the domain"));
  REQUIRE_THROWS_WITH(fdem::excavation_procedure::horizontal(20).at(g, 25),
                      Contains("excavation depth [m] = 25") && Contains("final depth"));
  REQUIRE_THROWS_WITH(vertical.plan(g, 0.0), Contains("excavation step [m] = 0"));
  REQUIRE_THROWS_WITH(vertical.plan(g, 4.0, 60.0), Contains("outside the domain"));
}

TEST_CASE("LEM with theta <= phi: no critical depth, said in the reason, no throw", "[bad_input]") {
  const fdem::lem::joint_strength s{0.2e6, deg(30)};
  for (double theta_deg : {30.0, 25.0}) {
    INFO("theta = " << theta_deg << " deg");
    fdem::lem::critical_depth r{};
    REQUIRE_NOTHROW(r = fdem::lem::critical_depth_triangle(deg(theta_deg), s, 26.46e3));
    CHECK_FALSE(r.exists);
    CHECK_THAT(r.reason, Contains("theta <= phi") && Contains("no critical depth"));
    const auto slope = fdem::lem::make_plateau_slope(deg(45), 70, 20);
    fdem::lem::plateau_critical_depth p{};
    REQUIRE_NOTHROW(p = fdem::lem::critical_depth_plateau(slope, deg(theta_deg), s, 26.46e3));
    CHECK_FALSE(p.exists);
    CHECK_THAT(p.reason, Contains("theta <= phi"));
  }
  // Just above phi there is a (deep) root.
  CHECK(fdem::lem::critical_depth_triangle(deg(30.5), s, 26.46e3).exists);
}

TEST_CASE("a model with no fixed block under gravity is allowed and reports failed",
          "[bad_input]") {
  // Two blocks stacked, nothing fixed: they fall together, no crash, no NaN.
  model2 m({rect(0, 0, 1, 1), rect(0, 1, 1, 2)}, {fdem::joint_material{}}, 2650.0);
  REQUIRE(m.num_free_blocks() == 2);
  fdem::dynamic_relaxation<> st;
  fdem::relax_result r;
  REQUIRE_NOTHROW(r = fdem::relax(st, m));
  CHECK(r.verdict == fdem::verdict::failed);
  CHECK_FALSE(r.diverged);
  for (int b = 0; b < 2; ++b) {
    CHECK(m.displacement(b).allFinite());
    CHECK(m.displacement(b).y() < -0.1); // fell past the failure distance together
  }
  // The same model without gravity: no reference force for the ratio, refused by name.
  m.set_gravity(Eigen::Vector3d::Zero());
  REQUIRE_THROWS_WITH(fdem::relax(st, m), Contains("unbalanced-force reference [N] = 0"));
}

// ---- relaxation, stepper, model and lump-rule parameters ----------------------------------------

TEST_CASE("relax_options out of range are refused by name", "[bad_input]") {
  const fdem::relax_options base{};
  auto check = [](const fdem::relax_options& o) { o.validate(); };
  using O = fdem::relax_options;
  require_refused(
      base, [](O& o) { o.tolerance = nan_; }, check, "relax_options.tolerance", "nan");
  require_refused(
      base, [](O& o) { o.tolerance = 0; }, check, "relax_options.tolerance", "0");
  require_refused(
      base, [](O& o) { o.kinetic_tolerance = -1; }, check, "relax_options.kinetic_tolerance", "-1");
  require_refused(
      base, [](O& o) { o.max_steps = 0; }, check, "relax_options.max_steps", "0");
  require_refused(
      base, [](O& o) { o.check_interval = -5; }, check, "relax_options.check_interval", "-5");
  require_refused(
      base, [](O& o) { o.confirmations = 0; }, check, "relax_options.confirmations", "0");
  require_refused(
      base, [](O& o) { o.failure_distance = inf_; }, check, "relax_options.failure_distance [m]",
      "inf");
  require_refused(
      base, [](O& o) { o.time_step = nan_; }, check, "relax_options.time_step [s]", "nan");
  require_refused(
      base, [](O& o) { o.time_step_factor = 1.5; }, check, "relax_options.time_step_factor", "1.5");
  require_refused(
      base, [](O& o) { o.energy_windows = -1; }, check, "relax_options.energy_windows", "-1");
  require_refused(
      base, [](O& o) { o.energy_window_steps = 0; }, check, "relax_options.energy_window_steps",
      "0");
  require_refused(
      base, [](O& o) { o.reference_force = -1; }, check, "relax_options.reference_force [N]", "-1");
  require_refused(
      base, [](O& o) { o.moving_fraction = nan_; }, check, "relax_options.moving_fraction", "nan");
  // relax() itself validates before the first step.
  model2 m = small_model();
  fdem::dynamic_relaxation<> st;
  O bad;
  bad.tolerance = -1;
  REQUIRE_THROWS_WITH(fdem::relax(st, m, bad), Contains("relax_options.tolerance = -1"));
  CHECK(m.steps() == 0);
}

TEST_CASE("stepper and damping parameters out of range are refused by name", "[bad_input]") {
  model2 m = small_model();
  fdem::dynamic_relaxation<> st;
  REQUIRE_THROWS_WITH(st.do_steps(m, nan_, 10), Contains("do_steps time step dt [s] = nan"));
  REQUIRE_THROWS_WITH(st.do_steps(m, -1e-4, 10), Contains("do_steps time step dt [s] = -0.0001"));
  REQUIRE_THROWS_WITH(st.do_steps(m, 1e-4, -1), Contains("do_steps step count = -1"));
  st.damping.alpha = 1.0;
  REQUIRE_THROWS_WITH(st.do_steps(m, 1e-4, 1), Contains("local_damping.alpha = 1"));
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::viscous_damping> sv;
  sv.damping.mass_coefficient = -2;
  REQUIRE_THROWS_WITH(sv.do_steps(m, 1e-4, 1),
                      Contains("viscous_damping.mass_coefficient [1/s] = -2"));
  fdem::dynamic_relaxation<fdem::contact_law<fdem::mohr_coulomb<>, fdem::contact_dashpot>> sd;
  sd.law.damping.beta = -1e-4;
  REQUIRE_THROWS_WITH(sd.do_steps(m, 1e-4, 1), Contains("contact_dashpot.beta [s] = -0.0001"));
  CHECK(m.steps() == 0); // nothing ran
}

TEST_CASE("model inputs out of range are refused by name", "[bad_input]") {
  const std::vector<fdem::joint_material> two(2);
  SECTION("a face tag beyond the materials") {
    REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1, 2)}, two, 2650.0),
                        Contains("face tag = 2") && Contains("[0, 2)") && Contains("block 0"));
    REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1), rect(0, 1, 1, 2, -3)}, two, 2650.0),
                        Contains("face tag = -3") && Contains("block 1"));
    REQUIRE_NOTHROW(model2({rect(0, 0, 1, 1, -1), rect(0, 1, 1, 2, 1)}, two, 2650.0));
    using v3 = Eigen::Vector3d;
    const fdem::block_shape<fdem::space_3d> box{fdem::geometry::parallelepiped(
        {v3::UnitX(), v3::UnitY(), v3::UnitZ()}, {0, 0, 0}, {1, 1, 1}, {0, 1, 5})};
    REQUIRE_THROWS_WITH(fdem::model<fdem::space_3d>({box}, two, 2650.0), Contains("face tag = 5"));
  }
  SECTION("plane-strain outlines: tags per edge, counter-clockwise, finite") {
    shape2 few{fdem::rectangle(0, 0, 1, 1), {0, 0}};
    REQUIRE_THROWS_WITH(model2({few}, two, 2650.0),
                        Contains("number of edge tags = 2") && Contains("number of vertices, 4"));
    shape2 cw = rect(0, 0, 1, 1);
    std::reverse(cw.outline.begin(), cw.outline.end());
    REQUIRE_THROWS_WITH(model2({cw}, two, 2650.0),
                        Contains("block outline signed area [m^2] = -1") &&
                            Contains("counter-clockwise"));
    shape2 far = rect(0, 0, 1, 1);
    far.outline[2].x() = inf_;
    REQUIRE_THROWS_WITH(model2({far}, two, 2650.0),
                        Contains("block vertex (y, z) = ") && Contains("inf"));
    shape2 bad = rect(0, 0, 1, 1);
    bad.outline[1].y() = nan_;
    REQUIRE_THROWS_WITH(model2({bad}, two, 2650.0), Contains("nan") && Contains("must be finite"));
  }
  SECTION("gravity, velocity, density scaling, time-step factor, block index") {
    model2 m = small_model();
    REQUIRE_THROWS_WITH(m.set_gravity(Eigen::Vector3d(0, nan_, -9.81)),
                        Contains("gravity component = nan"));
    REQUIRE_THROWS_WITH(m.set_gravity(Eigen::Vector3d(1, 0, -9.81)),
                        Contains("gravity x component [m/s^2] = 1"));
    REQUIRE_THROWS_WITH(m.set_velocity(1, Eigen::Vector2d(inf_, 0)),
                        Contains("block velocity [m/s] = inf"));
    REQUIRE_THROWS_WITH(m.set_angular_velocity(1, Eigen::Matrix<double, 1, 1>(nan_)),
                        Contains("block angular velocity [rad/s] = nan"));
    REQUIRE_THROWS_WITH(m.scale_density_for(nan_), Contains("density scaling time step [s] = nan"));
    REQUIRE_THROWS_WITH(m.scale_density_for(1e-3, nan_),
                        Contains("density scaling time step factor = nan"));
    REQUIRE_THROWS_WITH(m.scale_density_for(1e-3, 0.0),
                        Contains("density scaling time step factor = 0"));
    REQUIRE_THROWS_WITH(m.stable_time_step(nan_), Contains("time step factor = nan"));
    REQUIRE_THROWS_WITH(m.displacement(7), Contains("block index = 7"));
    REQUIRE_THROWS_WITH(m.velocity(-1), Contains("block index = -1"));
    REQUIRE_THROWS_WITH(m.fix(2), Contains("block index = 2"));
    REQUIRE_THROWS_WITH(m.remove(std::vector<int>{5}), Contains("block index = 5"));
    // The model is untouched by the refusals.
    CHECK(m.gravity().allFinite());
    CHECK(m.velocity(1).isZero());
  }
  SECTION("detection and generation options") {
    fdem::detection_options det;
    det.plane_tolerance = nan_;
    REQUIRE_THROWS_WITH(model2({rect(0, 0, 1, 1)}, two, 2650.0, fdem::corner_rule{}, det),
                        Contains("detection_options.plane_tolerance = nan"));
    det.plane_tolerance = 1e-6;
    det.min_area_fraction = -1;
    REQUIRE_THROWS_WITH(fdem::detect_contacts(std::vector<shape2>{rect(0, 0, 1, 1)}, det),
                        Contains("detection_options.min_area_fraction = -1"));
    fdem::generation_options gen;
    gen.min_fraction = nan_;
    REQUIRE_THROWS_WITH(fdem::generate_plane_strain(paper_sets(), square_domain(), gen),
                        Contains("generation_options.min_fraction = nan"));
    gen.min_fraction = 1.0;
    REQUIRE_THROWS_WITH(fdem::generate_3d(paper_sets(), square_domain(), gen),
                        Contains("generation_options.min_fraction = 1"));
  }
}

TEST_CASE("lump rules refuse a degenerate patch", "[bad_input]") {
  fdem::contact_patch<fdem::plane_strain> seg;
  seg.normal = seg.tangent = seg.centroid = Eigen::Vector2d::Zero();
  seg.outline = {{-0.5, 0.0}, {0.5, 0.0}};
  seg.area = 1.0;
  REQUIRE_NOTHROW(fdem::corner_rule{}(seg));
  auto empty = seg;
  empty.outline.clear();
  REQUIRE_THROWS_WITH(fdem::corner_rule{}(empty), Contains("contact patch outline size = 0"));
  REQUIRE_THROWS_WITH(fdem::gauss_rule{}(empty), Contains("contact patch outline size = 0"));
  auto zero = seg;
  zero.area = 0.0;
  REQUIRE_THROWS_WITH(fdem::corner_rule{}(zero), Contains("contact patch area [m^2/m] = 0"));
  zero.area = nan_;
  REQUIRE_THROWS_WITH(fdem::centre_rule{}(zero), Contains("contact patch area [m^2/m] = nan"));

  fdem::contact_patch<fdem::space_3d> quad;
  quad.normal = quad.tangent = quad.centroid = Eigen::Vector3d::Zero();
  quad.outline = {{-0.5, -0.5}, {0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}};
  quad.area = 1.0;
  REQUIRE_NOTHROW(fdem::corner_rule{}(quad));
  REQUIRE_NOTHROW(fdem::gauss_rule{}(quad));
  auto line = quad;
  line.outline.resize(2); // a segment: extreme_quad would read past the end
  REQUIRE_THROWS_WITH(fdem::corner_rule{}(line), Contains("contact patch outline size = 2"));
  auto flat = quad;
  flat.area = 0.0; // the Gauss rule would divide by it
  REQUIRE_THROWS_WITH(fdem::gauss_rule{}(flat), Contains("contact patch area [m^2] = 0"));
}

TEST_CASE("slope scenes and critical-depth options out of range are refused by name",
          "[bad_input]") {
  const fdem::slope_scene scene{};
  auto check = [](const fdem::slope_scene& s) { s.validate(); };
  using S = fdem::slope_scene;
  require_refused(
      scene, [](S& s) { s.theta = nan_; }, check, "slope theta [rad]", "nan");
  require_refused(
      scene, [](S& s) { s.geometry.alpha = deg(90); }, check, "slope alpha [rad]",
      "1.5707963267948966");
  require_refused(
      scene, [](S& s) { s.geometry.slope_run = 80; }, check, "slope run [m]", "80");
  require_refused(
      scene, [](S& s) { s.unit_weight = inf_; }, check, "slope unit weight [N/m^3]", "inf");
  require_refused(
      scene, [](S& s) { s.spacing[2] = nan_; }, check, "slope spacing [m]", "nan");
  require_refused(
      scene, [](S& s) { s.spacing[0] = -2; }, check, "slope spacing [m]", "-2");
  require_refused(
      scene, [](S& s) { s.offsets[1] = -inf_; }, check, "slope offset [m]", "-inf");
  require_refused(
      scene, [](S& s) { s.materials[0].shear_stiffness = -1; }, check,
      "joint_material.shear_stiffness", "-1");
  // A NaN offset is the documented default (a plane through the toe), not an error.
  REQUIRE_NOTHROW(scene.validate());

  const fdem::critical_depth_options opts{};
  auto check_opts = [](const fdem::critical_depth_options& o) { o.validate(); };
  using C = fdem::critical_depth_options;
  require_refused(
      opts, [](C& o) { o.step = nan_; }, check_opts, "critical depth step [m]", "nan");
  require_refused(
      opts, [](C& o) { o.resolution = 0; }, check_opts, "critical depth resolution [m]", "0");
  require_refused(
      opts, [](C& o) { o.max_depth = -inf_; }, check_opts, "critical depth max_depth [m]", "-inf");
  require_refused(
      opts, [](C& o) { o.monitor = -2; }, check_opts, "critical_depth_options.monitor", "-2");
  require_refused(
      opts, [](C& o) { o.relax.tolerance = nan_; }, check_opts, "relax_options.tolerance", "nan");

  // Against a model: a monitor beyond its blocks, and a NaN cut.
  fdem::slope_scene small;
  small.geometry = {deg(45), 12.0, 8.0, 2.0, 4.0};
  auto sm = fdem::make_slope_model<fdem::plane_strain>(small);
  fdem::dynamic_relaxation<> st;
  C bad;
  bad.monitor = sm.model.num_blocks();
  REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, bad),
                      Contains("critical_depth_options.monitor = " + std::to_string(bad.monitor)));
  const fdem::cut everything{1e300, -1e300};
  REQUIRE_THROWS_WITH(fdem::run_stage(sm, st, 0.0, everything, fdem::relax_options{}, -5),
                      Contains("stage monitor block = -5"));
  C flat;
  flat.procedure = fdem::excavation_procedure::horizontal(0.0);
  REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, flat),
                      Contains("horizontal-layer final depth [m] = 0"));
  REQUIRE_THROWS_WITH(fdem::excavate(sm, fdem::cut{nan_, 0.0}), Contains("cut y_face [m] = nan"));
  REQUIRE_THROWS_WITH(fdem::excavate(sm, fdem::cut{1.0, nan_}), Contains("cut z_floor [m] = nan"));
  CHECK(sm.model.num_free_blocks() > 0);
  CHECK(sm.model.steps() == 0);
}

TEST_CASE("every slope-scene parameter: NaN, Inf and out-of-range values are refused by name",
          "[bad_input]") {
  const fdem::slope_scene scene{};
  auto check = [](const fdem::slope_scene& s) { s.validate(); };
  using S = fdem::slope_scene;
  for (double bad : {nan_, inf_, -inf_}) {
    std::ostringstream os;
    os << bad;
    const std::string v = os.str();
    INFO("value " << v);
    require_refused(
        scene, [&](S& s) { s.geometry.alpha = bad; }, check, "slope alpha [rad]", v);
    require_refused(
        scene, [&](S& s) { s.geometry.width = bad; }, check, "slope width Y_L [m]", v);
    require_refused(
        scene, [&](S& s) { s.geometry.slope_run = bad; }, check, "slope run [m]", v);
    require_refused(
        scene, [&](S& s) { s.geometry.base = bad; }, check, "slope base z_toe [m]", v);
    require_refused(
        scene, [&](S& s) { s.geometry.length_x = bad; }, check, "slope length_x X_L [m]", v);
    require_refused(
        scene, [&](S& s) { s.theta = bad; }, check, "slope theta [rad]", v);
    require_refused(
        scene, [&](S& s) { s.unit_weight = bad; }, check, "slope unit weight [N/m^3]", v);
    require_refused(
        scene, [&](S& s) { s.gravity = bad; }, check, "slope gravity [m/s^2]", v);
    for (std::size_t k = 0; k < 3; ++k) {
      require_refused(
          scene, [&](S& s) { s.spacing[k] = bad; }, check, "slope spacing [m]", v);
      require_refused(
          scene, [&](S& s) { s.materials[k].friction_angle = bad; }, check,
          "joint_material.friction_angle [rad]", v);
      if (!std::isnan(bad)) // NaN is the offset's documented default
        require_refused(
            scene, [&](S& s) { s.offsets[k] = bad; }, check, "slope offset [m]", v);
    }
  }
  require_refused(
      scene, [](S& s) { s.geometry.width = -70; }, check, "slope width Y_L [m]", "-70");
  require_refused(
      scene, [](S& s) { s.geometry.base = -1; }, check, "slope base z_toe [m]", "-1");
  require_refused(
      scene, [](S& s) { s.gravity = 0; }, check, "slope gravity [m/s^2]", "0");
  require_refused(
      scene, [](S& s) { s.theta = deg(90); }, check, "slope theta [rad]", "1.5707963267948966");
  // The builders refuse the same scene before generating anything.
  S bad = scene;
  bad.theta = -1;
  REQUIRE_THROWS_WITH(fdem::make_slope_model<fdem::plane_strain>(bad),
                      Contains("slope theta [rad] = -1"));
  REQUIRE_THROWS_WITH(fdem::make_slope_model<fdem::space_3d>(bad),
                      Contains("slope theta [rad] = -1"));
  // holding_triangle: a plane no steeper than the face cuts off no triangle.
  using G = fdem::slope_geometry;
  REQUIRE_THROWS_WITH(G::holding_triangle(deg(45), deg(40), 10),
                      Contains("slope theta [rad] = 0.69813170079") &&
                          Contains("a flatter plane cuts off no triangle"));
  REQUIRE_THROWS_WITH(G::holding_triangle(deg(45), deg(65), 0), Contains("wedge depth [m] = 0"));
  REQUIRE_THROWS_WITH(G::holding_triangle(deg(45), deg(65), 10, 0.5),
                      Contains("wedge height margin = 0.5"));
  REQUIRE_THROWS_WITH(G::holding_triangle(deg(45), deg(65), 10, 1.15, 10, 10, 50, nan_),
                      Contains("height rounding [m] = nan"));
}

TEST_CASE("a slope scene whose block count would exceed the memory is refused with the number",
          "[bad_input]") {
  // The paper's slope (2950 m^2 of section) at 1 mm spacing: ~3e9 cells, ~3 TB in plane strain.
  fdem::slope_scene s;
  s.spacing = {1e-3, 1e-3, 1e-3};
  std::string msg;
  try {
    fdem::make_slope_model<fdem::plane_strain>(s);
  } catch (const fdem::invalid_parameter& e) {
    msg = e.what();
  }
  INFO(msg);
  std::smatch m;
  REQUIRE(std::regex_search(msg, m, std::regex("about ([0-9.e+]+) blocks, above the limit")));
  const double estimate = std::stod(m[1].str());
  // area / cell area: 2950 m^2 / 1e-6 m^2 (+10 % in the estimate).
  CHECK(estimate > 2.9e9);
  CHECK(estimate < 3.5e9);
  CHECK_THAT(msg, Contains("available memory") && Contains("GiB needed"));
}

TEST_CASE("excavation plans and critical-depth searches that would never end are refused",
          "[bad_input]") {
  const fdem::slope_geometry g = fdem::slope_geometry::paper_fig2(deg(45));
  const auto vertical = fdem::excavation_procedure::vertical();
  // 50 m at 0.1 mm is 5e5 stages: refused, naming the step (1e5 is the limit).
  REQUIRE_THROWS_WITH(vertical.plan(g, 1e-4),
                      Contains("excavation step [m] = 0.0001") && Contains("more than 1e5 stages"));
  REQUIRE_NOTHROW(vertical.plan(g, 1e-3)); // 5e4 stages: allowed
  REQUIRE_THROWS_WITH(vertical.plan(g, 4, nan_), Contains("excavation max depth [m] = nan"));
  REQUIRE_THROWS_WITH(vertical.plan(g, -4), Contains("excavation step [m] = -4"));
  REQUIRE_THROWS_WITH(fdem::excavation_procedure::horizontal(nan_).at(g, 1),
                      Contains("horizontal-layer final depth [m] = nan"));
  fdem::slope_geometry bad_g = g;
  bad_g.alpha = nan_;
  REQUIRE_THROWS_WITH(vertical.at(bad_g, 1), Contains("slope alpha [rad] = nan"));

  // The search: a step below ulp(depth) would never advance (d + step == d), and any step
  // giving more than 1e5 coarse stages would run for days; likewise a march resolution.
  fdem::slope_scene small;
  small.geometry = {deg(45), 12.0, 8.0, 2.0, 4.0};
  auto sm = fdem::make_slope_model<fdem::plane_strain>(small);
  fdem::dynamic_relaxation<> st;
  fdem::critical_depth_options o;
  o.step = 1e-15;
  REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, o),
                      Contains("critical depth step [m] = 1.0000000000000001e-15") &&
                          Contains("more than 1e5 coarse stages"));
  o.step = 4;
  o.refine = fdem::critical_depth_options::march;
  o.resolution = 1e-6;
  REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, o),
                      Contains("critical depth resolution [m] = 9.9999999999999995e-07") &&
                          Contains("more than 1e5 march stages"));
  o.resolution = 1;
  o.march_back = -1;
  REQUIRE_THROWS_WITH(fdem::find_critical_depth(sm, st, o),
                      Contains("critical_depth_options.march_back = -1"));
  CHECK(sm.model.steps() == 0); // every refusal came before the first relaxation
}

TEST_CASE("sweep inputs out of range are refused by name, before any point runs",
          "[bad_input][sweep]") {
  namespace sw = fdem::sweep;
  // Points and grids.
  REQUIRE_THROWS_WITH(sw::range(nan_, 1, 0.1), Contains("sweep range lo = nan"));
  REQUIRE_THROWS_WITH(sw::range(0, inf_, 0.1), Contains("sweep range hi = inf"));
  REQUIRE_THROWS_WITH(sw::range(0, 1, 0), Contains("sweep range step = 0"));
  REQUIRE_THROWS_WITH(sw::range(0, 1, nan_), Contains("sweep range step = nan"));
  REQUIRE_THROWS_WITH(sw::range(1, 0, 0.1), Contains("sweep range hi = 0") && Contains(">= lo"));
  // 1e9 values (and a count beyond LONG_MAX for a smaller step) are refused by the step.
  REQUIRE_THROWS_WITH(sw::range(0, 1, 1e-9),
                      Contains("sweep range step = 1.0000000000000001e-09") &&
                          Contains("more than 1e7 values"));
  REQUIRE_THROWS_WITH(sw::range(0, 1e300, 1e-300), Contains("more than 1e7 values"));
  REQUIRE_THROWS_WITH(sw::grid({}), Contains("sweep grid axes = 0"));
  REQUIRE_THROWS_WITH(sw::grid({{"theta_deg", {}}}),
                      Contains("sweep grid axis = theta_deg") && Contains("has no values"));
  REQUIRE_THROWS_WITH(sw::parse_parallelism("both"), Contains("sweep parallelism = both"));
  const sw::point p{{{"a", 1.0}}};
  REQUIRE_THROWS_WITH(p.get("b"), Contains("sweep point parameter = b"));

  // Specs and options: refused before the problem is called or the file is touched.
  const std::string csv = "/tmp/fdem_bad_input_sweep_" + std::to_string(::getpid()) + ".csv";
  int calls = 0;
  const sw::problem f = [&](const sw::point& q, const sw::point_context&) {
    ++calls;
    return std::vector<double>{q.get("a")};
  };
  sw::sweep_spec spec;
  spec.csv_path = csv;
  spec.points = sw::grid({{"a", {1, 2}}});
  spec.result_columns = {"x"};
  sw::sweep_options quiet;
  quiet.log = nullptr;
  auto refused = [&](const sw::sweep_spec& s, const sw::sweep_options& o, const std::string& what) {
    INFO("expecting '" << what << "'");
    REQUIRE_THROWS_AS(sw::run_sweep(s, f, o), fdem::invalid_parameter);
    REQUIRE_THROWS_WITH(sw::run_sweep(s, f, o), Contains(what));
  };
  {
    auto s = spec;
    s.csv_path.clear();
    refused(s, quiet, "sweep csv_path = ''");
    s = spec;
    s.points.clear();
    refused(s, quiet, "sweep points = 0");
    s = spec;
    s.result_columns = {"x,y"};
    refused(s, quiet, "sweep column name = 'x,y'");
    s = spec;
    s.result_columns = {"a"};
    refused(s, quiet, "sweep column name = a is invalid: appears twice");
    s = spec;
    s.points.push_back(s.points.front());
    refused(s, quiet, "sweep point = 2 is invalid: repeats an earlier point");
    s = spec;
    s.points[1].params[0].name = "b";
    refused(s, quiet, "sweep point = 1 is invalid: has other parameter names");
  }
  {
    auto o = quiet;
    o.precision = 5;
    refused(spec, o, "sweep precision = 5");
    o = quiet;
    o.threads = -2;
    refused(spec, o, "sweep_options.threads = -2");
    o = quiet;
    o.cost = [](const sw::point& q) { return q.get("a") > 1 ? nan_ : 1.0; };
    refused(spec, o, "sweep_options.cost of point a=2 = nan");
  }
  REQUIRE_THROWS_WITH(sw::run_sweep(spec, sw::problem{}, quiet), Contains("sweep problem = empty"));
  CHECK(calls == 0);
  CHECK_FALSE(std::ifstream(csv).good());
  // A result asked for a column it does not have, or for a point without a row.
  sw::sweep_result r;
  r.columns = {"a", "x"};
  r.rows = {"1,2", ""};
  r.cells = {{1, 2}, {}};
  REQUIRE_THROWS_WITH(r.value(0, "y"), Contains("sweep column = y") && Contains("does not exist"));
  REQUIRE_THROWS_WITH(r.value(1, "x"), Contains("sweep point = 1") && Contains("has no row"));
}
