// 1 and 2 threads give bitwise identical results (docs/ARCHITECTURE.md, "Step anatomy and
// determinism"): each contact's force is computed by one thread from block state only, and each
// block sums its own contact list in a fixed order, so no sum depends on the partition. Checked
// with == on every block's displacement, rotation and velocity and every lump point's shear
// force and flags, for plane strain and 3D models of a few hundred blocks under Mohr-Coulomb with
// local damping (and kinetic and adaptive damping, whose energy and Rayleigh sums run on one
// thread), and on relax().
#include "core_scenes.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <tuple>
#include <vector>

using namespace core_scenes;

namespace {

fdem::joint_set set_of(double dip_direction, double dip, double spacing, double offset) {
  fdem::joint_set s;
  s.dip_direction = dip_direction;
  s.dip = dip;
  s.spacing = spacing;
  s.offset = offset;
  // Weak enough that points slip and break during the run (so the flags and the capped shear
  // forces are exercised), c = 2 kPa, sigma_t = 1 kPa, phi = 28 deg.
  s.material = joint(28 * pi / 180, 2e3, 1e3);
  return s;
}

template <class Space, class T = double> fdem::model<Space, T> jointed_slope() {
  // Finer in plane strain, so that both models have a few hundred blocks.
  const double s = Space::dim == 2 ? 0.6 : 1.0;
  const std::vector<fdem::joint_set> sets{set_of(3 * pi / 2, 55 * pi / 180, 0.5 * s, 0.05),
                                          set_of(pi / 2, 35 * pi / 180, 0.4 * s, 0.1),
                                          set_of(0.0, pi / 2, 0.5, 0.0)};
  const double lx = Space::dim == 2 ? 1.0 : 1.5;
  const fdem::prism_domain dom{{{0, 0}, {7, 0}, {7, 4}, {4, 4}, {0, 0.6}}, lx};
  fdem::generation_options opt;
  opt.clip = true; // general convex blocks: trapezoids, triangles, pentagons among the patches
  fdem::rock_mass<Space> rm;
  if constexpr (Space::dim == 2)
    rm = fdem::generate_plane_strain(sets, dom, opt);
  else
    rm = fdem::generate_3d(sets, dom, opt);
  fdem::model<Space, T> m(rm, density);
  for (int b = 0; b < m.num_blocks(); ++b) {
    const auto c = m.centroid(b);
    const double y = c(Space::dim - 2), z = c(Space::dim - 1);
    if (z < 0.3 || y > 6.7)
      m.fix(b);
    else if constexpr (Space::dim == 3) {
      const double x = c.x();
      if (x < 0.3 || x > lx - 0.3) m.constrain(b, fdem::dof_plane_strain_rollers);
    }
  }
  return m;
}

template <class Model> struct snapshot {
  std::vector<double> u, th, v, fs, out;
  std::vector<std::uint8_t> flags;
};

template <class Model> snapshot<Model> take(Model& m) {
  using T = typename Model::scalar;
  snapshot<Model> s;
  for (int b = 0; b < m.num_blocks(); ++b) {
    for (int d = 0; d < Model::D; ++d) {
      s.u.push_back(m.displacement(b)(d));
      s.v.push_back(m.velocity(b)(d));
    }
    for (int r = 0; r < Model::R; ++r)
      s.th.push_back(m.rotation(b)(r));
  }
  const auto h = m.hot_view();
  const std::size_t points = static_cast<std::size_t>(m.num_contacts()) * Model::P;
  s.fs.assign(h.fs, h.fs + points * Model::NS); // float -> double is exact: == stays bitwise
  const T* f = h.out_f;
  s.out.assign(f, f + static_cast<std::size_t>(m.num_contacts()) * Model::D);
  s.flags.assign(h.flags, h.flags + points);
  return s;
}

// Runs a fresh model for n steps on `threads` threads with the kernel on instruction set `isa`.
template <class Space, class Damping, class Law = fdem::mohr_coulomb_law, class T = double>
snapshot<fdem::model<Space, T>> run(int threads, long n,
                                    fdem::simd_isa isa = fdem::simd_isa::best) {
  auto m = jointed_slope<Space, T>();
  const int saved = fdem::parallel::max_threads();
  fdem::parallel::set_threads(threads);
  fdem::dynamic_relaxation<Law, Damping> st;
  st.simd = isa;
  st.do_steps(m, m.stable_time_step(0.8), n);
  fdem::parallel::set_threads(saved);
  return take(m);
}

template <class Snapshot> void check_moved_and_slipped(const Snapshot& s, bool can_fail = true) {
  // Something happened: blocks moved and (where the law can fail) some lump points left the
  // elastic range.
  double umax = 0;
  for (double x : s.u)
    umax = std::max(umax, std::abs(x));
  CHECK(umax > 1e-6);
  std::size_t inelastic = 0;
  for (auto f : s.flags)
    inelastic += f != 0 ? 1 : 0;
  if (can_fail) CHECK(inelastic > 0);
}

// Both ways out of the kernel's fast path happened: some points are broken (under keep_cohesion
// only the tension cut-off breaks one, Eq. 4) and some slip at the end, so the special-point test
// of the scalar kernel and of the lanes, and the per-point law after them, all ran.
template <class Snapshot> void check_broken_and_slipping(const Snapshot& s) {
  std::size_t broken = 0, slipping = 0;
  for (auto f : s.flags) {
    broken += (f & fdem::point_broken) != 0 ? 1 : 0;
    slipping += (f & fdem::point_slipping) != 0 ? 1 : 0;
  }
  CHECK(broken > 0);
  CHECK(slipping > 0);
}

// Bitwise: == on doubles, element by element (a vector == compares every element with ==).
template <class Snapshot> void check_same(const Snapshot& a, const Snapshot& b) {
  CHECK(a.u == b.u);
  CHECK(a.th == b.th);
  CHECK(a.v == b.v);
  CHECK(a.fs == b.fs);
  CHECK(a.out == b.out);
  CHECK(a.flags == b.flags);
}

template <class Space, class Damping> void check_bitwise(long n) {
  const auto one = run<Space, Damping>(1, n);
  const auto two = run<Space, Damping>(2, n);
  const auto m = jointed_slope<Space>();
  INFO(Space::name << ", " << Damping::name << " damping: " << m.num_blocks() << " blocks, "
                   << m.num_contacts() << " contacts, " << n << " steps");
  REQUIRE(m.num_blocks() >= 300);
  check_moved_and_slipped(one);
  check_same(one, two);
}

// Every instruction set this CPU has against the scalar kernel, on 1 and 2 threads.
template <class Space, class Law, class T> void check_isas(long n) {
  const auto scalar = run<Space, fdem::local_damping, Law, T>(1, n, fdem::simd_isa::scalar);
  check_moved_and_slipped(scalar, Law::strength_type::can_fail);
  if constexpr (Law::strength_type::can_fail) check_broken_and_slipping(scalar);
  int compared = 0;
  for (auto isa : {fdem::simd_isa::avx2, fdem::simd_isa::avx512}) {
    if (!fdem::simd_isa_available(isa)) continue;
    INFO(Space::name << ", " << (sizeof(T) == 4 ? "float" : "double") << ", "
                     << fdem::to_string(isa));
    check_same(scalar, run<Space, fdem::local_damping, Law, T>(1, n, isa));
    check_same(scalar, run<Space, fdem::local_damping, Law, T>(2, n, isa));
    ++compared;
  }
  if (compared == 0) WARN("no SIMD instruction set on this CPU or build: scalar only");
}

} // namespace

