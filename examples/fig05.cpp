// Fig. 5: the two excavation procedures, drawn from the library's own stage lists on the Sect. 4.1
// model (Fig. 2 slope, alpha 45, theta 65 deg): (a) vertical columns, the face advancing into the
// slope with the floor at the toe level; (b) horizontal layers, the face at its final position
// and the floor lowered from the top. Each stage's removed blocks are shaded in order.
#include "common/slope_support.hpp"

#include <iostream>
#include <map>
#include <sstream>

using namespace fdem;

int main(int argc, char** argv) try {
  const example::stopwatch clock;
  const auto opt = example::parse(argc, argv, "fig05");
  const double step = 5.0, final_depth = 35.0; // seven stages each: readable shading
  example::dem_settings d;
  const auto s = example::sect41_scene(d);
  const std::string dir = opt.out;
  example::csv out("procedure,stage,depth_m,blocks_removed");
  example::text_table t{{"procedure", "stages", "depths [m]", "blocks removed"}, {}};

  for (const auto& proc :
       {excavation_procedure::vertical(), excavation_procedure::horizontal(final_depth)}) {
    relax_options unused;
    auto sm = example::build(s, d, unused);
    const auto plan = proc.plan(s.geometry, step, final_depth);
    std::map<int, int> stage_of; // block -> stage that removed it (1-based)
    std::ostringstream depths;
    int total = 0;
    for (std::size_t k = 0; k < plan.size(); ++k) {
      std::vector<char> before(static_cast<std::size_t>(sm.model.num_blocks()));
      for (int b = 0; b < sm.model.num_blocks(); ++b)
        before[static_cast<std::size_t>(b)] = sm.model.is_active(b);
      const int removed = excavate(sm, plan[k].region);
      for (int b = 0; b < sm.model.num_blocks(); ++b)
        if (before[static_cast<std::size_t>(b)] && !sm.model.is_active(b))
          stage_of[b] = static_cast<int>(k) + 1;
      out.row(proc.name(), k + 1, plan[k].depth, removed);
      depths << (k ? ", " : "") << example::fixed(plan[k].depth, 0);
      total += removed;
    }
    t.add({proc.name(), std::to_string(plan.size()), depths.str(), std::to_string(total)});

    const std::string base = dir + "/fig05_" + proc.name();
    fdem::io::write_file_atomic(base + "_blocks.dat",
                                example::outlines(sm.model, [](int) { return 0.0; }));
    fdem::io::write_file_atomic(base + "_removed.dat", example::outlines(sm.model, [&](int b) {
                                  const auto it = stage_of.find(b);
                                  return it == stage_of.end() ? NAN : double(it->second);
                                }));
    std::ostringstream gp;
    gp << example::section_preamble(base + ".png",
                                    std::string("Fig. 5") +
                                        (proc.kind == excavation_procedure::vertical_column
                                             ? "a: vertical column excavation"
                                             : "b: horizontal layer excavation") +
                                        " (stages every " + example::fixed(step, 0) + " m to " +
                                        example::fixed(final_depth, 0) + " m; colour = stage)",
                                    s.geometry)
       << "set palette defined (1 '#fde725', 4 '#21918c', 7 '#440154')\n"
       << "set cbrange [0.5:" << plan.size() + 0.5 << "]\nset cbtics 1\nset cblabel 'stage'\n"
       << "plot '" << base
       << "_removed.dat' using 1:2:3 with filledcurves closed fc palette z fs solid 0.9 "
          "notitle, '"
       << base << "_blocks.dat' using 1:2 with lines lw 0.5 lc rgb 'gray30' title 'blocks'\n";
    example::gnuplot(base + ".gp", gp.str());
  }
  out.write(dir + "/fig05.csv");

  std::cout << "Fig. 5 (the library's stage lists on the Sect. 4.1 model, " << step
            << " m stages to " << final_depth
            << " m; a block goes with the stage whose region first holds its centroid)\n";
  t.print();
  std::cout << "CSV " << dir << "/fig05.csv, plots " << dir << "/fig05_vertical_column.png, " << dir
            << "/fig05_horizontal_layer.png\n"
            << "wall time: " << clock.seconds() << " s\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "fig05: " << e.what() << "\n";
  return 2;
}
