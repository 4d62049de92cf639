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
