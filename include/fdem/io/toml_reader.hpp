// Reading TOML tables with messages a user can act on: every key a program takes is marked, so
// that a key nobody took (a typo) is reported with its line and column; a wrong type or an
// out-of-range value names the key, the value and what is allowed. Needs toml++ (Debian
// libtomlplusplus-dev); the rest of fdem builds without it. Used by fdem/io/scene_file.hpp and
// by the runner's extension tables ([fos], [tilt], [uncertainty]).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/integrate/initial_state.hpp"
#include "fdem/rockmass/material.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fdem::io {

/// A scene file (or any TOML input) that cannot mean a scene; what() reads
/// "file:line:column: key = value is invalid: what is allowed".
class scene_file_error : public invalid_parameter {
public:
  scene_file_error(const std::string& message, std::string key, long line, long column)
      : invalid_parameter(message), key_(std::move(key)), line_(line), column_(column) {}
  const std::string& key() const { return key_; } ///< dotted path of the key ("sets[2].dip_deg")
  long line() const { return line_; }             ///< 1-based; 0 when unknown
  long column() const { return column_; }         ///< 1-based; 0 when unknown

private:
  std::string key_;
  long line_;
  long column_;
};

/// An allowed interval of a number; `text()` is how messages write it ("[0, 90]", "> 0").
struct value_range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;

  static value_range any() { return {}; }
  static value_range positive() { return {0.0, value_range{}.hi, true, true}; }
  static value_range non_negative() { return {0.0, value_range{}.hi, false, true}; }
  static value_range closed(double a, double b) { return {a, b, false, false}; }
  static value_range half_open(double a, double b) { return {a, b, false, true}; }   ///< [a, b)
  static value_range open_closed(double a, double b) { return {a, b, true, false}; } ///< (a, b]
  static value_range at_least(double a) { return {a, value_range{}.hi, false, true}; }

  bool contains(double v) const {
    return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    std::ostringstream os;
    os.precision(10);
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      os << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    else if (has_lo)
      os << (lo_open ? "> " : ">= ") << lo;
    else if (has_hi)
      os << (hi_open ? "< " : "<= ") << hi;
    else
      os << "finite";
    return os.str();
  }
};

namespace detail {

inline std::string where(const toml::source_region& s) {
  std::string out = s.path ? *s.path : std::string("<string>");
  if (s.begin.line > 0)
    out += ":" + std::to_string(s.begin.line) + ":" + std::to_string(s.begin.column);
  return out;
}

/// A number as short as it reads back exactly ("0.1", not "0.10000000000000001").
inline std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

/// A node's value as a user wrote it (strings quoted, arrays in brackets, long ones cut).
inline std::string value_text(const toml::node& n) {
  std::string out;
  if (const auto* s = n.as_string())
    out = '"' + s->get() + '"';
  else if (const auto* i = n.as_integer())
    out = std::to_string(i->get());
  else if (const auto* f = n.as_floating_point())
    out = number_text(f->get());
  else if (const auto* b = n.as_boolean())
    out = b->get() ? "true" : "false";
  else if (n.is_table())
    out = "{ table }";
  else if (const auto* a = n.as_array()) {
    if (!a->empty() && (*a)[0].is_table()) return "[ " + std::to_string(a->size()) + " tables ]";
    out = "[";
    for (std::size_t k = 0; k < a->size() && out.size() < 120; ++k)
      out += (k ? ", " : " ") + value_text((*a)[k]);
    out += " ]";
  } else {
    std::ostringstream os;
    n.visit([&](const auto& v) { os << v; });
    out = os.str();
  }
  if (out.size() > 120) out = out.substr(0, 110) + " ...";
  return out;
}

inline const char* type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a number";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::table:
    return "a table";
  default:
    return "a date or time";
  }
}

/// Levenshtein distance, for "did you mean" on unknown keys.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

} // namespace detail

