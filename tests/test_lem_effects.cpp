// Limit equilibrium under water, earthquake, surcharge and anchors: Hoek & Bray's plane failure
// against the textbook's closed forms written out here, the polygon LEM against it and against
// Archimedes, and the wedge against the wedge factor, the short method and its own free body.
#include "fdem/geometry/polygon.hpp"
#include "fdem/lem/hoek_bray_plane.hpp"
#include "fdem/lem/hoek_bray_wedge.hpp"
#include "fdem/lem/plane_failure.hpp"
#include "fdem/lem/polygon_wedge.hpp"

#include "lem_test_support.hpp"

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <random>
#include <string>

using namespace fdem::lem;
using Catch::Matchers::Contains;
using lem_test::deg;
using lem_test::thrown_message;

namespace {

constexpr double gamma_r = 26e3;   // N/m^3
constexpr double gamma_w = 9.81e3; // N/m^3

// Round-off comparisons: a few dozen trig calls, products and (for the polygon) clipped
// intersections of O(1e-2..1e7) numbers; 1e-11 relative is 1e5 double epsilons, far below any
// modelling difference (a wrong term moves F by 1e-3 or more).
constexpr double round_off = 1e-11;

// The textbook's plane failure with a horizontal upper slope and a crack z deep below the crest
// level, in the upper slope or in the face, water z_w deep in it and kh, written out as printed.
struct textbook_plane {
  double weight, base, uplift, crack_force, fos;
};

textbook_plane textbook(double h, double psi_f, double psi_p, double z, double z_w,
                        const joint_strength& j, double kh, bool in_face) {
  const double cot_p = 1 / std::tan(psi_p), cot_f = 1 / std::tan(psi_f);
  textbook_plane t{};
  t.weight = in_face ? 0.5 * gamma_r * h * h * std::pow(1 - z / h, 2) * cot_p *
                           (cot_p * std::tan(psi_f) - 1)
                     : 0.5 * gamma_r * h * h * ((1 - std::pow(z / h, 2)) * cot_p - cot_f);
  t.base = (h - z) / std::sin(psi_p);
  t.uplift = 0.5 * gamma_w * z_w * t.base;
  t.crack_force = 0.5 * gamma_w * z_w * z_w;
  const double s = std::sin(psi_p), c = std::cos(psi_p);
  t.fos = (j.cohesion * t.base +
           (t.weight * (c - kh * s) - t.uplift - t.crack_force * s) * std::tan(j.friction_angle)) /
          (t.weight * (s + kh * c) + t.crack_force * c);
  return t;
}

// A slope with one daylighting plane: H = 30 m, face 60 deg, plane 35 deg.
const plane_failure_slope cut{30.0, 60 * deg, 35 * deg, 0.0};
const joint_strength rough{50e3, 35 * deg};

plane_failure_loads with_crack(const tension_crack& crack, double fill = 0.0, double kh = 0.0) {
  plane_failure_loads l;
  l.crack = crack;
  l.water.fill = fill;
  l.water.unit_weight = gamma_w;
  l.seismic.kh = kh;
  return l;
}

// The cut's section as a polygon for the polygon LEM: rock down to z = -20 m and back to 200 m.
fdem::geometry::polygon section_of(const plane_failure_slope& s) {
  return plane_failure_section(s, 20.0, 200.0);
}

} // namespace

TEST_CASE("Plane failure without a crack, dry, equals Eq. 8 and the textbook", "[lem]") {
  // Eq. 8 is the same block: a vertical face (the cut) of height D, the natural slope as the
  // upper slope at alpha, the plane at theta through the cut's foot.
  for (double alpha : {0.0, 20.0, 45.0}) {
    for (double theta : {50.0, 60.0, 75.0}) {
      const plane_failure_slope s{31.0, 90 * deg, theta * deg, alpha * deg};
      const joint_strength j{0.2e6, 30 * deg};
      const plane_failure_result r = analyse_plane_failure(s, j, gamma_r, {});
      INFO("alpha " << alpha << ", theta " << theta);
      if (alpha == 0.0) { // Eq. 8 needs alpha > 0; its simplified form does not
        CHECK(r.sliding.factor_of_safety ==
              Approx(factor_of_safety_triangle_simplified(theta * deg, 31.0, j, gamma_r))
                  .epsilon(round_off));
        continue;
      }
      CHECK(r.sliding.factor_of_safety ==
            Approx(factor_of_safety_triangle(alpha * deg, theta * deg, 31.0, j, gamma_r))
                .epsilon(round_off));
      CHECK(r.area ==
            Approx(triangular_wedge_area(alpha * deg, theta * deg, 31.0)).epsilon(round_off));
      CHECK(r.base_length ==
            Approx(triangular_sliding_length(alpha * deg, theta * deg, 31.0)).epsilon(round_off));
    }
  }
  const plane_failure_result r = analyse_plane_failure(cut, rough, gamma_r, {});
  const textbook_plane t = textbook(30, 60 * deg, 35 * deg, 0, 0, rough, 0, false);
  CHECK(r.sliding.status == sliding_status::sliding);
  CHECK(r.sliding.message.empty());
  CHECK(r.weight == Approx(t.weight).epsilon(round_off));
  CHECK(r.base_length == Approx(t.base).epsilon(round_off));
  CHECK(r.sliding.factor_of_safety == Approx(t.fos).epsilon(round_off));
  CHECK_FALSE(r.has_crack);
}

TEST_CASE("Tension crack with water and kh: the textbook's W, A, U, V and F", "[lem]") {
  const double crest_depth = 30 - 30 / std::tan(60 * deg) * std::tan(35 * deg);
  for (double fill : {0.0, 0.5, 1.0}) {
    for (double kh : {0.0, 0.1, 0.2}) {
      for (double z : {4.0, 10.0, crest_depth}) {
        const plane_failure_result r = analyse_plane_failure(
            cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(z), fill, kh));
        const textbook_plane t = textbook(30, 60 * deg, 35 * deg, z, fill * z, rough, kh, false);
        INFO("upper slope: z " << z << ", fill " << fill << ", kh " << kh);
        CHECK(r.crack_depth == Approx(z).epsilon(round_off));
        CHECK(r.weight == Approx(t.weight).epsilon(round_off));
        CHECK(r.base_length == Approx(t.base).epsilon(round_off));
        CHECK(r.uplift == Approx(t.uplift).epsilon(round_off).margin(1e-9));
        CHECK(r.crack_water_force == Approx(t.crack_force).epsilon(round_off).margin(1e-9));
        CHECK(r.sliding.factor_of_safety == Approx(t.fos).epsilon(round_off));
        // The textbook's b for this z: b = (H - z) cot psi_p - H cot psi_f.
        const double b = (30 - z) / std::tan(35 * deg) - 30 / std::tan(60 * deg);
        CHECK(r.crack_behind_crest == Approx(b).epsilon(round_off).margin(1e-12));
        const plane_failure_result same = analyse_plane_failure(
            cut, rough, gamma_r, with_crack(tension_crack::behind_crest(b), fill, kh));
        CHECK(same.sliding.factor_of_safety == Approx(r.sliding.factor_of_safety).epsilon(1e-9));
      }
      for (double z : {crest_depth + 1.0, 20.0, 27.0}) {
        const plane_failure_result r = analyse_plane_failure(
            cut, rough, gamma_r, with_crack(tension_crack::in_face(z), fill, kh));
        const double height = r.crack_depth; // the face crack's own height, z_w = fill * it
        const textbook_plane t =
            textbook(30, 60 * deg, 35 * deg, z, fill * height, rough, kh, true);
        INFO("face: z " << z << ", fill " << fill << ", kh " << kh);
        CHECK(r.crack_behind_crest < 0.0);
        CHECK(r.weight == Approx(t.weight).epsilon(round_off));
        CHECK(r.base_length == Approx(t.base).epsilon(round_off));
        CHECK(r.sliding.factor_of_safety == Approx(t.fos).epsilon(round_off));
      }
    }
  }
  // A sloping upper slope: the textbook's general W and A in terms of b.
  const plane_failure_slope sloped{30.0, 60 * deg, 35 * deg, 10 * deg};
  const double b = 6.0, h = 30.0, tp = std::tan(35 * deg), ts = std::tan(10 * deg);
  const double cot_f = 1 / std::tan(60 * deg);
  const plane_failure_result r = analyse_plane_failure(
      sloped, rough, gamma_r, with_crack(tension_crack::behind_crest(b), 0.7, 0.15));
  const double z = h + b * ts - (b + h * cot_f) * tp;
  const double weight =
      gamma_r * ((1 - cot_f * tp) * (b * h + 0.5 * h * h * cot_f) + 0.5 * b * b * (ts - tp));
  CHECK(r.crack_depth == Approx(z).epsilon(round_off));
  CHECK(r.weight == Approx(weight).epsilon(round_off));
  CHECK(r.base_length == Approx((h + b * ts - z) / std::sin(35 * deg)).epsilon(round_off));
}

