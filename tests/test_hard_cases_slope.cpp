// The hard-case stability suite, part 3: the slope, excavation and sweep layers. The
// same checks as parts 1 and 2 - no NaN or Inf anywhere in the state, the energy of every
// relaxation within the leapfrog bound of hard_support.hpp, the right verdict within the step
// budget - made through energy_checked_stepper, which watches every relaxation that run_stage,
// find_critical_depth and a sweep's problem drive: a stage that removes most of the slope at
// once, searches that fail before any excavation, never fail, cannot decide, or fail at the
// first cut, and a sweep with points whose scene is invalid.
#include "hard_support.hpp"

#include <fdem/fdem.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

using namespace hard;
using Catch::Contains;
using fdem::deg;
using fdem::verdict;

namespace {

using base_stepper = fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping>;
using checked = energy_checked_stepper<base_stepper>;

/// The paper's joint (phi 30 deg) with cohesion `c` [Pa] and no tensile strength.
fdem::joint_material weak_joint(double c) {
  fdem::joint_material m = fdem::paper_joint();
  m.cohesion = c;
  m.tensile_strength = 0.0;
  return m;
}

/// A small slope: 45 deg natural face 16 m high (run 16 m), a 10 m plateau, a `base` m base,
/// 2 m spacings; set 1 dips at theta with material `set1`, sets 2 and 3 are intact rock. The
/// base's front (y = 0, below the toe) is a free vertical face `base` high: set 1 daylights in
/// it as in a cut (probed: with c = 0 the two cells at that face slide out first).
fdem::slope_scene small_slope(double theta_deg, const fdem::joint_material& set1,
                              double base = 4.0) {
  fdem::slope_scene s;
  s.geometry = fdem::slope_geometry{deg(45), 26.0, 16.0, base, 4.0};
  s.theta = deg(theta_deg);
  s.materials = {set1, fdem::paper_intact_rock(), fdem::paper_intact_rock()};
  return s;
}

/// Eq. 9's critical depth of a vertical cut in the small slope (set 1 at 65 deg, phi 30 deg).
double eq9_depth(double c) {
  return fdem::lem::critical_depth_triangle(deg(45), deg(65), {c, deg(30)}, 26.46e3).depth;
}

template <class SM> int active_free_blocks(const SM& sm) {
  int n = 0;
  for (int b : sm.model.free_blocks())
    n += sm.model.is_active(b) ? 1 : 0;
  return n;
}

void report(const char* what, const fdem::stage_record& r) {
  if (std::getenv("FDEM_HARD_REPORT"))
    std::printf("%s: depth %.3g m, removed %d, %s (%s) after %ld steps, dmax %.3g m, %.3f s\n",
                what, r.depth, r.removed, fdem::to_string(r.relax.verdict), r.relax.reason.c_str(),
                r.relax.steps, r.relax.max_displacement, r.relax.wall_seconds);
}

void report(const char* what, const fdem::critical_depth_result& r) {
  if (std::getenv("FDEM_HARD_REPORT"))
    std::printf("%s: found %d, Ds %.3g m, failed %.3g m, %d stages, %ld steps, %.3f s: %s\n", what,
                r.found ? 1 : 0, r.depth, r.failed_depth, r.stages, r.steps, r.wall_seconds,
                r.reason.c_str());
}

/// A fresh directory per test case, removed at the end.
struct temp_dir {
  std::filesystem::path path;
  explicit temp_dir(const std::string& name)
      : path(std::filesystem::temp_directory_path() /
             ("fdem_hard_" + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~temp_dir() { std::filesystem::remove_all(path); }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

} // namespace

TEST_CASE("a slope stage that removes everything above the toe level at once", "[hard][slope]") {
  one_thread single;
  // The unexcavated slope relaxes under gravity, then one stage removes every block whose
  // centroid lies above the toe level: most of the free blocks go at once, and the base layer
  // that is left, unloaded, springs back elastically and stands. Set 1 intact rock on a 4 m
  // base, or a weak joint (c 0.03 MPa, Eq. 9: 8.1 m) on a 2 m base: the base's front face is a
  // factor 4 below Eq. 9. (The cells at that face are a 2 m thick slab on a set-1 plane,
  // heavier per metre of plane than Eq. 9's triangle: probed, a 4 m base front does not stand
  // at c 0.08 MPa, 21.6 m by Eq. 9, while the 2 m front stands at 0.02 MPa.)
  REQUIRE(eq9_depth(0.03e6) > 4 * 2.0);
  for (const bool weak : {false, true}) {
    INFO((weak ? "weak set 1" : "intact-rock set 1"));
    auto sm = fdem::make_slope_model<fdem::plane_strain>(
        weak ? small_slope(65, weak_joint(0.03e6), 2.0)
             : small_slope(65, fdem::paper_intact_rock()));
    checked st;
    const auto r0 = fdem::run_stage(sm, st, 0.0, fdem::cut{-1e300, 1e300}, fdem::relax_options{});
    report("unexcavated", r0);
    REQUIRE(r0.relax.verdict == verdict::stable);
    const int free_before = active_free_blocks(sm);
    const double base = sm.scene.geometry.base;
    const auto r = fdem::run_stage(sm, st, 0.0, fdem::cut{1e300, base}, fdem::relax_options{});
    report("above the toe removed", r);
    const int free_after = active_free_blocks(sm);
    INFO("free blocks " << free_before << " -> " << free_after << ", removed " << r.removed);
    if (std::getenv("FDEM_HARD_REPORT"))
      std::printf("  free blocks %d -> %d (%.0f %% removed)\n", free_before, free_after,
                  100.0 * (free_before - free_after) / free_before);
    CHECK(free_before - free_after >= 0.8 * free_before); // most of the slope, in one stage
    REQUIRE(free_after > 0);
    REQUIRE(r.relax.verdict == verdict::stable);
    CHECK(r.relax.steps < fdem::relax_options{}.max_steps);
    // The rebound is elastic: the overburden removed is at most gamma (H + base) = 0.53 MPa,
    // which compresses a joint by at most 0.53e6 / kn = 5e-5 m (set 1 weak: kn 10 GPa/m) and
    // the cells left are at most three joints deep; 1e-3 m leaves a factor 7 for the shear
    // and rotation that the parallelogram cells add, and is 1 % of the failure distance.
    CHECK(r.relax.max_displacement < 1e-3);
    require_checked(st);
  }
}

TEST_CASE("one stage that cuts away the whole natural slope: the verdict of its material",
          "[hard][slope]") {
  one_thread single;
  // A single vertical-column stage to the full depth removes the natural slope in front of the
  // crest: a 16 m vertical face appears at once. Set 1 (65 deg, out of the face) daylights in
  // it. As a weak joint (c 0.03 MPa, phi 30 deg) Eq. 9 gives 8.1 m: on a 2 m base, whose
  // front face is a factor 4 below that (and stands at c 0.02 MPa in the next test case), the
  // slope stands before, and the 16 m face, a factor 2 above, fails. Bonded like
  // intact rock (c 0.6 MPa, phi 50 deg) Eq. 9 puts the critical depth far beyond 16 m: it
  // stands.
  REQUIRE(eq9_depth(0.03e6) == Approx(8.1).margin(0.05));
  for (const bool weak : {false, true}) {
    INFO((weak ? "weak set 1" : "intact-rock set 1"));
    auto sm = fdem::make_slope_model<fdem::plane_strain>(
        small_slope(65, weak ? weak_joint(0.03e6) : fdem::paper_intact_rock(), 2.0));
    const auto& g = sm.scene.geometry;
    if (!weak) {
      const fdem::lem::joint_strength js{0.6e6, deg(50)};
      const auto eq9 = fdem::lem::critical_depth_triangle(g.alpha, deg(65), js, 26.46e3);
      REQUIRE((!eq9.exists || eq9.depth > 3 * g.height()));
    }
    checked st;
    const auto r0 = fdem::run_stage(sm, st, 0.0, fdem::cut{-1e300, 1e300}, fdem::relax_options{});
    report("unexcavated", r0);
    REQUIRE(r0.relax.verdict == verdict::stable);
    const int free_before = active_free_blocks(sm);
    const auto full = fdem::excavation_procedure::vertical().at(g, g.height());
    const auto r = fdem::run_stage(sm, st, g.height(), full, fdem::relax_options{});
    report("whole natural slope removed", r);
    INFO("removed " << r.removed << " of " << free_before << " free blocks; " << r.relax.reason);
    if (std::getenv("FDEM_HARD_REPORT"))
      std::printf("  removed %d of %d free blocks\n", r.removed, free_before);
    CHECK(r.removed > 0.3 * free_before);
    REQUIRE(r.relax.verdict == (weak ? verdict::failed : verdict::stable));
    CHECK(r.relax.steps < fdem::relax_options{}.max_steps);
    if (weak) CHECK_FALSE(r.relax.moving_blocks.empty());
    require_checked(st);
  }
}

TEST_CASE("critical-depth searches that end at once, never fail, cannot decide, or fail first",
          "[hard][critical_depth]") {
  one_thread single;
  fdem::critical_depth_options opt;
  opt.step = 4.0;
  opt.resolution = 1.0;
  SECTION("a slope that fails under its own weight: said so after one stage") {
    // Set 1 at 40 deg, flatter than the 45 deg face, cohesionless: the plane through the toe
    // exits on the plateau and F = tan 30 / tan 40 = 0.69 before anything is excavated (and
    // the base's 4 m front face, with F = tan 30 / tan 40 too, fails as well).
    auto sm = fdem::make_slope_model<fdem::plane_strain>(small_slope(40, weak_joint(0.0)));
    checked st;
    const auto r = fdem::find_critical_depth(sm, st, opt);
    report("fails unexcavated", r);
    CHECK(r.found);
    CHECK(r.stages == 1);
    REQUIRE(r.history.size() == 1);
    CHECK(r.history[0].relax.verdict == verdict::failed);
    CHECK(r.failure.verdict == verdict::failed);
    CHECK(r.depth == 0.0);
    CHECK_THAT(r.reason, Contains("fails under its own weight before any excavation"));
    require_checked(st);
  }
  SECTION("a slope that never fails within the domain: said so, every coarse stage once") {
    // All three sets intact rock: the 16 m face stands (Eq. 9 as in the previous test case).
    auto sm =
        fdem::make_slope_model<fdem::plane_strain>(small_slope(65, fdem::paper_intact_rock()));
    checked st;
    const auto r = fdem::find_critical_depth(sm, st, opt);
    report("never fails", r);
    CHECK_FALSE(r.found);
    const double h = sm.scene.geometry.height();
    CHECK(r.depth == Approx(h));
    CHECK(r.stages == 1 + static_cast<int>(std::round(h / opt.step))); // no refinement
    for (const auto& s : r.history)
      CHECK(s.relax.verdict == verdict::stable);
    CHECK_THAT(r.reason, Contains("no failure up to the deepest stage"));
    require_checked(st);
  }
  SECTION("a budget too small to decide the unexcavated slope: undecided, said so") {
    auto sm = fdem::make_slope_model<fdem::plane_strain>(small_slope(65, weak_joint(0.03e6)));
    checked st;
    fdem::critical_depth_options tight = opt;
    tight.relax.max_steps = 20; // one check: two confirmations can never be had
    const auto r = fdem::find_critical_depth(sm, st, tight);
    report("undecided", r);
    CHECK_FALSE(r.found);
    CHECK(r.stages == 1);
    CHECK(r.steps == 20);
    CHECK(r.failure.verdict == verdict::undecided);
    CHECK_THAT(r.reason, Contains("undecided") && Contains("relax.max_steps"));
    require_checked(st);
  }
  SECTION("the first cut fails: the bracket [0, step] is bisected from the unexcavated state") {
    // c 0.02 MPa: Eq. 9 gives 5.4 m. On a 2 m base (its front face a factor 2.7 below that) the
    // slope stands; the first coarse stage, 8 m deep (a factor 1.5 above), fails. The search
    // then bisects [0, 8] from the unexcavated state down to the resolution, and the Ds found
    // is within the discretisation of test_slope.cpp's comparison with Eq. 9: the resolution
    // r, one horizontal plane spacing s / sin(theta) and one block s (5.2 m).
    const double eq9 = eq9_depth(0.02e6);
    REQUIRE(eq9 == Approx(5.4).margin(0.05));
    auto sm = fdem::make_slope_model<fdem::plane_strain>(small_slope(65, weak_joint(0.02e6), 2.0));
    fdem::critical_depth_options first = opt;
    first.step = 8.0;
    checked st;
    const auto r = fdem::find_critical_depth(sm, st, first);
    report("first cut fails", r);
    REQUIRE(r.found);
    REQUIRE(r.history.size() >= 2);
    CHECK(r.history[0].relax.verdict == verdict::stable);
    CHECK(r.history[1].depth == first.step);
    CHECK(r.history[1].relax.verdict != verdict::stable);
    CHECK(r.failure.verdict != verdict::stable);
    CHECK(r.failed_depth - r.depth <= first.resolution + 1e-9);
    CHECK(r.failed_depth <= first.step);
    // Bisection of an 8 m bracket to 1 m: three more stages.
    CHECK(r.stages == 2 + 3);
    const double tol = first.resolution + 2.0 / std::sin(deg(65)) + 2.0;
    INFO("DEM Ds " << r.depth << " m, Eq. 9 " << eq9 << " m, tolerance " << tol << " m");
    CHECK(std::abs(r.depth - eq9) <= tol);
    require_checked(st);
  }
}

TEST_CASE("a sweep with invalid scenes: each error recorded by name, the other points finish",
          "[hard][sweep]") {
  temp_dir dir("sweep");
  // Four points of a tiny slope (10 m high, as in test_sweep.cpp); two have a scene that
  // make_slope_model refuses: theta 95 deg and a negative cohesion. The problem relaxes the
  // unexcavated slope and one stage to the full depth, and returns its own checks as cells
  // (Catch2's assertions are not thread-safe, and the points run on two threads).
  auto problem = [](const fdem::sweep::point& p, const fdem::sweep::point_context&) {
    fdem::slope_scene s;
    s.geometry = fdem::slope_geometry{deg(45), 14.0, 10.0, 2.0, 50.0};
    s.theta = deg(p.get("theta_deg"));
    s.materials[0].cohesion = p.get("c_kpa") * 1e3;
    auto sm = fdem::make_slope_model<fdem::plane_strain>(s);
    checked st;
    const auto r0 = fdem::run_stage(sm, st, 0.0, fdem::cut{-1e300, 1e300}, fdem::relax_options{});
    const auto& g = sm.scene.geometry;
    const auto r1 = fdem::run_stage(sm, st, g.height(),
                                    fdem::excavation_procedure::vertical().at(g, g.height()),
                                    fdem::relax_options{});
    st.close();
    auto code = [](verdict v) { return static_cast<double>(static_cast<int>(v)); };
    return std::vector<double>{code(r0.relax.verdict), code(r1.relax.verdict),
                               st.worst_excess <= 0 ? 1.0 : 0.0, st.non_finite.empty() ? 1.0 : 0.0,
                               static_cast<double>(r0.relax.steps + r1.relax.steps)};
  };
  fdem::sweep::sweep_spec spec;
  spec.name = "invalid scenes";
  spec.csv_path = dir.file("points.csv");
  for (const auto& [theta, c] :
       std::vector<std::pair<double, double>>{{65, 130}, {95, 130}, {65, -1}, {70, 130}})
    spec.points.push_back({{{"theta_deg", theta}, {"c_kpa", c}}});
  spec.result_columns = {"verdict_0", "verdict_full", "energy_ok", "finite_ok", "steps"};
  fdem::sweep::sweep_options o;
  o.mode = fdem::sweep::parallelism::across_points;
  o.threads = 2;
  o.log = nullptr;
  const auto res = fdem::sweep::run_sweep(spec, problem, o);
  INFO("errors: " << (res.errors.empty() ? std::string() : res.errors.front()));
  CHECK(res.failed == 2);
  CHECK(res.computed == 2);
  CHECK(res.remaining == 2);
  CHECK_FALSE(res.complete);
  REQUIRE(res.errors.size() == 2);
  std::string all;
  for (const auto& e : res.errors)
    all += e + "\n";
  INFO(all);
  CHECK_THAT(all, Contains("theta_deg=95 c_kpa=130: fdem: slope theta [rad] = 1.6580627893946") &&
                      Contains("theta_deg=65 c_kpa=-1: fdem: joint_material.cohesion = -1000"));
  for (std::size_t k : {std::size_t{0}, std::size_t{3}}) {
    INFO("point " << k);
    REQUIRE(res.done(k));
    CHECK(res.value(k, "verdict_0") == static_cast<int>(verdict::stable));
    CHECK(res.value(k, "verdict_full") != static_cast<int>(verdict::undecided));
    CHECK(res.value(k, "energy_ok") == 1.0);
    CHECK(res.value(k, "finite_ok") == 1.0);
  }
  CHECK_FALSE(res.done(1));
  CHECK_FALSE(res.done(2));
  // The file holds the header and the two finished rows, nothing of the refused points.
  std::ifstream in(spec.csv_path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line))
    lines.push_back(line);
  CHECK(lines.size() == 3);
  // A rerun resumes the two rows and refuses the same two points the same way.
  const auto again = fdem::sweep::run_sweep(spec, problem, o);
  CHECK(again.resumed == 2);
  CHECK(again.computed == 0);
  CHECK(again.failed == 2);
}
