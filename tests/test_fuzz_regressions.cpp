// Regression tests of the defects that fuzzing found (libFuzzer on the scene-file reader,
// scripts/fuzz_scene.sh; the random-scene fuzz of tests/test_fuzz_geometry.cpp), one test case
// each, named after the defect.
#include "fdem/io/scene_file.hpp"
#include "fdem/scene/build.hpp"
#include "fdem/scene/presets.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

using Catch::Matchers::Contains;

namespace {
std::string message_of(const std::string& text) {
  try {
    fdem::io::parse_scene_string(text, "case.toml");
  } catch (const fdem::io::scene_file_error& e) {
    return e.what();
  }
  return "(accepted)";
}

/// The bytes of a saved libFuzzer input in tests/fuzz/regressions/.
std::string artifact(const std::string& name) {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/fuzz/regressions/" + name,
                   std::ios::binary);
  REQUIRE(in);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
} // namespace

TEST_CASE("fuzz defect 1: a table header opening with a character no key can start ('[@]') is "
          "refused, not undefined behaviour in toml++",
          "[fuzz][scene_file]") {
  // libFuzzer's first crash (artifact crash-b621b5b3, "[\x01\0\0\x01[sets]]"): toml++ 3.3's
  // parse_key() asserts that a header starts with a key character (TOML_ASSERT_ASSUME: undefined
  // behaviour under NDEBUG). The reader now refuses such a header with its line and column.
  for (const std::string& header : {std::string("[@]"), std::string("[[@]]"), std::string("[=]"),
                                    std::string("[.a]"), std::string("[ ]"), std::string("[")}) {
    INFO("header " << header);
    const std::string text = "name = \"x\"\n" + header + "\nb = 1\n";
    CHECK_THAT(message_of(text),
               Contains("case.toml:2:") && Contains("a table header needs a key after '['"));
  }
  // Lines that open with '[' inside an array, a string or a comment are not headers.
  const std::string fine =
      "name = \"x\"\n# [@] in a comment\nnote = \"\"\"\n[@] in a string\n\"\"\"\n"
      "a = [\n[+1, .5],\n[-2, 3]]\n";
  CHECK_THAT(message_of(fine), !Contains("a table header needs a key"));
}

TEST_CASE("fuzz defect 2: a non-ASCII character outside strings and comments ('20\xc2\xb0') is "
          "refused, not undefined behaviour in toml++",
          "[fuzz][scene_file]") {
  // libFuzzer's second crash (artifact crash-ff47d2b2, U+0222 inside an array): toml++ 3.3's
  // is_non_ascii_horizontal_whitespace() reaches TOML_UNREACHABLE for U+00A1..U+0499. A user's
  // "dip_deg = 65\xc2\xb0" took that path too. TOML allows non-ASCII only in strings and comments.
  for (const std::string& line :
       {std::string("dip_deg = 65\xc2\xb0"), std::string("a = [1, \xc8\xa2 2]"),
        std::string("\xc3\xa9 = 1"), std::string("b = \xe3\x80\x80 1")}) {
    INFO("line " << line);
    CHECK_THAT(message_of("name = \"x\"\n" + line + "\n"),
               Contains("case.toml:2:") && Contains("a non-ASCII character outside a string"));
  }
  CHECK_THAT(message_of("name = \"d\xc3\xa9j\xc3\xa0 vu \xc2\xb0\" # \xc2\xb0 in a comment\n"),
             !Contains("non-ASCII"));
}