TEST_CASE("Water without a crack: the textbook's mid-length triangle", "[lem]") {
  // U = gamma_w fill h A / 4, h the exit's height; F falls linearly in U.
  const plane_failure_result dry = analyse_plane_failure(cut, rough, gamma_r, {});
  const plane_failure_result wet = analyse_plane_failure(cut, rough, gamma_r, with_crack({}, 1.0));
  CHECK(wet.uplift == Approx(0.25 * gamma_w * dry.exit.y() * dry.base_length).epsilon(round_off));
  CHECK(wet.crack_water_force == 0.0);
  const double s = std::sin(35 * deg), c = std::cos(35 * deg), tf = std::tan(35 * deg);
  CHECK(wet.sliding.factor_of_safety ==
        Approx((rough.cohesion * dry.base_length + (dry.weight * c - wet.uplift) * tf) /
               (dry.weight * s))
            .epsilon(round_off));
}

TEST_CASE("The critical crack: numerical minimum against the textbook's closed form", "[lem]") {
  // Golden section stops at 1e-10 of the exit's y; F is flat at its minimum, so the position is
  // known to about sqrt(double epsilon) of the slope's size: 1e-6 H is a safe margin.
  for (double psi_p : {25.0, 35.0, 45.0}) {
    for (double psi_f : {50.0, 60.0, 80.0}) {
      if (psi_p >= psi_f) continue;
      const plane_failure_slope s{30.0, psi_f * deg, psi_p * deg, 0.0};
      const plane_failure_result r =
          analyse_plane_failure(s, rough, gamma_r, with_crack(tension_crack::critical()));
      const textbook_critical_crack t = critical_crack_drained(s);
      INFO("psi_p " << psi_p << ", psi_f " << psi_f);
      CHECK(r.crack_depth == Approx(t.depth).margin(1e-6 * 30));
      CHECK(r.crack_behind_crest == Approx(t.behind_crest).margin(1e-6 * 30));
      CHECK_THAT(r.note, Contains("critical crack"));
      // No crack of the scan's own does better.
      for (double b = -0.9 * s.height / std::tan(s.face_angle); b < 30; b += 0.37) {
        if (s.height / std::tan(s.face_angle) + b >= r.exit.x()) break;
        const double f =
            analyse_plane_failure(s, rough, gamma_r, with_crack(tension_crack::behind_crest(b)))
                .sliding.factor_of_safety;
        CHECK(f >= r.sliding.factor_of_safety * (1 - 1e-12));
      }
    }
  }
  // With water the critical crack still gives the smallest F among the cracks tried.
  const plane_failure_result wet =
      analyse_plane_failure(cut, rough, gamma_r, with_crack(tension_crack::critical(), 0.5, 0.1));
  for (double z = 1.0; z < 18.0; z += 1.0) {
    const double f = analyse_plane_failure(cut, rough, gamma_r,
                                           with_crack(tension_crack::in_upper_slope(z), 0.5, 0.1))
                         .sliding.factor_of_safety;
    CHECK(f >= wet.sliding.factor_of_safety * (1 - 1e-12));
  }
  // c = 0, dry: F is the same for every crack, and the note says so.
  const plane_failure_result loose =
      analyse_plane_failure(cut, {0.0, 40 * deg}, gamma_r, with_crack(tension_crack::critical()));
  CHECK(loose.sliding.factor_of_safety ==
        Approx(std::tan(40 * deg) / std::tan(35 * deg)).epsilon(round_off));
  CHECK_THAT(loose.note, Contains("arbitrary"));
}

TEST_CASE("Seismic coefficients: kv rescales the weight, yield kh is tan(phi - psi_p)", "[lem]") {
  // The body force W (-kh, -(1 - kv)) equals W' (-kh', -1) with W' = (1 - kv) W and
  // kh' = kh / (1 - kv); water, surcharge and anchor do not depend on the unit weight.
  plane_failure_loads l = with_crack(tension_crack::in_upper_slope(8.0), 0.6, 0.15);
  l.surcharge.strips.push_back({20.0, 30.0, 40e3});
  l.anchor = {400e3, 15 * deg, anchor_mode::active};
  for (double kv : {-0.1, 0.1, 0.3}) {
    plane_failure_loads with_kv = l, rescaled = l;
    with_kv.seismic.kv = kv;
    rescaled.seismic.kh = l.seismic.kh / (1 - kv);
    CHECK(analyse_plane_failure(cut, rough, gamma_r, with_kv).sliding.factor_of_safety ==
          Approx(analyse_plane_failure(cut, rough, gamma_r * (1 - kv), rescaled)
                     .sliding.factor_of_safety)
              .epsilon(round_off));
  }
  // c = 0, dry, no crack: (cos - k sin) tan phi = sin + k cos at k = tan(phi - psi_p).
  // Bisection to 1e-12 in kh; compared at 1e-10.
  for (double phi : {40.0, 50.0, 60.0}) {
    const lem_root k = plane_failure_yield_kh(cut, {0.0, phi * deg}, gamma_r, {}, 1.0, 1e-12);
    REQUIRE(k.exists);
    CHECK(k.reason.empty());
    CHECK(k.value == Approx(std::tan((phi - 35) * deg)).margin(1e-10));
    CHECK(k.factor_of_safety == Approx(1.0).margin(1e-9));
  }
  // With a crack, water and cohesion: F at the answer is 1, and F falls with kh.
  const lem_root k = plane_failure_yield_kh(cut, rough, gamma_r, l);
  REQUIRE(k.exists);
  CHECK(k.factor_of_safety == Approx(1.0).margin(1e-8));
  double last = std::numeric_limits<double>::infinity();
  for (double kh = 0.0; kh <= 0.5; kh += 0.05) {
    plane_failure_loads m = l;
    m.seismic.kh = kh;
    const double f = analyse_plane_failure(cut, rough, gamma_r, m).sliding.factor_of_safety;
    CHECK(f < last);
    last = f;
  }
  const lem_root none = plane_failure_yield_kh(cut, {0.0, 30 * deg}, gamma_r, {});
  CHECK_FALSE(none.exists);
  CHECK_THAT(none.reason, Contains("fails without an earthquake"));
}

