// What each effect costs: the whole step with each contact-law slot, damping policy and degree of
// freedom switched on and off, plane strain against 3D on the same cross-section, and the Sect.
// 4.1 slope dry and with each load effect (water, earthquake, surcharge) and the law's point
// context. Each run starts from the same state (saved after the model was built), 2 threads
// unless named.
#include "bench_common.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

namespace {

using namespace fdem_bench;

using mc_keep = fdem::mohr_coulomb_law;
using mc_drop = fdem::brittle_mohr_coulomb_law;
using elastic = fdem::linear_elastic_law;
using mc_dashpot =
    fdem::contact_law<fdem::mohr_coulomb<fdem::keep_cohesion>, fdem::contact_dashpot>;

/// Stock Mohr-Coulomb whose `lanes` trait says no: the kernel skips its fast path (every point
/// intact and inside its yield surface) and calls the law at each lump point, as it does for any
/// user-written slot. Same physics as mc_keep: the difference is the fast path.
struct mc_generic_strength : fdem::mohr_coulomb<fdem::keep_cohesion> {
  static constexpr bool lanes = false;
};
using mc_generic = fdem::contact_law<mc_generic_strength>;

/// A user-written strength slot: Eq. 5 (friction and cohesion) without the tension cut-off and
/// bond breakage of Eq. 4. Against mc_generic (same per-point path) it prices the cut-off.
struct coulomb_no_cutoff {
  static constexpr bool can_fail = true;
  template <int NS, class T>
  static void apply(const fdem::material_coeffs<T>& m, T area, T, T& fn, T* fs,
                    std::uint8_t& flags) {
    T fmax = fn * m.tan_phi + m.cohesion * area;
    if (fmax < T(0)) fmax = T(0);
    T mag2 = T(0);
    for (int s = 0; s < NS; ++s)
      mag2 += fs[s] * fs[s];
    if (mag2 > fmax * fmax) {
      const T scale = fmax / std::sqrt(mag2);
      for (int s = 0; s < NS; ++s)
        fs[s] *= scale;
      flags = static_cast<std::uint8_t>(flags | fdem::point_slipping);
    } else {
      flags = static_cast<std::uint8_t>(flags & ~fdem::point_slipping);
    }
  }
};
using coulomb_custom = fdem::contact_law<coulomb_no_cutoff>;

/// Stock Mohr-Coulomb that asks for the lump point's context (position, pore pressure) and
/// ignores it: against mc_generic it prices building the context.
struct mc_context_strength : fdem::mohr_coulomb<fdem::keep_cohesion> {
  static constexpr bool needs_context = true;
  template <int NS, class T, int D>
  static void apply(const fdem::material_coeffs<T>& m, T area, T dun, T& fn, T* fs,
                    std::uint8_t& flags, const fdem::lump_point_context<T, D>&) {
    fdem::mohr_coulomb<fdem::keep_cohesion>::apply<NS>(m, area, dun, fn, fs, flags);
  }
};
using mc_context = fdem::contact_law<mc_context_strength>;

struct scene {
  int nx, ny, nz;
  bool lock_rotation;
};

template <class Space, class Law, class Damping>
void effect(benchmark::State& state, scene s, Damping damping) {
  auto& m = lattice<Space, double>(s.nx, s.ny, s.nz, s.lock_rotation);
  m.restore(lattice_start<Space, double>()); // every variant starts from the same state
  fdem::dynamic_relaxation<Law, Damping> st(Law{}, damping);
  run_steps(state, m, st, static_cast<int>(state.range(0)));
}

/// The whole step on the plane-strain slope of Sect. 4.1 (Fig. 2, alpha 45, theta 65, the
/// default scene) at joint spacing `spacing`: ~740 blocks at 2 m, ~3k at 1 m; us_per_step
/// is the figure docs/PERFORMANCE.md quotes for a ~1k-block plane-strain slope.
void slope_step(benchmark::State& state, double spacing) {
  fdem::slope_scene scene;
  scene.spacing = {spacing, spacing, spacing};
  auto sm = fdem::make_slope_model<fdem::plane_strain>(scene);
  fdem::dynamic_relaxation<mc_keep, fdem::local_damping> st;
  run_steps(state, sm.model, st, static_cast<int>(state.range(0)));
}

/// The plane-strain 40 x 40 lattice with `state.range(1)` vertical grouted bolts from its top,
/// each through 38 of its horizontal joints: the links' cost per step, read against bolts:0
/// (us_per_step difference over the `links` counter).
void bolted_section(benchmark::State& state) {
  auto m = lattice<fdem::plane_strain, double>(1, 40, 40); // a copy: the cache keeps its own
  m.restore(lattice_start<fdem::plane_strain, double>());
  const int bolts = static_cast<int>(state.range(1));
  for (int k = 0; k < bolts; ++k) {
    fdem::reinforcement_element<fdem::plane_strain> e;
    e.name = "bolt " + std::to_string(k);
    e.head = Eigen::Vector2d(0.5 + 40.0 * k / bolts, 40.0);
    e.direction = Eigen::Vector2d(0, -1);
    e.length = e.bonded_length = 38.5;
    e.axial_stiffness = 1e8;
    e.shear_stiffness = 5e7;
    e.axial_capacity = e.shear_capacity = 2e5;
    m.add_reinforcement(e);
  }
  m.install_reinforcement(0);
  fdem::dynamic_relaxation<mc_keep, fdem::local_damping> st;
  run_steps(state, m, st, static_cast<int>(state.range(0)));
  state.counters["links"] = m.num_links();
}

/// The load effects and the point context on the slope of slope_step.
enum class slope_effect { dry, water, seismic, surcharge, all, context_law, context_generic };

/// The slope at `spacing` with `e`'s loads set (once: they are constant through a stage, so
/// the step pays only their add per block): the water table at half the slope's height, kh 0.1
/// and kv 0.05, a 20 kPa surcharge on the plateau's first 10 m.
void slope_effect_step(benchmark::State& state, double spacing, slope_effect e) {
  fdem::slope_scene scene;
  scene.spacing = {spacing, spacing, spacing};
  auto sm = fdem::make_slope_model<fdem::plane_strain>(scene);
  auto& m = sm.model;
  double z_lo = HUGE_VAL, z_hi = -HUGE_VAL, y_crest = HUGE_VAL;
  for (int b = 0; b < m.num_blocks(); ++b)
    for (const auto& v : m.shape(b).outline) {
      z_lo = std::min(z_lo, v.y());
      z_hi = std::max(z_hi, v.y());
    }
  for (int b = 0; b < m.num_blocks();
       ++b) // the crest: the plateau's first point (the face is at -y)
    for (const auto& v : m.shape(b).outline)
      if (v.y() >= z_hi - 1e-9) y_crest = std::min(y_crest, v.x());
  const auto water = fdem::joint_water::with(fdem::water_table::level(0.5 * (z_lo + z_hi)));
  fdem::pseudo_static quake;
  quake.kh = 0.1;
  quake.kv = 0.05;
  fdem::surcharge load;
  load.pressures.push_back({y_crest, y_crest + 10.0, 20e3});
  switch (e) {
  case slope_effect::water:
    fdem::apply_effects(m, 1, water);
    break;
  case slope_effect::seismic:
    fdem::apply_effects(m, 1, quake);
    break;
  case slope_effect::surcharge:
    fdem::apply_effects(m, 1, load);
    break;
  case slope_effect::all:
  case slope_effect::context_law:
  case slope_effect::context_generic:
    fdem::apply_effects(m, 1, water, quake, load);
    break;
  case slope_effect::dry:
    break;
  }
  if (e == slope_effect::context_law) {
    fdem::dynamic_relaxation<mc_context, fdem::local_damping> st;
    run_steps(state, m, st, static_cast<int>(state.range(0)));
  } else if (e == slope_effect::context_generic) {
    fdem::dynamic_relaxation<mc_generic, fdem::local_damping> st;
    run_steps(state, m, st, static_cast<int>(state.range(0)));
  } else {
    fdem::dynamic_relaxation<mc_keep, fdem::local_damping> st;
    run_steps(state, m, st, static_cast<int>(state.range(0)));
  }
}

fdem::viscous_damping viscous() {
  fdem::viscous_damping v;
  v.mass_coefficient = 50.0; // [1/s]: any positive value costs the same
  return v;
}

template <class Space, class Law, class Damping>
void add(const std::string& name, scene s, Damping d, std::initializer_list<int> threads = {2}) {
  auto* b =
      benchmark::RegisterBenchmark(("effects/" + name).c_str(), &effect<Space, Law, Damping>, s, d);
  b->ArgName("threads")->UseRealTime()->Unit(benchmark::kMicrosecond);
  for (int t : threads)
    b->Arg(t);
}

} // namespace

