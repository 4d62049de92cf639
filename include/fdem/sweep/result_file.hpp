// The results file of a sweep: a CSV of numeric rows (key columns first) that a run appends to
// one whole row at a time, and that a rerun reads back to learn which points are done. Cells are
// printed by one formatter so that a resumed row and a recomputed one are the same text.
#pragma once

#include "fdem/detail/require.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fdem::sweep {

/// A cell as text: `precision` significant digits (%g), "nan", "inf" or "-inf".
inline std::string format_cell(double v, int precision = 10) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v == 0.0 ? 0.0 : v); // no "-0"
  return buf;
}

/// Cells joined by commas (no trailing newline).
inline std::string format_row(const std::vector<double>& cells, int precision = 10) {
  std::string s;
  for (std::size_t i = 0; i < cells.size(); ++i)
    s += (i ? "," : "") + format_cell(cells[i], precision);
  return s;
}

/// Column names joined by commas: the header line.
inline std::string format_header(const std::vector<std::string>& columns) {
  std::string s;
  for (std::size_t i = 0; i < columns.size(); ++i)
    s += (i ? "," : "") + columns[i];
  return s;
}

/// Parses a numeric row; false when a cell is empty or not a whole number (strtod) or the row
/// has another number of cells than `expected` (0 = any).
inline bool parse_row(const std::string& line, std::vector<double>& cells,
                      std::size_t expected = 0) {
  cells.clear();
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = line.find(',', begin);
    const std::string cell =
        line.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    if (cell.empty()) return false;
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(cell.c_str(), &stop);
    if (stop != cell.c_str() + cell.size()) return false;
    cells.push_back(v);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  return expected == 0 || cells.size() == expected;
}

/// Key cells match when both are NaN or they agree to 1e-9 (relative): a key printed with 10
/// significant digits reads back as the same point.
inline bool same_key(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

/// What an existing results file holds, split into what can be resumed and what cannot.
struct result_file_state {
  bool exists = false;                    ///< the file exists and is not empty
  bool header_matches = false;            ///< its first line is the expected header
  std::string header;                     ///< its first line as found
  std::vector<std::string> rows;          ///< complete rows with the expected cell count
  std::vector<std::vector<double>> cells; ///< the parsed cells of each row in `rows`
  std::string half_row;                   ///< trailing text without a newline (a cut-off row)
  std::vector<std::string> bad_rows;      ///< complete lines that do not parse
};

/// Reads `path` (a missing file is an empty state). Rows are kept only when the header is
/// `columns`; a trailing piece without its newline is reported as a half row, never as a row.
inline result_file_state read_result_file(const std::string& path,
                                          const std::vector<std::string>& columns) {
  result_file_state st;
  std::ifstream in(path, std::ios::binary);
  if (!in) return st;
  std::ostringstream os;
  os << in.rdbuf();
  const std::string text = os.str();
  if (text.empty()) return st;
  st.exists = true;
  std::size_t begin = 0;
  bool first = true;
  while (begin < text.size()) {
    const std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) {
      st.half_row = text.substr(begin);
      break;
    }
    std::string line = text.substr(begin, end - begin);
    begin = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (first) {
      first = false;
      st.header = line;
      st.header_matches = line == format_header(columns);
      if (!st.header_matches) return st;
      continue;
    }
    if (line.empty()) continue;
    std::vector<double> c;
    if (parse_row(line, c, columns.size())) {
      st.rows.push_back(line);
      st.cells.push_back(std::move(c));
    } else {
      st.bad_rows.push_back(line);
    }
  }
  if (first) st.header = st.half_row; // not even a whole header line
  return st;
}

} // namespace fdem::sweep