TEST_CASE("Water fill at which F = 1, and F falls as the crack fills", "[lem]") {
  const plane_failure_loads l = with_crack(tension_crack::in_upper_slope(12.0));
  const lem_root fill = plane_failure_fill_for_fos(cut, {20e3, 38 * deg}, gamma_r, l);
  REQUIRE(fill.exists);
  CHECK(fill.value > 0.0);
  CHECK(fill.value < 1.0);
  // Bisection to 1e-10 in the fill; |dF/dfill| here is O(1), so F is 1 within 1e-8.
  CHECK(fill.factor_of_safety == Approx(1.0).margin(1e-8));
  const textbook_plane at_root =
      textbook(30, 60 * deg, 35 * deg, 12.0, fill.value * 12.0, {20e3, 38 * deg}, 0, false);
  CHECK(at_root.fos == Approx(1.0).margin(1e-8));
  double last = std::numeric_limits<double>::infinity();
  for (double f = 0.0; f <= 1.0; f += 0.1) {
    const double now = analyse_plane_failure(cut, rough, gamma_r,
                                             with_crack(tension_crack::in_upper_slope(12.0), f))
                           .sliding.factor_of_safety;
    CHECK(now < last);
    last = now;
  }
  const lem_root never = plane_failure_fill_for_fos(cut, {2e6, 40 * deg}, gamma_r, l);
  CHECK_FALSE(never.exists);
  CHECK_THAT(never.reason, Contains("full level"));
  const lem_root already = plane_failure_fill_for_fos(cut, {0.0, 20 * deg}, gamma_r, l);
  CHECK_FALSE(already.exists);
  CHECK_THAT(already.reason, Contains("already dry"));
}

TEST_CASE("Anchor force: active and passive forms, the solver and the best angle", "[lem]") {
  const plane_failure_loads base = with_crack(tension_crack::in_upper_slope(10.0), 1.0);
  const plane_failure_result bare = analyse_plane_failure(cut, rough, gamma_r, base);
  const double n0 = bare.sliding.normal_force, s0 = bare.sliding.driving_force;
  const double ca = rough.cohesion * bare.base_length, tf = std::tan(rough.friction_angle);
  for (double plunge : {-10.0, 0.0, 20.0, 40.0}) {
    // beta: the angle between the bolt and the plane's up-dip direction.
    const double beta = (plunge + 35) * deg, t = 2e6;
    plane_failure_loads active = base, passive = base;
    active.anchor = {t, plunge * deg, anchor_mode::active};
    passive.anchor = {t, plunge * deg, anchor_mode::passive};
    const double f_active = (ca + (n0 + t * std::sin(beta)) * tf) / (s0 - t * std::cos(beta));
    const double f_passive = (ca + (n0 + t * std::sin(beta)) * tf + t * std::cos(beta)) / s0;
    INFO("plunge " << plunge);
    CHECK(analyse_plane_failure(cut, rough, gamma_r, active).sliding.factor_of_safety ==
          Approx(f_active).epsilon(round_off));
    CHECK(analyse_plane_failure(cut, rough, gamma_r, passive).sliding.factor_of_safety ==
          Approx(f_passive).epsilon(round_off));
    // The solver against the closed form T = (F s0 - c A - n0 tan phi) / (F cos b + sin b tan phi).
    for (double target : {1.3, 1.5}) {
      const lem_root r = plane_failure_anchor_force_for_fos(cut, rough, gamma_r, active, target);
      REQUIRE(r.exists);
      const double closed =
          (target * s0 - ca - n0 * tf) / (target * std::cos(beta) + std::sin(beta) * tf);
      // Bisection to 1e-12 of a bracket of at most 2^20 weights: 1e-9 relative is safe.
      CHECK(r.value == Approx(closed).epsilon(1e-9));
    }
  }
  // The cheapest active anchor makes tan(beta) = tan(phi) / F with the plane (scan in 0.1 deg).
  const double target = 1.5;
  double best_plunge = 0, best_force = std::numeric_limits<double>::infinity();
  for (double plunge = -30.0; plunge <= 50.0; plunge += 0.1) {
    plane_failure_loads l = base;
    l.anchor.plunge = plunge * deg;
    const lem_root r = plane_failure_anchor_force_for_fos(cut, rough, gamma_r, l, target);
    REQUIRE(r.exists);
    if (r.value < best_force) {
      best_force = r.value;
      best_plunge = plunge;
    }
  }
  CHECK(std::abs((best_plunge + 35) * deg - std::atan(tf / target)) <= 0.1 * deg);
  // The normal-referenced angle: 0 is square to the plane, which leaves S unchanged.
  plane_failure_loads square = base;
  square.anchor = anchor_from_plane_normal(1e6, 0.0, 35 * deg);
  const plane_failure_result sq = analyse_plane_failure(cut, rough, gamma_r, square);
  CHECK(sq.sliding.driving_force == Approx(s0).epsilon(round_off));
  CHECK(sq.sliding.normal_force == Approx(n0 + 1e6).epsilon(round_off));
  // Already stable: T = 0 with the reason.
  const lem_root none = plane_failure_anchor_force_for_fos(cut, rough, gamma_r, {}, 1.0);
  CHECK(none.exists);
  CHECK(none.value == 0.0);
  CHECK_THAT(none.reason, Contains("without an anchor"));
}

TEST_CASE("Surcharge: only the part on the block loads it", "[lem]") {
  // z = 10 m crack: the block's top runs from the crest to the crack.
  const plane_failure_result plain =
      analyse_plane_failure(cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(10)));
  const double crest = 30 / std::tan(60 * deg), crack = plain.crack_y;
  plane_failure_loads l = with_crack(tension_crack::in_upper_slope(10));
  l.surcharge.lines.push_back({crest + 1.0, 100e3});
  l.surcharge.lines.push_back({crack + 0.5, 1e9}); // behind the crack: on the stable rock
  l.surcharge.strips.push_back({crack - 2.0, crack + 5.0, 30e3});
  const plane_failure_result r = analyse_plane_failure(cut, rough, gamma_r, l);
  CHECK(r.surcharge_force == Approx(100e3 + 2.0 * 30e3).epsilon(round_off));
  // A vertical load adds W-like terms: F = (cA + (W + Q) cos tan phi) / ((W + Q) sin).
  const double s = std::sin(35 * deg), c = std::cos(35 * deg);
  const double wq = plain.weight + r.surcharge_force;
  CHECK(r.sliding.factor_of_safety ==
        Approx((rough.cohesion * plain.base_length + wq * c * std::tan(rough.friction_angle)) /
               (wq * s))
            .epsilon(round_off));
  plane_failure_loads off = l;
  off.surcharge.lines.push_back({crest - 1.0, 1.0});
  CHECK_THAT(thrown_message([&] { analyse_plane_failure(cut, rough, gamma_r, off); }),
             Contains("surcharge line load y") && Contains("upper slope"));
  plane_failure_loads empty = l;
  empty.surcharge.strips.push_back({40.0, 40.0, 1.0});
  CHECK_THAT(thrown_message([&] { analyse_plane_failure(cut, rough, gamma_r, empty); }),
             Contains("surcharge strip to = 40") && Contains("positive extent"));
}

