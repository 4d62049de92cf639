// Regression tests of the defects that fuzzing found (libFuzzer on the scene-file reader,
// scripts/fuzz_scene.sh), one test case each, named after the defect.
#include "fdem/io/scene_file.hpp"

#include <catch2/catch.hpp>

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

TEST_CASE("fuzz defect 3 (toml_parse_value_assert): a '}' where an array expects a value ('[[}') "
          "is refused, not undefined behaviour in toml++",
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
