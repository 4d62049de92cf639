// The VTK writer's own contract (VTK's readers check the files themselves: tests/vtk/): bad
// options and names are refused naming them, the encoding follows the size, the appended section
// is laid out as its header says, and the collections replace a revisited depth, stay sorted and
// leave no temporary file behind.
#include "core_scenes.hpp"

#include <fdem/effects/water_table.hpp>
#include <fdem/io/vtk.hpp>

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace core_scenes;
namespace io = fdem::io;
namespace fs = std::filesystem;

namespace {

fdem::model<fdem::plane_strain> two_blocks() {
  fdem::model<fdem::plane_strain> m({rect(-2, -1, 2, 0), rect(-0.5, 0, 0.5, 1)}, {joint(0.5, 0, 0)},
                                    density);
  m.fix(0);
  return m;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fdem_test_vtk_" + name);
  fs::remove_all(dir);
  return dir;
}

} // namespace

TEST_CASE("vtk options and names are checked, naming the value") {
  io::vtk_options bad;
  bad.binary_above_blocks = -1;
  CHECK_THROWS_WITH(bad.validate(), Catch::Contains("vtk_options.binary_above_blocks = -1"));
  const auto dir = fresh_dir("names").string();
  CHECK_THROWS_AS(io::vtk_writer(dir, "a/b"), fdem::invalid_parameter);
  CHECK_THROWS_WITH(io::vtk_writer(dir, ""), Catch::Contains("vtk basename"));
  CHECK_THROWS_WITH(io::vtk_writer("", "x"), Catch::Contains("vtk directory"));
  io::vtk_writer w(dir, "run");
  const auto m = two_blocks();
  CHECK_THROWS_WITH(w.write_stage(m, NAN, "x"), Catch::Contains("vtk stage depth [m] = nan"));
  CHECK(w.stages() == 0);
  CHECK(!fs::exists(w.pvd_path("blocks"))); // a refused stage writes nothing
  fs::remove_all(dir);
}

TEST_CASE("vtk encoding: ASCII up to the threshold, appended binary above it, or forced") {
  io::vtk_options o;
  CHECK(!o.binary_for(2000));
  CHECK(o.binary_for(2001));
  o.binary_above_blocks = 1;
  CHECK(o.binary_for(2));
  o.encoding = io::vtk_encoding::ascii;
  CHECK(!o.binary_for(1000000));
  o.encoding = io::vtk_encoding::binary;
  CHECK(o.binary_for(1));
}

TEST_CASE("vtk appended data: a UInt64 byte count before each array, byte order declared") {
  const auto m = two_blocks();
  io::vtk_options o;
  o.encoding = io::vtk_encoding::binary;
  const std::string text = io::blocks_vtu(m, o);
  const std::string order = io::detail::host_is_little_endian() ? "LittleEndian" : "BigEndian";
  CHECK(text.find("byte_order=\"" + order + "\" header_type=\"UInt64\"") != std::string::npos);
  // The first appended array is the vertex displacement: 8 vertices x 3 doubles.
  CHECK(text.find("Name=\"displacement_m\" NumberOfComponents=\"3\" format=\"appended\" "
                  "offset=\"0\"") != std::string::npos);
  const auto start = text.find("<AppendedData encoding=\"raw\">\n   _");
  REQUIRE(start != std::string::npos);
  std::uint64_t bytes = 0;
  std::memcpy(&bytes, text.data() + text.find('_', start) + 1, sizeof bytes);
  CHECK(bytes == 8 * 3 * sizeof(double));
  CHECK(text.find("format=\"ascii\"") != std::string::npos); // field data stays inline
  CHECK(io::blocks_vtu(m).find("format=\"appended\"") == std::string::npos);
}

TEST_CASE("vtk removed blocks are omitted or flagged") {
  auto m = two_blocks();
  m.remove(1);
  CHECK(io::blocks_vtu(m).find("NumberOfCells=\"1\"") != std::string::npos);
  io::vtk_options flag;
  flag.removed = io::vtk_removed::flag;
  CHECK(io::blocks_vtu(m, flag).find("NumberOfCells=\"2\"") != std::string::npos);
  CHECK(io::detail::block_state(m, 1) == io::block_removed);
  CHECK(io::detail::block_state(m, 0) == io::block_fixed);
  // No active contact is left: an empty but valid point file.
  CHECK(io::points_vtp(m).find("NumberOfPoints=\"0\"") != std::string::npos);
}

TEST_CASE("vtk_writer collections: sorted by depth, a revisited depth replaced, nothing partial") {
  const auto dir = fresh_dir("stages");
  auto m = two_blocks();
  io::vtk_writer w(dir.string(), "s");
  w.write_stage(m, 4.0, "b");
  w.write_stage(m, 0.0, "a");
  const auto last = w.write_stage(m, 4.0, "b -- again");
  CHECK(w.stages() == 3);
  CHECK(fs::exists(last.blocks));
  CHECK(fs::path(last.blocks).filename() == "s_blocks_0002.vtu");
  const std::string pvd = slurp(w.pvd_path("blocks"));
  const auto a = pvd.find("file=\"s_blocks_0001.vtu\""), b = pvd.find("file=\"s_blocks_0002.vtu\"");
  CHECK(a != std::string::npos);
  CHECK(b != std::string::npos);
  CHECK(a < b);                                                        // depth 0 before depth 4
  CHECK(pvd.find("s_blocks_0000.vtu") == std::string::npos);           // replaced by stage 2
  CHECK(pvd.find("<!-- stage 2: b - again -->") != std::string::npos); // no "--" in a comment
  CHECK(fs::exists(dir / "s_blocks_0000.vtu"));                        // its file stays on disk
  for (const auto& kind : {"points", "faces"})
    CHECK(slurp(w.pvd_path(kind)).find("timestep=\"4\"") != std::string::npos);
  for (const auto& f : fs::directory_iterator(dir))
    CHECK(f.path().filename().string().find(".tmp.") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("vtk_writer reports an unwritable directory, naming the path") {
  const auto dir = fresh_dir("unwritable");
  fs::create_directories(dir);
  std::ofstream(dir / "file") << "x";
  CHECK_THROWS_AS(io::vtk_writer((dir / "file" / "sub").string(), "x"), io::io_error);
  CHECK_THROWS_WITH(io::write_blocks_vtu(two_blocks(), (dir / "file" / "b.vtu").string()),
                    Catch::Contains((dir / "file" / "b.vtu").string()));
  fs::remove_all(dir);
}

TEST_CASE("the water surface file: the polyline through its breaks, extruded in 3D") {
  const auto w = fdem::water_table::section({{0.0, 2.0}, {5.0, 6.0}, {10.0, 6.0}});
  const std::string line = io::water_surface_vtp(w, 0.0, 10.0, 20.0, false, 4);
  // Samples at 0, 2.5, 5, 7.5, 10 (the break at 5 among them): five points on one line.
  CHECK(line.find("NumberOfPoints=\"5\"") != std::string::npos);
  CHECK(line.find("NumberOfLines=\"1\"") != std::string::npos);
  CHECK(line.find("Name=\"water_level_m\"") != std::string::npos);
  CHECK(line.find("2 4 6 6 6") != std::string::npos); // z_w at the samples, linear between breaks
  const std::string strip = io::water_surface_vtp(w, 0.0, 10.0, 20.0, true, 4);
  CHECK(strip.find("NumberOfPoints=\"10\"") != std::string::npos); // x = 0 and x = 20
  CHECK(strip.find("NumberOfPolys=\"4\"") != std::string::npos);
}