/// Reads the keys of one TOML table, marking each key asked for; `finish()` then reports the
/// first key that was never asked for (with line, column and the nearest known key). Getters
/// return the default when the key is absent and throw scene_file_error when it is present but
/// of the wrong type or outside its range. The table must outlive the reader.
class toml_table_reader {
public:
  /// `path`: the table's dotted name in messages ("" for the top level, "sets[2]", "solver").
  toml_table_reader(const toml::table& table, std::string path)
      : table_(&table), path_(std::move(path)) {}

  const std::string& path() const { return path_; }
  const toml::table& table() const { return *table_; }
  /// The key's full name in messages.
  std::string full(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  bool has(std::string_view key) const { return table_->contains(key); }
  /// The key's node, or the table itself when the key is absent (where a message points).
  const toml::node& node_of(std::string_view key) const {
    const toml::node* n = table_->get(key);
    return n ? *n : *table_;
  }
  /// Marks a key as known without reading it (read some other way, or ignored on purpose).
  void take(std::string_view key) { known_.emplace(key); }

  /// Throws scene_file_error at `n` for `key`: "where: key = value is invalid: what".
  [[noreturn]] void fail(const toml::node& n, std::string_view key, const std::string& what) const {
    throw scene_file_error(detail::where(n.source()) + ": " + full(key) + " = " +
                               detail::value_text(n) + " is invalid: " + what,
                           full(key), static_cast<long>(n.source().begin.line),
                           static_cast<long>(n.source().begin.column));
  }
  /// Throws scene_file_error about the table itself (a key that is missing, keys that disagree).
  [[noreturn]] void fail_table(const std::string& what) const {
    const std::string name = path_.empty() ? "the scene" : "[" + path_ + "]";
    throw scene_file_error(detail::where(table_->source()) + ": " + name + ": " + what, path_,
                           static_cast<long>(table_->source().begin.line),
                           static_cast<long>(table_->source().begin.column));
  }

  /// A number (integer or floating point) within `r`; `unit` is printed after the range.
  double number(std::string_view key, double fallback, const value_range& r = value_range::any(),
                const char* unit = "") {
    const toml::node* n = node(key);
    if (!n) return fallback;
    double v = 0;
    if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else if (const auto* f = n->as_floating_point())
      v = f->get();
    else
      fail(*n, key, std::string("must be a number, not ") + detail::type_name(*n));
    if (!r.contains(v)) fail(*n, key, "must be " + in_text(r) + unit_suffix(unit));
    return v;
  }
  /// An angle written in degrees (`key` ends in _deg), within `r` [deg]; returned in radians.
  double angle(std::string_view key, double fallback_rad, const value_range& r) {
    const toml::node* n = node(key);
    if (!n) return fallback_rad;
    return deg(number(key, 0.0, r, "deg"));
  }
  /// A number scaled by `factor` (MPa to Pa: 1e6), so that an absent key returns `fallback_si`
  /// untouched (bitwise).
  double scaled(std::string_view key, double fallback_si, double factor, const value_range& r,
                const char* unit) {
    if (!has(key)) {
      take(key);
      return fallback_si;
    }
    return number(key, 0.0, r, unit) * factor;
  }
  /// An integer within [lo, hi].
  long long integer(std::string_view key, long long fallback, long long lo, long long hi) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    const auto* i = n->as_integer();
    if (!i) fail(*n, key, std::string("must be an integer, not ") + detail::type_name(*n));
    if (i->get() < lo || i->get() > hi)
      fail(*n, key,
           "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return i->get();
  }
  bool boolean(std::string_view key, bool fallback) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    const auto* b = n->as_boolean();
    if (!b) fail(*n, key, std::string("must be true or false, not ") + detail::type_name(*n));
    return b->get();
  }
  std::string string(std::string_view key, std::string fallback) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    const auto* s = n->as_string();
    if (!s) fail(*n, key, std::string("must be a string, not ") + detail::type_name(*n));
    return s->get();
  }
  /// One of `allowed` (a string); returns its index, or `fallback` when absent.
  int choice(std::string_view key, int fallback, const std::vector<std::string>& allowed) {
    const toml::node* n = node(key);
    if (!n) return fallback;
    const auto* s = n->as_string();
    std::string list;
    for (const auto& a : allowed)
      list += (list.empty() ? "\"" : ", \"") + a + "\"";
    if (s)
      for (std::size_t i = 0; i < allowed.size(); ++i)
        if (s->get() == allowed[i]) return static_cast<int>(i);
    fail(*n, key, "must be one of " + list);
  }
  /// A sub-table, or nothing when absent.
  std::optional<toml_table_reader> table(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const auto* t = n->as_table();
    if (!t) fail(*n, key, std::string("must be a table, not ") + detail::type_name(*n));
    return toml_table_reader(*t, full(key));
  }
  /// An array, or nullptr when absent; `count` bounds its length.
  const toml::array* array(std::string_view key, std::size_t min_count, std::size_t max_count) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    const auto* a = n->as_array();
    if (!a) fail(*n, key, std::string("must be an array, not ") + detail::type_name(*n));
    if (a->size() < min_count || a->size() > max_count)
      fail(*n, key,
           "must have " + std::to_string(min_count) + " to " + std::to_string(max_count) +
               " entries, not " + std::to_string(a->size()));
    return a;
  }
  /// An array of tables (`[[key]]`), each as a reader named "key[i]" (1-based as users count).
  std::vector<toml_table_reader> tables(std::string_view key, std::size_t min_count,
                                        std::size_t max_count) {
    std::vector<toml_table_reader> out;
    const toml::array* a = array(key, min_count, max_count);
    if (!a) return out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const auto* t = (*a)[i].as_table();
      const std::string name = std::string(key) + "[" + std::to_string(i + 1) + "]";
      if (!t)
        fail((*a)[i], name, std::string("must be a table, not ") + detail::type_name((*a)[i]));
      out.emplace_back(*t, full(name));
    }
    return out;
  }
  /// A list of (a, b) points `[[a, b], ...]` of finite numbers.
  std::vector<std::pair<double, double>> points(std::string_view key, std::size_t min_count,
                                                std::size_t max_count) {
    std::vector<std::pair<double, double>> out;
    const toml::array* a = array(key, min_count, max_count);
    if (!a) return out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string name = std::string(key) + "[" + std::to_string(i + 1) + "]";
      const auto* p = (*a)[i].as_array();
      if (!p || p->size() != 2) fail((*a)[i], name, "must be a pair of numbers [y, z] in metres");
      double xy[2];
      for (std::size_t k = 0; k < 2; ++k) {
        const auto& e = (*p)[k];
        if (const auto* iv = e.as_integer())
          xy[k] = static_cast<double>(iv->get());
        else if (const auto* fv = e.as_floating_point())
          xy[k] = fv->get();
        else
          fail(e, name, "must be a pair of numbers [y, z] in metres");
        if (!std::isfinite(xy[k])) fail(e, name, "must be finite");
      }
      out.emplace_back(xy[0], xy[1]);
    }
    return out;
  }

  /// Throws for the first key of the table that no getter asked for.
  void finish() const {
    for (const auto& [k, v] : *table_) {
      const std::string_view name = k.str();
      if (known_.count(std::string(name))) continue;
      std::string best;
      std::size_t best_d = 3; // at most two edits away: a typo, not another word
      for (const auto& known : known_) {
        const std::size_t d = detail::edit_distance(name, known);
        if (d < best_d) {
          best_d = d;
          best = known;
        }
      }
      const auto& src = k.source().begin.line > 0 ? k.source() : v.source();
      const std::string in = path_.empty() ? "at the top level" : "in [" + path_ + "]";
      throw scene_file_error(
          detail::where(src) + ": unknown key '" + std::string(name) + "' " + in +
              (best.empty() ? std::string(" (see docs/SCENES.md)")
                            : " (did you mean '" + best + "'?)"),
          full(name), static_cast<long>(src.begin.line), static_cast<long>(src.begin.column));
    }
  }