#ifdef _OPENMP
TEST_CASE("1 and 2 threads: bitwise identical steps", "[determinism]") {
  // 300 steps: long enough for slip and tension breaks to spread from the face (a few hundred
  // steps of a stress wave across ~15 blocks), short enough for a loaded 2-core machine.
  SECTION("plane strain, local damping") {
    check_bitwise<fdem::plane_strain, fdem::local_damping>(300);
  }
  SECTION("3D, local damping") { check_bitwise<fdem::space_3d, fdem::local_damping>(300); }
  SECTION("plane strain, kinetic damping") {
    check_bitwise<fdem::plane_strain, fdem::kinetic_damping>(300);
  }
  SECTION("3D, kinetic damping") { check_bitwise<fdem::space_3d, fdem::kinetic_damping>(300); }
  // Its Rayleigh sums run over the free blocks in index order on one thread, every 10 steps.
  SECTION("plane strain, adaptive damping") {
    check_bitwise<fdem::plane_strain, fdem::adaptive_damping>(300);
  }
  SECTION("3D, adaptive damping") { check_bitwise<fdem::space_3d, fdem::adaptive_damping>(300); }
}

TEST_CASE("every instruction set: bitwise the scalar kernel's steps", "[determinism][simd]") {
  // The lanes run the scalar kernel's operations without FMA contraction, and hand every contact
  // with a broken, slipping or torn point to the scalar per-point law: == throughout. 300 steps
  // as above (slip and breaks spread, so both paths are exercised); float and double; the
  // brittle law and the dashpot slot take the fast path's other branches.
  using brittle = fdem::brittle_mohr_coulomb_law;
  using dashpot = fdem::contact_law<fdem::mohr_coulomb<>, fdem::contact_dashpot>;
  SECTION("plane strain, double") {
    check_isas<fdem::plane_strain, fdem::mohr_coulomb_law, double>(300);
  }
  SECTION("3D, double") { check_isas<fdem::space_3d, fdem::mohr_coulomb_law, double>(300); }
  SECTION("plane strain, float") {
    check_isas<fdem::plane_strain, fdem::mohr_coulomb_law, float>(300);
  }
  SECTION("3D, float") { check_isas<fdem::space_3d, fdem::mohr_coulomb_law, float>(300); }
  SECTION("3D, brittle") { check_isas<fdem::space_3d, brittle, double>(300); }
  SECTION("plane strain, dashpots") { check_isas<fdem::plane_strain, dashpot, double>(300); }
  SECTION("3D, elastic") { check_isas<fdem::space_3d, fdem::linear_elastic_law, double>(100); }
}

