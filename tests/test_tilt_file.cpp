// Tilt files (fdem/io/tilt_file.hpp): the five scenes under examples/scenes/ are Table 2's
// presets block for block, overrides reach the slope and the schedule, and bad input is refused
// with the key, its line and what is allowed.
#include <fdem/io/tilt_file.hpp>

#include <catch2/catch.hpp>

#include <string>

namespace {

bool same_blocks(const fdem::tilt_slope& a, const fdem::tilt_slope& b) {
  const auto x = fdem::build_tilt_blocks(a), y = fdem::build_tilt_blocks(b);
  if (x.shapes.size() != y.shapes.size() || x.part != y.part) return false;
  for (std::size_t k = 0; k < x.shapes.size(); ++k)
    if (x.shapes[k].outline != y.shapes[k].outline) return false;
  return true;
}

std::string refusal(const std::string& text) {
  try {
    fdem::io::parse_tilt_string(text, "t.toml");
  } catch (const fdem::io::scene_file_error& e) {
    return e.what();
  }
  return "(accepted)";
}

} // namespace

TEST_CASE("the scene files of the five cases are Table 2's presets", "[tilt][scene_file]") {
  for (int c = 1; c <= 5; ++c) {
    const std::string path =
        std::string(FDEM_SOURCE_DIR) + "/examples/scenes/tilt_case" + std::to_string(c) + ".toml";
    const auto d = fdem::io::parse_tilt_file(path);
    INFO(path);
    CHECK(d.name == "tilt_case" + std::to_string(c));
    CHECK(same_blocks(d.slope, fdem::paper_tilt_case(c)));
    CHECK(d.slope.interface.friction_angle == Approx(fdem::deg(26)));
    CHECK(d.slope.interface.cohesion == 2.14);
    CHECK(d.options.resolution == Approx(fdem::deg(0.1)));
    CHECK(d.fresh_check);
  }
}

TEST_CASE("tilt file overrides reach the slope and the schedule", "[tilt][scene_file]") {
  const auto d = fdem::io::parse_tilt_string("name = \"x\"\n[tilt]\ncase = 5\nheight_m = 0.4\n"
                                             "normal_stiffness_gpa_per_m = 10\nresolution_deg = "
                                             "0.2\nfresh_check = false\n[tilt.back]\nlength_m = "
                                             "0.15\n");
  CHECK(d.slope.height == 0.4);
  CHECK(d.slope.interface.normal_stiffness == 10e9);
  CHECK(d.slope.back->length == 0.15);
  CHECK(d.slope.back->block_length == 0.05);
  CHECK(d.options.resolution == Approx(fdem::deg(0.2)));
  CHECK(!d.fresh_check);
  // A slope described part by part, without a case.
  const auto p = fdem::io::parse_tilt_string("[tilt]\nheight_m = 0.3\n[tilt.front]\n"
                                             "block_length_m = 0.1\nlength_m = 0.1\n");
  CHECK(fdem::build_tilt_blocks(p.slope).shapes.size() == 4); // table + a column of three
}

TEST_CASE("tilt files refuse bad input with the key and its line", "[tilt][scene_file]") {
  CHECK_THAT(refusal("[tilt]\ncase = 6\n"),
             Catch::Contains("t.toml:2:8: tilt.case = 6 is invalid: must be an integer in [0, 5]"));
  CHECK_THAT(refusal("[tilt]\ncase = 2\nheigth_m = 0.4\n"),
             Catch::Contains("t.toml:3:1: unknown key 'heigth_m' in [tilt] (did you mean "
                             "'height_m'?)"));
  CHECK_THAT(refusal("[tilt]\ncase = 2\nheight_m = 0.45\n"),
             Catch::Contains("[tilt]: fdem: tilt_slope.height [m] (in layers of"));
  CHECK_THAT(refusal("[tilt]\n[tilt.front]\njoints = \"x\"\n"),
             Catch::Contains("tilt.front.joints = \"x\" is invalid: must be one of"));
  CHECK_THAT(refusal("[tilt]\nfriction_deg = 26\n"),
             Catch::Contains("give case = 1..5 (Table 2) or a [tilt.front] table"));
  CHECK_THAT(refusal("name = \"x\"\n"), Catch::Contains("no [tilt] table"));
  CHECK_THAT(refusal("[tilt]\ncase = 1\nresolution_deg = 2\n"),
             Catch::Contains("tilt_options.resolution"));
  CHECK_THAT(refusal("[tilt]\ncase = 1\nfriction_deg = 90\n"),
             Catch::Contains("tilt.friction_deg = 90 is invalid"));
  CHECK_THAT(refusal("[tilt\n"), Catch::Contains("TOML syntax error"));
}