// The name spells out the artifact's "[[}": an unbalanced '[' in a test's name makes CMake's
// list of the discovered tests (catch_discover_tests) hold every later name in one entry, which
// ctest ran as one filter that matched no test, so this case and the ones after it never ran.
TEST_CASE("fuzz defect 3 (toml_parse_value_assert): a '}' where an array expects a value (two "
          "opening brackets, then '}') is refused, not undefined behaviour in toml++",
          "[fuzz][scene_file]") {
  // libFuzzer's third crash (artifact crash-2a7120e0, kept whole in
  // tests/fuzz/regressions/toml_parse_value_assert.toml: "points_m = [[}}}..."): toml++ 3.3's
  // parse_array() hands a '}' to parse_value(), which asserts it is not a value terminator
  // (TOML_ASSERT_ASSUME: undefined behaviour under NDEBUG). The reader now refuses a '}' whose
  // innermost open bracket is an array's '['.
  const std::string crash = artifact("toml_parse_value_assert.toml");
  CHECK_THAT(message_of(crash), Contains("case.toml:8:14:") && Contains("'}' inside an array"));
  for (const std::string& line :
       {std::string("a = [[}"), std::string("a = [}"), std::string("a = [1, }"),
        std::string("a = [[1, 2], }]"), std::string("a = [{b = 1}, [}]]"),
        std::string("a = { b = [1 } }")}) {
    INFO("line " << line);
    CHECK_THAT(message_of("name = \"x\"\n" + line + "\n"),
               Contains("case.toml:2:") && Contains("'}' inside an array"));
  }
  // Braces that close inline tables, also inside arrays, and braces in strings and comments are
  // TOML; they reach toml++ (which parses or refuses the rest on its own terms).
  CHECK_THAT(message_of("name = \"x\"\na = [{b = 1}, {c = [2]}] # [}\nd = \"[}\"\n"),
             !Contains("'}' inside an array"));
}

TEST_CASE("fuzz defect 4 (toml_quote_in_bare_value): a quote inside a bare value ('2'x') opens no "
          "string, so a non-ASCII character after it is refused",
          "[fuzz][scene_file]") {
  // libFuzzer's fourth crash (artifact crash-26e287c0, kept in
  // tests/fuzz/regressions/toml_quote_in_bare_value.toml: "dip_deg =
  // 2'````0```N``XXX\xef\xbb\x9f"): the reader's check took the quote for the start of a string and
  // skipped the U+FEDF after it, but toml++ reads "2'..." as one bare value and asks its whitespace
  // table about U+FEDF (TOML_UNREACHABLE, as in defect 2). A quote right after a bare value's
  // character opens no string now.
  const std::string crash = artifact("toml_quote_in_bare_value.toml");
  CHECK_THAT(message_of(crash),
             Contains("case.toml:4:") && Contains("a non-ASCII character outside a string"));
  for (const std::string& line :
       {std::string("a = 2'x\xc2\xb0'"), std::string("a = 2\"x\xc3\xa9\""),
        std::string("a = 1979-05-27T07:32:00'\xc2\xb0'"), std::string("a = +1'\xc2\xb0")}) {
    INFO("line " << line);
    CHECK_THAT(message_of("name = \"x\"\n" + line + "\n"),
               Contains("case.toml:2:") && Contains("a non-ASCII character outside a string"));
  }
  // Quotes that do open strings: after '=', ',', '[', '{', '.' and spaces.
  CHECK_THAT(message_of("name = \"d\xc3\xa9j\xc3\xa0\"\na.'b\xc2\xb0' = ['\xc2\xb0',\"\xc2\xb0\"]\n"
                        "c = {d='\xc2\xb0'}\ne=\"\xc2\xb0\"\n"),
             !Contains("non-ASCII"));
}