TEST_CASE("Plane failure's degenerate cases are reported, never a NaN", "[lem]") {
  // Lift-off: kh beyond cot psi_p (1.43 here) with a full crack leaves N' < 0, the textbook's
  // W (cos psi_p - kh sin psi_p) - U - V sin psi_p.
  const plane_failure_result lifted = analyse_plane_failure(
      cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(10.0), 1.0, 1.5));
  CHECK(lifted.sliding.status == sliding_status::lifts_off);
  CHECK(lifted.sliding.factor_of_safety == 0.0);
  CHECK(lifted.sliding.normal_force < 0.0);
  CHECK_THAT(lifted.sliding.message, Contains("lifts off"));
  // An active anchor along the plane up-dip stronger than the driving force: not driven.
  plane_failure_loads held;
  held.anchor = {1e9, -35 * deg, anchor_mode::active};
  const plane_failure_result h = analyse_plane_failure(cut, rough, gamma_r, held);
  CHECK(h.sliding.status == sliding_status::not_driven);
  CHECK(std::isinf(h.sliding.factor_of_safety));
  CHECK_THAT(h.sliding.message, Contains("nothing drives the block"));
  // The yield kh when the block lifts off before F reaches 1: the jump, said in words.
  const plane_failure_slope sticky{10.0, 80 * deg, 60 * deg, 0.0};
  const lem_root k = plane_failure_yield_kh(sticky, {2e6, 10 * deg}, gamma_r, {});
  REQUIRE(k.exists);
  CHECK_THAT(k.reason, Contains("jumps"));
  // theta <= phi, c = 0, dry: F = tan phi / tan psi_p >= 1 exactly, no failure by weight alone.
  const plane_failure_result stable = analyse_plane_failure(cut, {0.0, 35 * deg}, gamma_r, {});
  CHECK(stable.sliding.factor_of_safety == Approx(1.0).epsilon(round_off));

  const auto msg = [](const plane_failure_slope& s, const plane_failure_loads& l) {
    return thrown_message([&] { analyse_plane_failure(s, rough, gamma_r, l); });
  };
  CHECK_THAT(msg({30, 60 * deg, 60 * deg, 0}, {}),
             Contains("slope.plane_angle = 1.04") && Contains("does not daylight"));
  CHECK_THAT(msg({30, 60 * deg, 35 * deg, 35 * deg}, {}),
             Contains("slope.plane_angle") && Contains("never meets the upper slope"));
  CHECK_THAT(msg({-1, 60 * deg, 35 * deg, 0}, {}), Contains("slope.height = -1"));
  CHECK_THAT(msg(cut, with_crack(tension_crack::behind_crest(40))),
             Contains("crack.value (b) = 40") && Contains("plane's exit"));
  CHECK_THAT(msg(cut, with_crack(tension_crack::in_upper_slope(25))),
             Contains("crack.value (depth) = 25"));
  CHECK_THAT(msg(cut, with_crack(tension_crack::in_face(5))), Contains("crack.value (depth) = 5"));
  CHECK_THAT(msg({30, 90 * deg, 35 * deg, 0}, with_crack(tension_crack::in_face(25))),
             Contains("vertical face has none"));
  CHECK_THAT(msg(cut, with_crack(tension_crack::in_upper_slope(5), 1.2)),
             Contains("water.fill = 1.2"));
  plane_failure_loads bad;
  bad.seismic.kv = 1.0;
  CHECK_THAT(msg(cut, bad), Contains("seismic.kv = 1"));
  bad = {};
  bad.seismic.kh = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(msg(cut, bad), Contains("seismic.kh = nan"));
  bad = {};
  bad.water.unit_weight = 0.0;
  CHECK_THAT(msg(cut, bad), Contains("water.unit_weight = 0"));
  bad = {};
  bad.anchor = {-1.0, 0.0, anchor_mode::active};
  CHECK_THAT(msg(cut, bad), Contains("anchor.force = -1"));
  // A passive bolt at 80 deg plunge on a 35 deg plane points down the dip: sliding shortens it.
  bad.anchor = {1e5, 80 * deg, anchor_mode::passive};
  CHECK_THAT(msg(cut, bad), Contains("passive anchor's component against the sliding") &&
                                Contains("tension only"));
  bad.anchor.mode = anchor_mode::active; // active: it simply adds to the driving force
  CHECK(analyse_plane_failure(cut, rough, gamma_r, bad).sliding.driving_force >
        analyse_plane_failure(cut, rough, gamma_r, {}).sliding.driving_force);
}

TEST_CASE("Polygon LEM: the textbook's section gives the textbook's F under every load", "[lem]") {
  const fdem::geometry::polygon section = section_of(cut);
  const sliding_plane plane{{0.0, 0.0}, 35 * deg};
  // The section: its vertices where the textbook puts them.
  CHECK(section[3].x() == Approx(30 / std::tan(60 * deg)).epsilon(round_off));
  CHECK(section[3].y() == 30.0);
  CHECK(section[2].y() == 30.0);
  // No loads: the existing polygon LEM.
  const section_result plain = analyse_polygon_wedge(section, plane, rough, gamma_r, {});
  CHECK(plain.sliding.factor_of_safety ==
        Approx(factor_of_safety_polygon(section, plane, rough, gamma_r)).epsilon(round_off));
  for (const anchor_mode mode : {anchor_mode::active, anchor_mode::passive}) {
    for (double fill : {0.0, 0.5, 1.0}) {
      plane_failure_loads l = with_crack(tension_crack::in_upper_slope(9.0), fill, 0.12);
      l.seismic.kv = 0.05;
      l.surcharge.lines.push_back({20.0, 80e3});
      l.surcharge.strips.push_back({25.0, 35.0, 25e3});
      l.anchor = {300e3, 20 * deg, mode};
      const plane_failure_result hb = analyse_plane_failure(cut, rough, gamma_r, l);
      section_loads s;
      s.crack_y = hb.crack_y;
      s.water.kind = section_water_kind::hoek_bray;
      s.water.fill = fill;
      s.seismic = l.seismic;
      s.surcharge = l.surcharge;
      s.anchor = l.anchor;
      const section_result p = analyse_polygon_wedge(section, plane, rough, gamma_r, s);
      INFO("fill " << fill << ", mode " << static_cast<int>(mode));
      CHECK(p.weight == Approx(hb.weight).epsilon(round_off));
      CHECK(p.crack_depth == Approx(hb.crack_depth).epsilon(round_off));
      CHECK(p.surcharge_force == Approx(hb.surcharge_force).epsilon(round_off));
      CHECK(p.base_water_force.norm() == Approx(hb.uplift).epsilon(round_off).margin(1e-9));
      CHECK(p.crack_water_force.norm() ==
            Approx(hb.crack_water_force).epsilon(round_off).margin(1e-9));
      CHECK(p.sliding.factor_of_safety == Approx(hb.sliding.factor_of_safety).epsilon(round_off));
    }
  }
  // The heads a DEM scene would read: z_w at the crack's base, zero at the toe, linear between;
  // in the crack, hydrostatic up to z_w above its base; without a crack, the mid-length peak.
  const textbook_plane_water tw =
      make_textbook_plane_water({0, 0}, {20 * std::cos(35 * deg), 20 * std::sin(35 * deg)}, 0.5, 8);
  CHECK(tw.plane_head(tw.top) == Approx(4.0).epsilon(round_off));
  CHECK(tw.plane_head(tw.foot) == 0.0);
  CHECK(tw.plane_head(0.25 * tw.top) == Approx(1.0).epsilon(round_off));
  CHECK(tw.plane_head(1.5 * tw.top) == 0.0);
  CHECK(tw.crack_head(tw.top + Eigen::Vector2d(0, 1)) == Approx(3.0).epsilon(round_off));
  const textbook_plane_water none = make_textbook_plane_water({0, 0}, tw.top, 1.0, 0.0);
  CHECK(none.plane_head(0.5 * tw.top) == Approx(0.5 * tw.top.y()).epsilon(round_off));
  CHECK(none.plane_head(0.25 * tw.top) == Approx(0.25 * tw.top.y()).epsilon(round_off));
  CHECK(none.crack_head(tw.top) == 0.0);
  // Without a crack, the textbook's mid-length triangle.
  section_loads wet;
  wet.water.kind = section_water_kind::hoek_bray;
  wet.water.fill = 0.8;
  plane_failure_loads hb_wet;
  hb_wet.water.fill = 0.8;
  CHECK(analyse_polygon_wedge(section, plane, rough, gamma_r, wet).sliding.factor_of_safety ==
        Approx(analyse_plane_failure(cut, rough, gamma_r, hb_wet).sliding.factor_of_safety)
            .epsilon(round_off));
  // The solvers agree with the textbook's: bisection to 1e-10 on both sides.
  section_loads cracked;
  cracked.crack_y =
      analyse_plane_failure(cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(9.0)))
          .crack_y;
  cracked.water.kind = section_water_kind::hoek_bray;
  const lem_root kp = polygon_yield_kh(section, plane, rough, gamma_r, cracked);
  const lem_root kh =
      plane_failure_yield_kh(cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(9.0)));
  REQUIRE(kp.exists);
  CHECK(kp.value == Approx(kh.value).margin(1e-9));
  const lem_root tp = polygon_anchor_force_for_fos(section, plane, rough, gamma_r, cracked, 2.0);
  const lem_root th = plane_failure_anchor_force_for_fos(
      cut, rough, gamma_r, with_crack(tension_crack::in_upper_slope(9.0)), 2.0);
  REQUIRE(tp.exists);
  CHECK(tp.value == Approx(th.value).epsilon(1e-9));
}