private:
  const toml::node* node(std::string_view key) {
    known_.emplace(key);
    return table_->get(key);
  }
  static std::string in_text(const value_range& r) {
    const std::string t = r.text();
    return (t[0] == '(' || t[0] == '[') ? "in " + t : t;
  }
  static std::string unit_suffix(const char* unit) {
    return unit && *unit ? std::string(" ") + unit : std::string();
  }

  const toml::table* table_;
  std::string path_;
  std::set<std::string, std::less<>> known_;
};

namespace detail {

/// Refuses, before toml++ 3.3 sees them, three inputs on which it has undefined behaviour (found
/// by libFuzzer, scripts/fuzz_scene.sh): a table header whose first character cannot start a key
/// ("[@]", "[=]", "[.a]", "[\x01]": TOML_ASSERT_ASSUME in parse_key), a non-ASCII character
/// outside strings and comments ("20°", U+0222: TOML_UNREACHABLE in its whitespace table), and a
/// '}' where an array expects a value ("[[}": TOML_ASSERT_ASSUME in parse_value). TOML allows
/// none. A quote inside a bare value ("2'x") opens no string, so a non-ASCII character after it
/// is outside one (toml++ reads on to it as part of the value). Table headers are the lines that
/// open with '[' outside any string, comment, array or inline table; the rest of the syntax is
/// toml++'s to check.
inline void check_toml_text(std::string_view text, const std::string& source_name) {
  const std::size_t n = text.size();
  long line = 1;
  std::size_t line_start = 0;
  std::string open; // the values' unclosed '[' and '{', innermost last
  bool at_line_start = true, header = false;
  auto bare = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  };
  auto refuse = [&](std::size_t at, const std::string& why) {
    const long column = static_cast<long>(at - line_start) + 1;
    throw scene_file_error(source_name + ":" + std::to_string(line) + ":" + std::to_string(column) +
                               ": TOML syntax error: " + why,
                           "", line, column);
  };
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      at_line_start = true;
      header = false;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (static_cast<unsigned char>(c) >= 0x80)
      refuse(i, "a non-ASCII character outside a string or comment (TOML allows one only inside "
                "quotes or after #)");
    if (c == '#') { // a comment runs to the end of the line
      while (i + 1 < n && text[i + 1] != '\n')
        ++i;
      continue;
    }
    // A quote right after a bare value's character ("2'x") opens no string in TOML; toml++ reads
    // it as part of that value, and so must the checks.
    const bool opens_string =
        (c == '"' || c == '\'') &&
        !(i > 0 && (bare(text[i - 1]) || text[i - 1] == '+' || text[i - 1] == ':'));
    if (opens_string) { // a string: skip it (multi-line ones count their lines)
      const bool triple = i + 2 < n && text[i + 1] == c && text[i + 2] == c;
      std::size_t j = i + (triple ? 3 : 1);
      while (j < n) {
        if (c == '"' && text[j] == '\\') {
          // toml++ asks its whitespace table about the character after a backslash in a
          // multi-line string (TOML_UNREACHABLE for most non-ASCII ones); no escape is non-ASCII.
          if (j + 1 < n && static_cast<unsigned char>(text[j + 1]) >= 0x80)
            refuse(j + 1, "a non-ASCII character right after a backslash in a string (TOML's "
                          "escapes are \\b \\t \\n \\f \\r \\\" \\\\ \\u and \\U)");
          // A line-ending backslash in a multi-line string: toml++ asks its whitespace table
          // about the first character after the blank it trims (TOML_UNREACHABLE for most
          // non-ASCII ones), so that character must be ASCII.
          std::size_t k = j + 1;
          while (triple && k < n && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r'))
            ++k;
          if (triple && k < n && text[k] == '\n') {
            for (;
                 k < n && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' || text[k] == '\n');
                 ++k)
              if (text[k] == '\n') {
                ++line;
                line_start = k + 1;
              }
            if (k < n && static_cast<unsigned char>(text[k]) >= 0x80)
              refuse(k, "a non-ASCII character right after a line-ending backslash in a "
                        "multi-line string (start the line with an ASCII character)");
            j = k;
            continue;
          }
          j += 2;
          continue;
        }
        if (text[j] == '\n') {
          if (!triple) break; // an unterminated string: toml++ says so
          ++line;
          line_start = j + 1;
        }
        if (text[j] == c && (!triple || (j + 2 < n && text[j + 1] == c && text[j + 2] == c))) {
          j += triple ? 2 : 0;
          break;
        }
        ++j;
      }
      i = std::min(j, n - 1);
      if (j < n && text[j] == '\n') --i; // leave the newline to the loop
      at_line_start = false;
      continue;
    }
    if (at_line_start && open.empty() && c == '[') {
      std::size_t j = i + 1;
      if (j < n && text[j] == '[') ++j;
      while (j < n && (text[j] == ' ' || text[j] == '\t'))
        ++j;
      if (j >= n || !(bare(text[j]) || text[j] == '"' || text[j] == '\''))
        refuse(j, "a table header needs a key after '[' (bare: A-Z a-z 0-9 _ -, or a quoted "
                  "string)");
      header = true;
    }
    at_line_start = false;
    if (header) continue; // a header's brackets are not a value's
    if (c == '}' && !open.empty() && open.back() == '[')
      refuse(i, "'}' inside an array (an array holds values separated by ',' and ends with ']')");
    if (c == '[' || c == '{') open.push_back(c);
    if ((c == ']' || c == '}') && !open.empty()) open.pop_back();
  }
  // TOML 1.0 allows no control character but tab, line feed and carriage return anywhere
  // (strings and comments included), and toml++'s lexer disagrees with the checks above about
  // where a value ends when one sits inside it (libFuzzer's seventh crash: NULs after a number).
  for (std::size_t i = 0, l = 1, l0 = 0; i < n; ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u == '\n') {
      ++l;
      l0 = i + 1;
    } else if ((u < 0x20 && u != '\t' && u != '\r') || u == 0x7f) {
      line = static_cast<long>(l);
      line_start = l0;
      char code[8];
      std::snprintf(code, sizeof code, "U+%04X", static_cast<unsigned>(u));
      refuse(i, std::string("a control character (") + code +
                    ") in the text (TOML allows only tab, line feed and carriage return)");
    }
  }
}

} // namespace detail

/// Parses TOML text; a syntax error becomes a scene_file_error with its line and column.
inline toml::table parse_toml(std::string_view text, const std::string& source_name) {
  detail::check_toml_text(text, source_name);
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw scene_file_error(
        detail::where(e.source()) + ": TOML syntax error: " + std::string(e.description()), "",
        static_cast<long>(e.source().begin.line), static_cast<long>(e.source().begin.column));
  }
}

/// The keys of an fdem::initial_state in a table (a scene's [solver], a tilt file's [tilt]):
/// `initial_state` and, with "ramped" only, `gravity_ramp_steps`.
inline void read_initial_state(toml_table_reader& r, initial_state& start) {
  start.method = static_cast<initial_state::method_type>(
      r.choice("initial_state", start.method, {"elastic_first", "ramped", "sudden"}));
  start.ramp_steps =
      static_cast<long>(r.integer("gravity_ramp_steps", start.ramp_steps, 1, 1000000000LL));
  if (r.has("gravity_ramp_steps") && start.method != initial_state::ramped)
    r.fail(r.node_of("gravity_ramp_steps"), "gravity_ramp_steps",
           "is read only with initial_state = \"ramped\"");
}

} // namespace fdem::io
