// What each effect costs: the whole step with each contact-law slot, damping policy and degree of
// freedom switched on and off, and plane strain against 3D on the same cross-section. Each run
// starts from the same state (saved after the model was built), 2 threads unless named.
#include "bench_common.hpp"

#include <string>

namespace {

using namespace fdem_bench;

using mc_keep = fdem::mohr_coulomb_law;
using mc_drop = fdem::brittle_mohr_coulomb_law;
using elastic = fdem::linear_elastic_law;
using mc_dashpot =
    fdem::contact_law<fdem::mohr_coulomb<fdem::keep_cohesion>, fdem::contact_dashpot>;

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
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