TEST_CASE("Polygon LEM under a phreatic surface: Archimedes and the hydrostatic closed form",
          "[lem]") {
  const fdem::geometry::polygon section = section_of(cut);
  const sliding_plane plane{{0.0, 0.0}, 35 * deg};
  section_loads s;
  s.crack_y = 30.0;
  s.water.kind = section_water_kind::phreatic;
  s.water.unit_weight = gamma_w;
  // A level water table at z_w: the water presses on every face of the block below it (base,
  // crack, the face ponded in front of the toe), so the net water force is the buoyancy of the
  // block's part below z_w (clipped here independently of the edge integrals).
  for (double level : {5.0, 15.0, 60.0}) {
    s.water.surface.points = {{-30.0, level}, {250.0, level}};
    const section_result r = analyse_polygon_wedge(section, plane, rough, gamma_r, s);
    const Eigen::Vector2d total = r.base_water_force + r.crack_water_force + r.surface_water_force;
    const double submerged = std::abs(
        fdem::geometry::signed_area(fdem::geometry::clip(r.wedge.region, {0.0, 1.0}, level)));
    INFO("level " << level);
    CHECK(total.x() == Approx(0.0).margin(round_off * gamma_w * r.wedge.area));
    CHECK(total.y() == Approx(gamma_w * submerged).epsilon(round_off));
    // The base's share alone: head z_w - z on the plane up to z_w, over the crack's base.
    const double crack_base = 30.0 * std::tan(35 * deg);
    const double wet_height = std::min(level, crack_base);
    const double base_integral =
        (level * wet_height - 0.5 * wet_height * wet_height) / std::sin(35 * deg);
    CHECK(r.base_water_force.norm() == Approx(gamma_w * base_integral).epsilon(round_off));
    // The crack: hydrostatic from z_w down to its base, over its wet height up to z = H.
    const double below_top = std::max(0.0, level - 30.0);
    const double crack_expected =
        level > crack_base
            ? -0.5 * gamma_w * (std::pow(level - crack_base, 2) - below_top * below_top)
            : 0.0;
    CHECK(r.crack_water_force.x() == Approx(crack_expected).epsilon(round_off).margin(1e-6));
  }
  // A sloping, bent surface: F falls as it rises.
  double last = std::numeric_limits<double>::infinity();
  for (double rise : {0.0, 3.0, 6.0, 9.0}) { // from the toe to 21 + rise m at the crack
    s.water.surface.points = {{-30.0, 0.0}, {0.0, 0.0}, {30.0, 21 + rise}, {250.0, 25 + rise}};
    const double f =
        analyse_polygon_wedge(section, plane, rough, gamma_r, s).sliding.factor_of_safety;
    CHECK(f < last);
    last = f;
  }
  section_loads bad = s;
  bad.water.surface.points = {{0.0, 5.0}, {-1.0, 6.0}};
  CHECK_THAT(thrown_message([&] { analyse_polygon_wedge(section, plane, rough, gamma_r, bad); }),
             Contains("water.surface vertex y = -1") && Contains("single-valued"));
  bad.water.surface.points = {{5.0, 5.0}, {10.0, 6.0}};
  CHECK_THAT(thrown_message([&] { analyse_polygon_wedge(section, plane, rough, gamma_r, bad); }),
             Contains("block y = ") && Contains("span"));
  bad = s;
  bad.crack_y = 100.0;
  CHECK_THAT(thrown_message([&] { analyse_polygon_wedge(section, plane, rough, gamma_r, bad); }),
             Contains("crack_y = 100") && Contains("must cut the block"));
}

namespace {

// An asymmetric wedge: planes a 45/105 and b 70/235, face 65/185, upper slope 12/195 (dip/dip
// direction in degrees), H = 40 m, with different strengths on its two planes.
const wedge_slope asymmetric{{45 * deg, 105 * deg},
                             {70 * deg, 235 * deg},
                             {65 * deg, 185 * deg},
                             {12 * deg, 195 * deg},
                             40.0};
const joint_strength plane_a{24e3, 20 * deg}, plane_b{48e3, 30 * deg};

double angle_between(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  return std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0));
}