TEST_CASE("fuzz defects 5 and 6 (toml_backslash_newline_non_ascii, toml_backslash_non_ascii): a "
          "non-ASCII character right after a backslash or a line-ending one is refused",
          "[fuzz][scene_file]") {
  // libFuzzer's fifth crash (artifact crash-50abab9e, kept in
  // tests/fuzz/regressions/toml_backslash_newline_non_ascii.toml): after a line-ending backslash
  // toml++ 3.3's parse_basic_string() trims the blank that follows by asking its whitespace
  // table about each character, non-ASCII ones included (TOML_UNREACHABLE, as in defect 2).
  CHECK_THAT(message_of(artifact("toml_backslash_newline_non_ascii.toml")),
             Contains("a non-ASCII character right after a line-ending backslash"));
  CHECK_THAT(message_of("name = \"x\"\nnote = \"\"\"a \\\n  \n  \xc2\xb0 b\"\"\"\n"),
             Contains("case.toml:4:3:") && Contains("right after a line-ending backslash"));
  // libFuzzer's sixth crash (artifact crash-a4bb66df, tests/fuzz/regressions/
  // toml_backslash_non_ascii.toml): a backslash straight before a non-ASCII character, which
  // toml++ puts to the same table in a multi-line string. No TOML escape is non-ASCII.
  CHECK_THAT(message_of(artifact("toml_backslash_non_ascii.toml")),
             Contains("a non-ASCII character right after a"));
  for (const std::string& line :
       {std::string("note = \"\"\"a\\\xc2\xb0\"\"\""), std::string("note = \"a\\\xc2\xb0\"")}) {
    INFO("line " << line);
    CHECK_THAT(message_of("name = \"x\"\n" + line + "\n"),
               Contains("case.toml:2:") && Contains("right after a backslash in a string"));
  }
  // Non-ASCII elsewhere in a multi-line string, and after an escaped backslash, is TOML.
  CHECK_THAT(message_of("name = \"x\"\nnote = \"\"\"a \\\n  b \xc2\xb0\n\\\\\n\xc2\xb0\"\"\"\n"),
             !Contains("non-ASCII"));
}

TEST_CASE("fuzz defect 7 (toml_control_character): a control character anywhere in the text is "
          "refused with its line and column",
          "[fuzz][scene_file]") {
  // libFuzzer's seventh crash (artifact crash-ea88f1cb, kept in
  // tests/fuzz/regressions/toml_control_character.toml: "on_deg = -0" followed by NULs, a quote
  // and a non-ASCII character): toml++ 3.3 read the NULs as part of the value, the reader's
  // checks took the quote to open a string, and parse_value() put the non-ASCII character to its
  // whitespace table (TOML_UNREACHABLE, as in defect 2). TOML 1.0 allows no control character
  // but tab, line feed and carriage return, in strings and comments too, so none reaches toml++.
  CHECK_THAT(message_of(artifact("toml_control_character.toml")),
             Contains("case.toml:1:12:") && Contains("a control character (U+0000)"));
  for (const std::string& line :
       {std::string("a = 1\x01"), std::string("c = 2 \x7f"),
        std::string("note = \"a\x02"
                    "b\""),
        std::string("# a comment \x1b[0m"), std::string("b = \"\"\"x\x03\"\"\"")}) {
    INFO("line " << line);
    CHECK_THAT(message_of("name = \"x\"\n" + line + "\n"),
               Contains("case.toml:2:") && Contains("a control character (U+00"));
  }
  // Tabs and CRLF line ends stay allowed.
  CHECK_THAT(message_of("name = \"x\"\r\nnote\t=\t\"a\tb\"\r\n"), !Contains("control character"));
}