TEST_CASE("the default instruction set: scalar in plane strain, AVX2 in 3D; FDEM_SIMD overrides "
          "it, a bad value is refused by name",
          "[determinism][simd]") {
  // `automatic` picks what was measured fastest (lanes.hpp: the plane-strain slope runs faster
  // scalar, AVX-512 was slower than scalar on both CPUs measured); the results cannot depend on
  // it (the test above), so only the choice is checked here.
  ::unsetenv("FDEM_SIMD");
  auto chosen = [](auto space) {
    using Space = decltype(space);
    auto m = jointed_slope<Space, double>();
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
    CHECK(st.simd == fdem::simd_isa::automatic);
    st.do_steps(m, m.stable_time_step(0.8), 1);
    return st.simd_in_use();
  };
  CHECK(chosen(fdem::plane_strain{}) == fdem::simd_isa::scalar);
  const bool avx2 = FDEM_HAVE_LANES && fdem::simd_isa_available(fdem::simd_isa::avx2);
  CHECK(chosen(fdem::space_3d{}) == (avx2 ? fdem::simd_isa::avx2 : fdem::simd_isa::scalar));
  if (avx2) {
    ::setenv("FDEM_SIMD", "avx2", 1);
    CHECK(chosen(fdem::plane_strain{}) == fdem::simd_isa::avx2);
  }
  ::setenv("FDEM_SIMD", "scalar", 1);
  CHECK(chosen(fdem::space_3d{}) == fdem::simd_isa::scalar);
  ::setenv("FDEM_SIMD", "sse9", 1);
  CHECK_THROWS_WITH(chosen(fdem::space_3d{}),
                    Catch::Contains("FDEM_SIMD") && Catch::Contains("sse9") &&
                        Catch::Contains("scalar, avx2, avx512, best, automatic"));
  ::unsetenv("FDEM_SIMD");
}