// Hoek & Bray's short method, F = 3 / (gamma_r H) (c_a X + c_b Y) + (A - gamma_w / (2 gamma_r)
// X) tan phi_a + (B - gamma_w / (2 gamma_r) Y) tan phi_b, with its angles between the lines 1
// (a with the face), 2 (b with the face), 3 (a with the upper slope), 4 (b with the upper slope),
// 5 (a with b) and the normals, computed here from the planes' orientations.
double short_method(const wedge_slope& w, double unit_weight, double fill) {
  const Eigen::Vector3d na = upward_normal(w.plane_a), nb = upward_normal(w.plane_b);
  const Eigen::Vector3d nf = upward_normal(w.face), nu = upward_normal(w.upper_slope);
  const Eigen::Vector3d l1 = na.cross(nf), l2 = nb.cross(nf), l3 = na.cross(nu), l4 = nb.cross(nu),
                        l5 = na.cross(nb);
  const double psi5 = std::asin(std::abs(l5.normalized().z()));
  const double theta_ab = angle_between(na, nb);
  const double x = std::sin(angle_between(l2, l4)) /
                   (std::sin(angle_between(l4, l5)) * std::abs(std::cos(angle_between(l2, na))));
  const double y = std::sin(angle_between(l1, l3)) /
                   (std::sin(angle_between(l3, l5)) * std::abs(std::cos(angle_between(l1, nb))));
  const double s2 = std::pow(std::sin(theta_ab), 2);
  const double a = (std::cos(w.plane_a.dip) - std::cos(w.plane_b.dip) * std::cos(theta_ab)) /
                   (std::sin(psi5) * s2);
  const double b = (std::cos(w.plane_b.dip) - std::cos(w.plane_a.dip) * std::cos(theta_ab)) /
                   (std::sin(psi5) * s2);
  const double k = fill * gamma_w / (2 * unit_weight);
  return 3 / (unit_weight * w.height) * (plane_a.cohesion * x + plane_b.cohesion * y) +
         (a - k * x) * std::tan(plane_a.friction_angle) +
         (b - k * y) * std::tan(plane_b.friction_angle);
}

wedge_loads wedge_with(double fill, double kh = 0.0) {
  wedge_loads l;
  l.water.fill = fill;
  l.water.unit_weight = gamma_w;
  l.seismic.kh = kh;
  return l;
}

} // namespace

TEST_CASE("Wedge: the short method, dry and saturated", "[lem]") {
  for (double fill : {0.0, 0.5, 1.0}) {
    const wedge_result r = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, wedge_with(fill));
    INFO("fill " << fill);
    CHECK(r.mode == wedge_mode::both_planes);
    CHECK(r.message.empty());
    CHECK(r.factor_of_safety == Approx(short_method(asymmetric, 25e3, fill)).epsilon(round_off));
  }
  // Its geometry: every corner on its three planes, the volume by the divergence theorem.
  const wedge_result r = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, {});
  const Eigen::Vector3d na = upward_normal(asymmetric.plane_a),
                        nb = upward_normal(asymmetric.plane_b), nf = upward_normal(asymmetric.face),
                        nu = upward_normal(asymmetric.upper_slope);
  const auto& [o, top, ca, cb] = r.vertices;
  const double tol = 1e-12 * asymmetric.height;
  CHECK(std::abs(na.dot(top - o)) < tol);
  CHECK(std::abs(nb.dot(top - o)) < tol);
  CHECK(std::abs(na.dot(ca)) < tol);
  CHECK(std::abs(nf.dot(ca)) < tol);
  CHECK(std::abs(nu.dot(ca - top)) < tol);
  CHECK(std::abs(nb.dot(cb)) < tol);
  CHECK(std::abs(nf.dot(cb)) < tol);
  CHECK(std::abs(nu.dot(cb - top)) < tol);
  CHECK(top.z() == Approx(asymmetric.height).epsilon(round_off));
  // V = (1/3) sum over faces of area * (outward normal . a point of the face).
  const auto face_term = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& s, const Eigen::Vector3d& inside) {
    Eigen::Vector3d n = (q - p).cross(s - p);
    if (n.dot(p - inside) < 0) n = -n;
    return 0.5 * n.dot(p) / 3.0;
  };
  const Eigen::Vector3d mid = 0.25 * (o + top + ca + cb);
  const double volume = face_term(o, top, ca, mid) + face_term(o, top, cb, mid) +
                        face_term(o, ca, cb, mid) + face_term(top, ca, cb, mid);
  CHECK(r.volume == Approx(volume).epsilon(round_off));
}

TEST_CASE("Wedge: symmetric planes give the wedge factor on the plane formula", "[lem]") {
  // F_w = k tan phi / tan psi_i with k = sin(beta) / sin(xi / 2), beta = 90 deg for a wedge
  // symmetric about the vertical plane through its line of intersection, xi its included angle.
  for (double dip : {50.0, 60.0, 75.0}) {
    for (double spread : {20.0, 35.0, 60.0}) {
      const wedge_slope w{{dip * deg, (180 - spread) * deg},
                          {dip * deg, (180 + spread) * deg},
                          {80 * deg, 180 * deg},
                          {5 * deg, 180 * deg},
                          25.0};
      const joint_strength j{0.0, 35 * deg};
      const wedge_result r = analyse_wedge(w, j, j, gamma_r, {});
      const double xi =
          180 * deg - angle_between(upward_normal(w.plane_a), upward_normal(w.plane_b));
      const double k = 1.0 / std::sin(xi / 2);
      INFO("dip " << dip << ", spread " << spread);
      CHECK(r.mode == wedge_mode::both_planes);
      CHECK(r.intersection_trend == Approx(180 * deg).epsilon(round_off));
      CHECK(r.factor_of_safety ==
            Approx(k * std::tan(35 * deg) / std::tan(r.intersection_plunge)).epsilon(round_off));
      // The yield acceleration along the line's trend: in the symmetric plane R has the
      // components W (cos psi - kh sin psi) across and W (sin psi + kh cos psi) along the line.
      wedge_loads quake;
      quake.heading = seismic_heading::along_intersection;
      const double p = r.intersection_plunge, t = std::tan(35 * deg);
      const double closed =
          (k * std::cos(p) * t - std::sin(p)) / (std::cos(p) + k * std::sin(p) * t);
      if (closed > 0) {
        const lem_root y = wedge_yield_kh(w, j, j, gamma_r, quake, 1.0, 1e-12);
        REQUIRE(y.exists);
        CHECK(y.value == Approx(closed).margin(1e-10));
      }
    }
  }
}

