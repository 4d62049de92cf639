// ParaView output of the Sect. 4.1 slope (alpha 45, theta 65 deg, set 1 joints c 0.13 MPa,
// phi 30 deg, sigma_t 0.6 MPa; sets 2 and 3 intact rock): vertical columns every `--step` m to
// `--to` m, past the first failed stage, each stage written by fdem::io::vtk_writer into
// OUT/vtk. Open OUT/vtk/sect41_blocks.pvd in ParaView (docs/PARAVIEW.md).
#include "common/slope_support.hpp"

#include <fdem/io/vtk.hpp>

#include <iostream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  std::string step_text, to_text, encoding = "auto", space = "plane_strain";
  const auto opt = example::parse_with(
      argc, argv, "vtk_slope",
      {{"--step", "m, stage depth step (default 4; 8 with --quick)", &step_text,
        example::positive("m")},
       {"--to", "m, deepest stage (default 40: past the first failure, near 35 m)", &to_text,
        example::positive("m")},
       {"--encoding", "auto (binary above 2000 blocks), ascii or binary", &encoding,
        example::one_of({"auto", "ascii", "binary"})},
       {"--space", "plane_strain (default) or 3d (the same section, 50 m along x)", &space,
        example::one_of({"plane_strain", "3d"})}});
  example::apply_threads(opt);
  const double step =
      step_text.empty() ? (opt.quick ? 8.0 : 4.0) : example::number("--step", step_text);
  const double to = to_text.empty() ? 40.0 : example::number("--to", to_text);
  io::vtk_options vo;
  if (encoding == "ascii")
    vo.encoding = io::vtk_encoding::ascii;
  else if (encoding == "binary")
    vo.encoding = io::vtk_encoding::binary;
  else if (encoding != "auto")
    throw std::invalid_argument("--encoding = '" + encoding + "': use auto, ascii or binary");
  if (space != "plane_strain" && space != "3d")
    throw std::invalid_argument("--space = '" + space + "': use plane_strain or 3d");

  const example::dem_settings d;
  const auto s = example::sect41_scene(d);
  const auto plan = excavation_procedure::vertical().plan(s.geometry, step, to);
  io::vtk_writer vtk(opt.out + "/vtk", "sect41", vo);
  auto run = [&](auto space_tag) {
    using Space = decltype(space_tag);
    relax_options relax;
    auto sm = example::build<Space>(s, d, relax);
    std::cout << "vtk_slope: " << Space::name << ", " << sm.model.num_blocks() << " blocks, "
              << sm.model.num_contacts() << " contacts\n";
    example::run_stages(sm, plan, relax, -1, [&](const stage_record& r, const auto& m) {
      const std::string label = "D " + example::fixed(r.depth) +
                                " m: " + to_string(r.relax.verdict) + " (" + r.relax.reason + ")";
      const auto files = vtk.write_stage(m, r.depth, label);
      std::cout << label << ", " << r.relax.steps << " steps -> " << files.blocks << "\n";
    });
  };
  if (space == "3d")
    run(space_3d{});
  else
    run(plane_strain{});
  std::cout << "open " << vtk.pvd_path("blocks") << " (and _points.pvd, _faces.pvd) in ParaView; "
            << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "vtk_slope: " << e.what() << "\n";
  return 2;
}
