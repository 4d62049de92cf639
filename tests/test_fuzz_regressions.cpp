// Regression tests of the defects that fuzzing found (libFuzzer on the scene-file reader,
// scripts/fuzz_scene.sh), one test case each, named after the defect.
#include "fdem/io/scene_file.hpp"

#include <catch2/catch.hpp>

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
} // namespace

TEST_CASE("fuzz defect 1: a table header opening with a character no key can start ('[@]') is "
          "refused, not undefined behaviour in toml++",
          "[fuzz][scene_file]") {
  // libFuzzer's first crash (artifact crash-b621b5b3, "[\x01\0\0\x01[sets]]"): toml++ 3.3's
  // parse_key() asserts that a header starts with a key character (TOML_ASSERT_ASSUME: undefined
  // behaviour under NDEBUG). The reader now refuses such a header with its line and column.
  for (const std::string& header :
       {std::string("[@]"), std::string("[[@]]"), std::string("[=]"), std::string("[.a]"),
        std::string("[\x01]"), std::string("[\x7f]"), std::string("[ ]"), std::string("[")}) {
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