TEST_CASE(
    "general-cutter fuzz defect (seeds 369, 426): a scene that keeps no block is refused "
    "saying why (min_fraction of a lattice cell, or an unclipped section thinner than a cell)",
    "[fuzz][scene]") {
  // FDEM_FUZZ_SEED=369 of "fuzz: the general cutter*": a 0.47 m^3 prism, three persistent sets
  // about 1.1 m apart and a convex section, so the lattice generator (not the general cutter)
  // cuts it, and it drops clipped pieces below min_fraction (0.155) of a lattice cell: here
  // every piece, the whole section being below that fraction of a cell. The scene was refused
  // with "the scene produced no blocks", which named no cause and failed the fuzz.
  fdem::scene s;
  s.name = "fuzz 369";
  s.section = {{0.3777169228690076, 1.2366577458615136},
               {0.47931437191704285, 0.46905270051190745},
               {0.9918494441586112, 0.41669982712773407},
               {1.8708860199190622, 0.63523489703537672}};
  s.length_x = 0.74821981970169993;
  s.clip = true;
  s.min_fraction = 0.15476088231886156;
  s.dimension = fdem::dimension_choice::three_d;
  const auto j = fdem::presets::joint(0.1);
  s.sets = {fdem::presets::joint_set_deg("set 0", 60.723729719416838, -5.3838530576375838,
                                         1.148281289836993, j),
            fdem::presets::joint_set_deg("set 1", 22.274251058197201, 56.828440488518616,
                                         1.0420682367557728, j),
            fdem::presets::joint_set_deg("set 2", 0, 0, 1.2385647015425139, j)};
  s.sets[0].offset = 1.1132648623389456;
  s.sets[1].offset = 0.25638839450457479;
  s.sets[2].offset = 0.41669982712773407; // through the section's lowest vertex
  REQUIRE(fdem::lattice_scene(s, false));
  std::string message;
  try {
    fdem::generate_scene_blocks<fdem::space_3d>(s);
  } catch (const fdem::invalid_parameter& e) {
    message = e.what();
  }
  CHECK_THAT(message, Contains("scene.min_fraction = 0.1547") &&
                          Contains("below that fraction of a lattice cell") &&
                          Contains("allowed: min_fraction below "));
  // The advice holds: just below the fraction named, the largest piece is kept.
  const auto at = message.find("allowed: min_fraction below ");
  REQUIRE(at != std::string::npos);
  const double largest = std::strtod(message.c_str() + at + 28, nullptr);
  REQUIRE(largest > 0);
  REQUIRE(largest < s.min_fraction);
  s.min_fraction = 0.99 * largest; // the message prints 3 digits: 1 % below is safely below
  CHECK_FALSE(fdem::generate_scene_blocks<fdem::space_3d>(s).blocks.blocks.empty());
  s.min_fraction = 0;
  CHECK(fdem::generate_scene_blocks<fdem::space_3d>(s).blocks.blocks.size() >= 1);

  // FDEM_FUZZ_SEED=426 (found by FDEM_FUZZ_CASES=2000): unclipped, a sliver of a section (a
  // 0.02 m^2 triangle) holds no whole cell's centroid; refused naming clip.
  fdem::scene thin;
  thin.name = "fuzz 426";
  thin.section = {{0.17834982886576001, 0.91564760950952717},
                  {0.16271857980745152, 0.90208246840539663},
                  {1.0357425422866631, 0.00060854994870807033}};
  thin.length_x = 0.86248654880397946;
  thin.clip = false;
  thin.min_fraction = 0;
  thin.dimension = fdem::dimension_choice::three_d;
  thin.sets = {fdem::presets::joint_set_deg("set 0", 37.447085156666041, -44.532895462561513,
                                            1.1212809769212624, j),
               fdem::presets::joint_set_deg("set 1", 33.183418794648517, -99.813551046893423,
                                            1.3743136251247572, j),
               fdem::presets::joint_set_deg("set 2", 88.046586460397975, 168.14421675193717,
                                            0.85592354247970315, j)};
  thin.sets[0].offset = 0.95060628586537144;
  thin.sets[1].offset = 1.2642967360735873;
  thin.sets[2].offset = -0.77943718632959647;
  thin.sets[2].persistence.fraction = 0.925270;
  thin.sets[2].persistence.trace_length = 0.3;
  message.clear();
  try {
    fdem::generate_scene_blocks<fdem::space_3d>(thin);
  } catch (const fdem::invalid_parameter& e) {
    message = e.what();
  }
  CHECK_THAT(message, Contains("scene.clip = false is invalid: keeps whole cells whose centroid "
                               "lies in the section, and no cell's does"));
  thin.clip = true;
  CHECK_FALSE(fdem::generate_scene_blocks<fdem::space_3d>(thin).blocks.blocks.empty());
}