TEST_CASE("1 and 2 threads: the same relax() result", "[determinism]") {
  auto run_relax = [](int threads) {
    auto m = jointed_slope<fdem::plane_strain>();
    const int saved = fdem::parallel::max_threads();
    fdem::parallel::set_threads(threads);
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
    fdem::relax_options opt;
    opt.max_steps = 2000;
    const auto r = fdem::relax(st, m, opt);
    fdem::parallel::set_threads(saved);
    return std::make_pair(r, take(m));
  };
  const auto [r1, s1] = run_relax(1);
  const auto [r2, s2] = run_relax(2);
  CHECK(r1.verdict == r2.verdict);
  CHECK(r1.steps == r2.steps);
  CHECK(r1.ratio == r2.ratio);
  CHECK(r1.kinetic_energy == r2.kinetic_energy);
  CHECK(r1.moving_blocks == r2.moving_blocks);
  CHECK(r1.slipping_points.size() == r2.slipping_points.size());
  CHECK(s1.u == s2.u);
  CHECK(s1.flags == s2.flags);
}

TEST_CASE("a thread budget raised between do_steps calls: bitwise the 1-thread steps",
          "[determinism]") {
  // What run_across does to the job still running when a thread runs out of jobs: the stepper
  // reads this thread's budget at each do_steps call. 150 steps on 1 thread, then 150 on 2 (and
  // adaptive damping, whose window straddles the switch) against 300 on 1 thread.
  auto grown = [](auto damping) {
    using D = decltype(damping);
    auto m = jointed_slope<fdem::plane_strain>();
    const int saved = fdem::parallel::max_threads();
    fdem::parallel::set_threads(1);
    std::atomic<int> budget{1};
    fdem::parallel::this_thread_budget() = &budget;
    fdem::dynamic_relaxation<fdem::mohr_coulomb_law, D> st;
    const double dt = m.stable_time_step(0.8);
    int team = 0;
    auto see_team = [&](const auto&, long) { team = fdem::parallel::team_size(); };
    st.do_steps(m, dt, 150, see_team);
    const int before = team;
    budget.store(2);
    st.do_steps(m, dt, 150, see_team);
    fdem::parallel::this_thread_budget() = nullptr;
    fdem::parallel::set_threads(saved);
    return std::make_tuple(before, team, take(m));
  };
  SECTION("local damping") {
    const auto [before, after, s] = grown(fdem::local_damping{});
    CHECK(before == 1);
    CHECK(after == 2); // the raised budget was used (the model has >= 256 active contacts)
    const auto one = run<fdem::plane_strain, fdem::local_damping>(1, 300);
    CHECK(s.u == one.u);
    CHECK(s.v == one.v);
    CHECK(s.th == one.th);
    CHECK(s.fs == one.fs);
    CHECK(s.flags == one.flags);
  }
  SECTION("adaptive damping") {
    const auto [before, after, s] = grown(fdem::adaptive_damping{});
    CHECK(before == 1);
    CHECK(after == 2);
    const auto one = run<fdem::plane_strain, fdem::adaptive_damping>(1, 300);
    CHECK(s.u == one.u);
    CHECK(s.v == one.v);
    CHECK(s.fs == one.fs);
  }
}
#endif

TEST_CASE("save() / restore() reruns a stage bitwise", "[determinism]") {
  // A stage rerun from its saved start retraces the first run exactly: the saved state is all
  // a step reads (kinematics, shear forces, flags, active and fixed sets).
  const serial_threads serial;
  auto m = jointed_slope<fdem::plane_strain>();
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  const double dt = m.stable_time_step(0.8);
  st.do_steps(m, dt, 200);
  const auto start = m.save();
  st.do_steps(m, dt, 300);
  const auto first = take(m);
  m.restore(start);
  st.do_steps(m, dt, 300);
  const auto second = take(m);
  CHECK(first.u == second.u);
  CHECK(first.th == second.th);
  CHECK(first.v == second.v);
  CHECK(first.fs == second.fs);
  CHECK(first.flags == second.flags);
}

#ifndef _OPENMP
TEST_CASE("1 and 2 threads: bitwise identical steps", "[determinism]") {
  WARN("built without OpenMP: every run is serial, nothing to compare");
  SUCCEED();
}
#endif
