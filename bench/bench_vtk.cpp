// The VTK writer's cost: one vtk_writer::write_stage (blocks .vtu, lump points and faces .vtp,
// three .pvd rewrites, every file fsynced) of the 2525-block Table 1 theta 65 deg slope (plane
// strain) and of a 3D slope of about 10k blocks, ASCII against appended binary. Counters: the
// bytes of each file. The models take a few hundred steps first so that no field is all zeros
// (an ASCII zero is one character).
#include "bench_common.hpp"

#include <fdem/io/vtk.hpp>
#include <fdem/scene/build.hpp>
#include <fdem/scene/presets.hpp>

#include <filesystem>
#include <string>

namespace {

template <class Space> void settle(fdem::model<Space>& m) {
  fdem::dynamic_relaxation<fdem::mohr_coulomb_law, fdem::local_damping> st;
  st.do_steps(m, m.stable_time_step(), 300);
}

const fdem::model<fdem::plane_strain>& table1_theta65() {
  static auto sm = [] {
    auto s = fdem::build_scene_model<fdem::plane_strain>(fdem::presets::table1(65));
    settle(s.model);
    return s;
  }();
  return sm.model;
}

/// The Fig. 2 slope (alpha 45, theta 65 deg, 2 m blocks kept whole) 26 m along x: 13 slices.
const fdem::model<fdem::space_3d>& slope_3d_10k() {
  static auto sm = [] {
    fdem::slope_scene s;
    s.geometry.length_x = 26.0;
    auto m = fdem::make_slope_model<fdem::space_3d>(s);
    settle(m.model);
    return m;
  }();
  return sm.model;
}

template <class Space>
void write_stage(benchmark::State& state, const fdem::model<Space>& m, bool binary) {
  fdem::io::vtk_options o;
  o.encoding = binary ? fdem::io::vtk_encoding::binary : fdem::io::vtk_encoding::ascii;
  const auto dir = std::filesystem::temp_directory_path() / "fdem_bench_vtk";
  std::filesystem::remove_all(dir);
  fdem::io::vtk_writer w(dir.string(), "b", o);
  fdem::io::vtk_stage_files f;
  for (auto _ : state)
    f = w.write_stage(m, 0.0, "bench");
  state.counters["blocks"] = m.num_blocks();
  state.counters["contacts"] = m.num_active_contacts();
  state.counters["vtu_bytes"] = static_cast<double>(std::filesystem::file_size(f.blocks));
  state.counters["points_bytes"] = static_cast<double>(std::filesystem::file_size(f.points));
  state.counters["faces_bytes"] = static_cast<double>(std::filesystem::file_size(f.faces));
  std::filesystem::remove_all(dir);
}

/// The three files' text alone (no file system): the writer's CPU share of write_stage.
template <class Space>
void build_text(benchmark::State& state, const fdem::model<Space>& m, bool binary) {
  fdem::io::vtk_options o;
  o.encoding = binary ? fdem::io::vtk_encoding::binary : fdem::io::vtk_encoding::ascii;
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = fdem::io::blocks_vtu(m, o).size() + fdem::io::points_vtp(m, o).size() +
            fdem::io::faces_vtp(m, o).size();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

void table1_ascii(benchmark::State& s) { write_stage(s, table1_theta65(), false); }
void table1_binary(benchmark::State& s) { write_stage(s, table1_theta65(), true); }
void slope3d_ascii(benchmark::State& s) { write_stage(s, slope_3d_10k(), false); }
void slope3d_binary(benchmark::State& s) { write_stage(s, slope_3d_10k(), true); }

void table1_text_ascii(benchmark::State& s) { build_text(s, table1_theta65(), false); }
void table1_text_binary(benchmark::State& s) { build_text(s, table1_theta65(), true); }
void slope3d_text_ascii(benchmark::State& s) { build_text(s, slope_3d_10k(), false); }
void slope3d_text_binary(benchmark::State& s) { build_text(s, slope_3d_10k(), true); }

} // namespace

BENCHMARK(table1_ascii)
    ->Name("vtk/table1_theta65/plane_strain/ascii")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(table1_binary)
    ->Name("vtk/table1_theta65/plane_strain/binary")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(slope3d_ascii)->Name("vtk/slope_10k/3d/ascii")->Unit(benchmark::kMillisecond);
BENCHMARK(slope3d_binary)->Name("vtk/slope_10k/3d/binary")->Unit(benchmark::kMillisecond);
BENCHMARK(table1_text_ascii)
    ->Name("vtk_text/table1_theta65/plane_strain/ascii")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(table1_text_binary)
    ->Name("vtk_text/table1_theta65/plane_strain/binary")
    ->Unit(benchmark::kMillisecond);
BENCHMARK(slope3d_text_ascii)->Name("vtk_text/slope_10k/3d/ascii")->Unit(benchmark::kMillisecond);
BENCHMARK(slope3d_text_binary)->Name("vtk_text/slope_10k/3d/binary")->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