TEST_CASE("Wedge: the free body balances, computed another way", "[lem]") {
  // With water, kh at an azimuth, an active anchor and an external force: solve
  // [n_a n_b i] (-N_a, -N_b, S) = R with Eigen's LU, independently of the reciprocal basis.
  wedge_loads l = wedge_with(0.7, 0.15);
  l.heading = seismic_heading::azimuth;
  l.heading_azimuth = 170 * deg;
  l.seismic.kv = 0.05;
  l.anchor = {5e6, 0.0, 20 * deg, anchor_mode::active};
  l.external_force = {1e5, -2e5, -3e6};
  const wedge_result r = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, l);
  REQUIRE(r.mode == wedge_mode::both_planes);
  const Eigen::Vector3d na = upward_normal(asymmetric.plane_a),
                        nb = upward_normal(asymmetric.plane_b);
  const Eigen::Vector3d anchor(0.0, std::cos(20 * deg), -std::sin(20 * deg));
  const Eigen::Vector3d heading(std::sin(170 * deg), std::cos(170 * deg), 0.0);
  const Eigen::Vector3d load = Eigen::Vector3d(0, 0, -(1 - 0.05) * r.weight) +
                               0.15 * r.weight * heading + r.water_force_a * na +
                               r.water_force_b * nb + 5e6 * anchor + l.external_force;
  CHECK((load - r.active_force).norm() <= round_off * load.norm());
  Eigen::Matrix3d basis;
  basis << na, nb, r.intersection;
  const Eigen::Vector3d x = basis.fullPivLu().solve(load);
  CHECK(r.normal_a == Approx(-x[0]).epsilon(1e-10));
  CHECK(r.normal_b == Approx(-x[1]).epsilon(1e-10));
  CHECK(r.driving_force == Approx(x[2]).epsilon(1e-10));
  const double resisting = plane_a.cohesion * r.area_a + plane_b.cohesion * r.area_b -
                           x[0] * std::tan(plane_a.friction_angle) -
                           x[1] * std::tan(plane_b.friction_angle);
  CHECK(r.factor_of_safety == Approx(resisting / x[2]).epsilon(1e-10));
  // kv rescales the weight, as in a section (water does not depend on the unit weight).
  wedge_loads rescaled = l;
  rescaled.seismic.kv = 0.0;
  rescaled.seismic.kh = 0.15 / 0.95;
  CHECK(analyse_wedge(asymmetric, plane_a, plane_b, 25e3 * 0.95, rescaled).factor_of_safety ==
        Approx(r.factor_of_safety).epsilon(round_off));
  // A passive anchor: the same normal forces, its component up the line joins the resistance.
  wedge_loads passive = l;
  passive.anchor.mode = anchor_mode::passive;
  const wedge_result p = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, passive);
  const Eigen::Vector3d t = basis.fullPivLu().solve(5e6 * anchor);
  CHECK(p.normal_a == Approx(r.normal_a).epsilon(1e-10));
  CHECK(p.driving_force == Approx(x[2] - t[2]).epsilon(1e-10));
  CHECK(p.factor_of_safety == Approx((resisting - t[2]) / (x[2] - t[2])).epsilon(1e-10));
  // A surcharge pressure on the top face is a vertical force q times its plan area.
  wedge_loads pressed = l, pushed = l;
  pressed.surcharge_pressure = 50e3;
  const wedge_result q = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, pressed);
  const Eigen::Vector3d top = r.vertices[1], ca = r.vertices[2], cb = r.vertices[3];
  const double plan = 0.5 * std::abs((ca.x() - top.x()) * (cb.y() - top.y()) -
                                     (cb.x() - top.x()) * (ca.y() - top.y()));
  CHECK(q.surcharge_force == Approx(50e3 * plan).epsilon(round_off));
  pushed.external_force += Eigen::Vector3d(0, 0, -50e3 * plan);
  CHECK(q.factor_of_safety ==
        Approx(analyse_wedge(asymmetric, plane_a, plane_b, 25e3, pushed).factor_of_safety)
            .epsilon(round_off));
  // A passive anchor pulling along the line of intersection is refused.
  wedge_loads along = l;
  along.anchor = {1e6, r.intersection_trend, r.intersection_plunge, anchor_mode::passive};
  CHECK_THAT(thrown_message([&] { analyse_wedge(asymmetric, plane_a, plane_b, 25e3, along); }),
             Contains("passive anchor's component against the sliding"));
  // The anchor solver reaches its target.
  const lem_root need =
      wedge_anchor_force_for_fos(asymmetric, plane_a, plane_b, 25e3, wedge_with(1.0), 1.5);
  REQUIRE(need.exists);
  CHECK(need.factor_of_safety == Approx(1.5).margin(1e-8));
  const lem_root fill = wedge_fill_for_fos(asymmetric, plane_a, plane_b, 25e3, {}, 1.5);
  REQUIRE(fill.exists);
  CHECK(short_method(asymmetric, 25e3, fill.value) == Approx(1.5).margin(1e-8));
}

TEST_CASE("Wedge: one plane alone, lift-off and not driven", "[lem]") {
  // Pulled off plane b (a force along n_b): it slides on plane a alone, with F from plane a's
  // normal force and the tangential load in it.
  const Eigen::Vector3d na = upward_normal(asymmetric.plane_a),
                        nb = upward_normal(asymmetric.plane_b);
  const wedge_result dry = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, {});
  wedge_loads off_b;
  off_b.external_force = 0.9 * dry.weight * nb;
  const wedge_result r = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, off_b);
  REQUIRE(r.mode == wedge_mode::plane_a);
  const Eigen::Vector3d load = Eigen::Vector3d(0, 0, -dry.weight) + off_b.external_force;
  const double normal = -load.dot(na);
  const double tangential = (load - load.dot(na) * na).norm();
  CHECK(r.normal_a == Approx(normal).epsilon(round_off));
  CHECK(r.normal_b == 0.0);
  CHECK(
      r.factor_of_safety ==
      Approx((plane_a.cohesion * r.area_a + normal * std::tan(plane_a.friction_angle)) / tangential)
          .epsilon(round_off));
  CHECK(r.sliding_direction.dot(nb) >= 0.0); // it opens plane b
  wedge_loads off_a;
  off_a.external_force = 0.9 * dry.weight * na;
  CHECK(analyse_wedge(asymmetric, plane_a, plane_b, 25e3, off_a).mode == wedge_mode::plane_b);

  wedge_loads up;
  up.external_force = {0.0, 0.0, 2.0 * dry.weight};
  const wedge_result lifted = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, up);
  CHECK(lifted.mode == wedge_mode::lifts_off);
  CHECK(lifted.factor_of_safety == 0.0);
  CHECK_THAT(lifted.message, Contains("lifts off"));

  wedge_loads pushed;
  pushed.external_force = -3.0 * dry.weight * dry.intersection;
  const wedge_result held = analyse_wedge(asymmetric, plane_a, plane_b, 25e3, pushed);
  CHECK(held.mode == wedge_mode::not_driven);
  CHECK(std::isinf(held.factor_of_safety));
  CHECK_THAT(held.message, Contains("nothing drives"));

  // A steep, narrow wedge lifts off under the textbook's full water.
  const wedge_slope narrow{
      {60 * deg, 150 * deg}, {60 * deg, 210 * deg}, {70 * deg, 180 * deg}, {0.0, 0.0}, 20.0};
  const wedge_result soaked = analyse_wedge(narrow, plane_a, plane_a, 26e3, wedge_with(1.0));
  CHECK(soaked.mode == wedge_mode::lifts_off);
}

TEST_CASE("Wedge: orientations from normals, and the wedge of a given face height", "[lem]") {
  for (const plane_orientation& p :
       {asymmetric.plane_a, asymmetric.plane_b, asymmetric.face, asymmetric.upper_slope}) {
    const plane_orientation back = orientation_of(-3.0 * upward_normal(p));
    CHECK(back.dip == Approx(p.dip).epsilon(round_off));
    CHECK(back.dip_direction == Approx(p.dip_direction).epsilon(round_off));
  }
  CHECK(orientation_of({0.0, 0.0, 2.0}).dip == 0.0);
  // Under a horizontal upper slope the line rises exactly the face's height.
  const wedge_slope flat = wedge_from_face_height(asymmetric.plane_a, asymmetric.plane_b,
                                                  asymmetric.face, {0.0, 0.0}, 25.0);
  CHECK(flat.height == Approx(25.0).epsilon(round_off));
  // Under a rising one, the crest point straight up the face from the daylight point lies on the
  // upper slope through the line's top, 25 m above the daylight point.
  const wedge_slope w = wedge_from_face_height(asymmetric.plane_a, asymmetric.plane_b,
                                               asymmetric.face, asymmetric.upper_slope, 25.0);
  CHECK(w.height > 25.0);
  const wedge_result r = analyse_wedge(w, plane_a, plane_b, 25e3, {});
  const double f = asymmetric.face.dip, dd = asymmetric.face.dip_direction;
  const Eigen::Vector3d crest(-std::sin(dd) / std::tan(f) * 25.0,
                              -std::cos(dd) / std::tan(f) * 25.0, 25.0);
  CHECK(std::abs(upward_normal(w.upper_slope).dot(crest - r.vertices[1])) < 1e-12 * 25.0);
  CHECK(std::abs(upward_normal(w.face).dot(crest)) < 1e-12 * 25.0);
  CHECK_THAT(thrown_message([&] {
               wedge_from_face_height(asymmetric.plane_a, asymmetric.plane_b, asymmetric.face,
                                      asymmetric.upper_slope, -1.0);
             }),
             Contains("face_height = -1"));
}

