// Scene files: TOML parsed into fdem::scene (fdem/scene/scene.hpp). Keys carry their units in
// their names (dip_deg, spacing_m, cohesion_mpa, normal_stiffness_gpa_per_m); docs/SCENES.md
// lists every key with its unit, range and default. A file may start from one of the paper's
// scenes (`[preset] name = "table1"`) and override any key. Unknown keys, wrong types and
// out-of-range values are refused with the key, its line and column, the value and what is
// allowed. Each key or table is read by its option type (fdem/io/scene_options.hpp lists them).
// Parsing only reads: it never builds a model. Needs toml++ (Debian
// libtomlplusplus-dev); the rest of fdem builds without it.
#pragma once

#include "fdem/geometry/polygon.hpp"
#include "fdem/io/scene_option.hpp"
#include "fdem/io/scene_options.hpp"
#include "fdem/io/toml_reader.hpp"
#include "fdem/scene/scene.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fdem::io {

/// Extension tables a scene file may carry for other programs; `fdem check` accepts them,
/// the program named reads them with its own toml_table_reader and finish().
inline const std::vector<std::string>& scene_extension_tables() {
  static const std::vector<std::string> names{"fos", "tilt", "uncertainty"};
  return names;
}

namespace detail {

/// The whole document into `doc.scene`.
inline void read_scene(scene_document& doc) {
  toml_table_reader top(doc.root, "");
  for_each_option(scene_options{}, [&](auto option) { decltype(option)::read(top, doc); });
  for (const auto& ext : scene_extension_tables())
    if (top.has(ext)) {
      top.take(ext);
      if (!doc.root.get(ext)->is_table())
        top.fail(*doc.root.get(ext), ext, "must be a table ([" + ext + "])");
      doc.extensions.push_back(ext);
    }
  top.finish();
  const fdem::scene& s = doc.scene;
  if (s.sets.empty()) top.fail_table("no joint sets: give 1 to 8 [[sets]] tables, or a [preset]");
  if (s.section.size() < 3)
    top.fail_table("no section: give a [section] table (kind = \"polygon\" with points_m, or "
                   "kind = \"slope\"), or a [preset]");
}

} // namespace detail

/// Parses scene-file text; `source_name` is used in messages. Throws scene_file_error.
inline scene_document parse_scene_string(std::string_view text,
                                         const std::string& source_name = "<string>") {
  scene_document doc;
  doc.source = source_name;
  doc.root = parse_toml(text, source_name);
  detail::read_scene(doc);
  return doc;
}

/// Reads and parses a scene file. Throws scene_file_error (also when it cannot be read).
inline scene_document parse_scene_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw scene_file_error("fdem: cannot read scene file '" + path + "': " + std::strerror(errno),
                           "", 0, 0);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene_string(text.str(), path);
}

} // namespace fdem::io