int main(int argc, char** argv) {
  using fdem::space_3d;
  const scene cube{40, 40, 40, false}, cube_locked{40, 40, 40, true};
  const fdem::local_damping local{};
  // Contact-law slots (local damping).
  add<space_3d, elastic>("3d_64k/law:elastic", cube, local);
  add<space_3d, mc_keep>("3d_64k/law:mohr_coulomb_keep", cube, local);
  add<space_3d, mc_drop>("3d_64k/law:mohr_coulomb_drop", cube, local);
  add<space_3d, mc_dashpot>("3d_64k/law:mohr_coulomb_keep+dashpot", cube, local);
  // The per-point (generic) path: stock Mohr-Coulomb renamed, and without the tension cut-off.
  add<space_3d, mc_generic>("3d_64k/law:mohr_coulomb_keep_generic_path", cube, local);
  add<space_3d, coulomb_custom>("3d_64k/law:coulomb_no_tension_cutoff_generic_path", cube, local);
  // Damping policies (Mohr-Coulomb, cohesion kept).
  add<space_3d, mc_keep>("3d_64k/damping:none", cube, fdem::no_damping{});
  add<space_3d, mc_keep>("3d_64k/damping:viscous", cube, viscous());
  add<space_3d, mc_keep>("3d_64k/damping:local", cube, local);
  add<space_3d, mc_keep>("3d_64k/damping:kinetic", cube, fdem::kinetic_damping{});
  // Rotations constrained on every free block (dof_rx | dof_ry | dof_rz).
  add<space_3d, mc_keep>("3d_64k/rotation:fixed", cube_locked, local);
  // Plane strain against 3D on the same 40 x 40 cross-section: one slice and 40 slices.
  add<fdem::plane_strain, mc_keep>("section_40x40/2d", scene{1, 40, 40, false}, local, {1, 2});
  add<space_3d, mc_keep>("section_40x40/3d_1_slice", scene{1, 40, 40, false}, local, {1, 2});
  add<space_3d, mc_keep>("section_40x40/3d_40_slices", cube, local, {1, 2});
  // Reinforcement links on the 2D section: none, 10 and 40 bolts of 38 links each.
  benchmark::RegisterBenchmark("effects/section_40x40/2d_bolted", &bolted_section)
      ->ArgNames({"threads", "bolts"})
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond)
      ->ArgsProduct({{1, 2}, {0, 10, 40}});
  // The paper's plane-strain slope (what table1, fig03 and the sweeps step).
  for (double h : {2.0, 1.0}) {
    const std::string name = "effects/slope_sect41/plane_strain/spacing_" +
                             std::to_string(static_cast<int>(h * 10)) + "dm";
    benchmark::RegisterBenchmark(name.c_str(), &slope_step, h)
        ->ArgName("threads")
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond)
        ->Arg(1)
        ->Arg(2);
  }
  // The load effects on the 1 m slope (2,949 blocks), 2 threads: dry (the same as
  // slope_sect41/.../spacing_10dm) against each effect, and the law's point context.
  const std::pair<const char*, slope_effect> effects[] = {
      {"dry", slope_effect::dry},
      {"water", slope_effect::water},
      {"seismic", slope_effect::seismic},
      {"surcharge", slope_effect::surcharge},
      {"water+seismic+surcharge", slope_effect::all},
      {"all+law:context", slope_effect::context_law},
      {"all+law:generic_path", slope_effect::context_generic}};
  for (const auto& [label, e] : effects)
    benchmark::RegisterBenchmark(
        (std::string("effects/slope_sect41/loads/spacing_10dm/") + label).c_str(),
        &slope_effect_step, 1.0, e)
        ->ArgName("threads")
        ->UseRealTime()
        ->Unit(benchmark::kMicrosecond)
        ->Arg(2);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