TEST_CASE("Wedge: planes that cut off no wedge are refused by name", "[lem]") {
  const auto msg = [](const wedge_slope& w) {
    return thrown_message([&] { analyse_wedge(w, plane_a, plane_b, 25e3, {}); });
  };
  wedge_slope w = asymmetric;
  w.plane_b = w.plane_a;
  CHECK_THAT(msg(w), Contains("plane_b") && Contains("parallel"));
  w = asymmetric;
  w.face = {25 * deg, 185 * deg}; // flatter than the line of intersection (31 deg)
  CHECK_THAT(msg(w), Contains("line of intersection") && Contains("daylight in the face"));
  w = asymmetric;
  w.upper_slope = {40 * deg, 160 * deg};
  CHECK_THAT(msg(w), Contains("line of intersection") && Contains("upper slope"));
  w = asymmetric;
  // Both planes dip east: their line daylights, but the crest runs inside their V, unbounded.
  w.plane_a = {40 * deg, 170 * deg};
  w.plane_b = {80 * deg, 95 * deg};
  CHECK_THAT(msg(w), Contains("wedge centroid") && Contains("no wedge"));
  w = asymmetric;
  w.height = 0.0;
  CHECK_THAT(msg(w), Contains("height = 0"));
  w = asymmetric;
  w.plane_a.dip = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(msg(w), Contains("plane_a.dip = nan"));
  wedge_loads l;
  l.water.fill = -0.1;
  CHECK_THAT(thrown_message([&] { analyse_wedge(asymmetric, plane_a, plane_b, 25e3, l); }),
             Contains("water.fill = -0.1"));
  l = {};
  l.seismic.kv = -1.5;
  CHECK_THAT(thrown_message([&] { analyse_wedge(asymmetric, plane_a, plane_b, 25e3, l); }),
             Contains("seismic.kv = -1.5"));
}

TEST_CASE("Random inputs: a number or a named refusal, never a NaN", "[lem]") {
  // 1000 draws per method (plane, polygon, wedge) over wide ranges (including lift-off and
  // impossible geometry): every call either throws invalid_parameter or returns F >= 0 (+inf only
  // when not driven, 0 only when lifting off) with a message exactly when not sliding.
  std::mt19937 rng(20261221);
  const auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  const auto consistent = [](double f, bool sliding, bool driven, bool lifted,
                             const std::string& message) {
    CHECK_FALSE(std::isnan(f));
    CHECK(f >= 0.0);
    CHECK(std::isinf(f) == !driven);
    if (lifted) CHECK(f == 0.0);
    CHECK(message.empty() == sliding);
  };
  int plane_ok = 0, section_ok = 0, wedge_ok = 0;
  // The polygon LEM sees the draws' sections unvalidated (a plane steeper than the face, an
  // upper slope steeper than the plane): its own checks must refuse what makes no block.
  const auto raw_section = [](const plane_failure_slope& s) {
    const double crest = s.height / std::tan(s.face_angle);
    return fdem::geometry::polygon{{-20, -20},
                                   {200, -20},
                                   {200, s.height + (200 - crest) * std::tan(s.upper_slope_angle)},
                                   {crest, s.height},
                                   {0, 0},
                                   {-20, 0}};
  };
  for (int i = 0; i < 1000; ++i) {
    plane_failure_slope s{uniform(1, 100), uniform(10, 90) * deg, uniform(5, 85) * deg,
                          uniform(0, 40) * deg};
    plane_failure_loads l;
    const int kind = i % 5;
    l.crack = kind == 0   ? tension_crack::none()
              : kind == 1 ? tension_crack::behind_crest(uniform(-20, 40))
              : kind == 2 ? tension_crack::in_upper_slope(uniform(0, 30))
              : kind == 3 ? tension_crack::in_face(uniform(0, 100))
                          : tension_crack::critical();
    l.water.fill = uniform(0, 1);
    l.seismic = {uniform(0, 1.5), uniform(-0.5, 0.9)};
    l.anchor = {uniform(0, 5e6), uniform(-60, 80) * deg,
                i % 2 ? anchor_mode::active : anchor_mode::passive};
    const joint_strength j{uniform(0, 3e5), uniform(0, 60) * deg};
    try {
      const plane_failure_result r = analyse_plane_failure(s, j, gamma_r, l);
      const sliding_check& c = r.sliding;
      consistent(c.factor_of_safety, c.status == sliding_status::sliding,
                 c.status != sliding_status::not_driven, c.status == sliding_status::lifts_off,
                 c.message);
      ++plane_ok;
    } catch (const fdem::invalid_parameter&) {
    }
    section_loads sl;
    if (i % 3) sl.crack_y = uniform(-5, 150);
    sl.water.kind = i % 4 == 0   ? section_water_kind::dry
                    : i % 4 == 1 ? section_water_kind::hoek_bray
                                 : section_water_kind::phreatic;
    sl.water.fill = l.water.fill;
    sl.water.surface.points = {
        {-30, uniform(-5, 60)}, {uniform(0, 50), uniform(-5, 80)}, {300, uniform(-5, 120)}};
    sl.seismic = l.seismic;
    sl.anchor = l.anchor;
    try {
      const section_result r =
          analyse_polygon_wedge(raw_section(s), {{0, 0}, s.plane_angle}, j, gamma_r, sl);
      const sliding_check& c = r.sliding;
      consistent(c.factor_of_safety, c.status == sliding_status::sliding,
                 c.status != sliding_status::not_driven, c.status == sliding_status::lifts_off,
                 c.message);
      ++section_ok;
    } catch (const fdem::invalid_parameter&) {
    }
    const wedge_slope w{{uniform(20, 85) * deg, uniform(0, 360) * deg},
                        {uniform(20, 85) * deg, uniform(0, 360) * deg},
                        {uniform(30, 90) * deg, uniform(150, 210) * deg},
                        {uniform(0, 30) * deg, uniform(0, 360) * deg},
                        uniform(1, 60)};
    wedge_loads wl;
    wl.water.fill = uniform(0, 1);
    wl.seismic = l.seismic;
    wl.anchor = {uniform(0, 5e7), uniform(0, 360) * deg, uniform(-60, 80) * deg, l.anchor.mode};
    try {
      const wedge_result r = analyse_wedge(w, j, {uniform(0, 3e5), uniform(0, 60) * deg}, 25e3, wl);
      consistent(r.factor_of_safety,
                 r.mode == wedge_mode::both_planes || r.mode == wedge_mode::plane_a ||
                     r.mode == wedge_mode::plane_b,
                 r.mode != wedge_mode::not_driven, r.mode == wedge_mode::lifts_off, r.message);
      ++wedge_ok;
    } catch (const fdem::invalid_parameter&) {
    }
  }
  // Enough draws get through the refusals to mean something (255, 437 and 146 with this seed).
  INFO("plane " << plane_ok << ", section " << section_ok << ", wedge " << wedge_ok);
  CHECK(plane_ok > 150);
  CHECK(section_ok > 150);
  CHECK(wedge_ok > 100);
}
