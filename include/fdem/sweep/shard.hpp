// Shards of a sweep for job arrays: shard K of N runs a fixed share of the points (dealt round
// robin in decreasing cost, so shards cost about the same) into its own resumable CSV beside the
// sweep's, `<name>.shard-K-of-N.csv`; merge_shards checks that the N files hold every point
// exactly once, each in its own shard, and writes the sweep's CSV in point order (the file a
// single run writes, byte for byte).
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/sweep/result_file.hpp"
#include "fdem/sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdem::sweep {

/// Shard `index` (1-based) of `count`.
struct shard_id {
  std::size_t index = 1;
  std::size_t count = 1;
};

/// Thrown when shards cannot be merged; what() names the shard, its file and what is wrong.
class shard_error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// "K/N" with 1 <= K <= N; throws invalid_parameter naming the text otherwise.
inline shard_id parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  const char* what = "must be K/N with whole numbers 1 <= K <= N (e.g. 3/8)";
  fdem::detail::require(slash != std::string::npos && slash > 0 && slash + 1 < text.size(),
                        "--shard", text, what);
  const std::string k = text.substr(0, slash), n = text.substr(slash + 1);
  const bool digits = k.find_first_not_of("0123456789") == std::string::npos &&
                      n.find_first_not_of("0123456789") == std::string::npos && k.size() <= 9 &&
                      n.size() <= 9;
  fdem::detail::require(digits, "--shard", text, what);
  shard_id s{std::stoul(k), std::stoul(n)};
  fdem::detail::require(s.count >= 1 && s.index >= 1 && s.index <= s.count, "--shard", text, what);
  return s;
}

/// The CSV of a shard: `a/b.csv` -> `a/b.shard-K-of-N.csv` (the suffix is appended when the
/// path does not end in .csv).
inline std::string shard_path(const std::string& csv_path, shard_id s) {
  const std::string tag = ".shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count);
  const bool csv = csv_path.size() >= 4 && csv_path.compare(csv_path.size() - 4, 4, ".csv") == 0;
  return csv ? csv_path.substr(0, csv_path.size() - 4) + tag + ".csv" : csv_path + tag;
}

/// Which shard (0-based) each point belongs to: points sorted by decreasing cost (stable, so
/// ties keep the point order; no cost = the point order) are dealt round robin over `count`.
inline std::vector<std::size_t> shard_owners(const sweep_spec& spec, std::size_t count,
                                             const std::function<double(const point&)>& cost) {
  fdem::detail::require(count >= 1, "shard count", count, "must be >= 1");
  std::vector<std::size_t> order(spec.points.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    order[k] = k;
  if (cost) {
    std::vector<double> c(order.size());
    for (std::size_t k = 0; k < c.size(); ++k) {
      c[k] = cost(spec.points[k]);
      fdem::detail::require(std::isfinite(c[k]), "sweep cost of a point", c[k], "must be finite");
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return c[a] > c[b]; });
  }
  std::vector<std::size_t> owner(order.size());
  for (std::size_t p = 0; p < order.size(); ++p)
    owner[order[p]] = p % count;
  return owner;
}

/// The sweep of shard `s`: its points (in point order) and its own CSV.
inline sweep_spec shard_spec(const sweep_spec& spec, shard_id s,
                             const std::function<double(const point&)>& cost = {}) {
  fdem::detail::require(s.count >= 1 && s.index >= 1 && s.index <= s.count, "shard index", s.index,
                        "must be in [1, shard count]");
  const auto owner = shard_owners(spec, s.count, cost);
  sweep_spec out{spec.name + " shard " + std::to_string(s.index) + "/" + std::to_string(s.count),
                 shard_path(spec.csv_path, s),
                 {},
                 spec.result_columns};
  for (std::size_t k = 0; k < spec.points.size(); ++k)
    if (owner[k] == s.index - 1) out.points.push_back(spec.points[k]);
  fdem::detail::require(!out.points.empty(), "--shard", s.index,
                        "has no points: there are more shards than points");
  return out;
}

/// Merges the `count` shard files of `spec` (written with `signature`, when not empty, and the
/// same `cost`) into spec.csv_path in point order; returns the number of rows. Throws
/// shard_error, writing nothing, when a shard file is missing, was written with other settings
/// or another header, holds a half or unreadable row, a row outside the sweep, a point of
/// another shard or a point twice (overlapping shards), or lacks some of its points.
inline std::size_t merge_shards(const sweep_spec& spec, std::size_t count,
                                const std::function<double(const point&)>& cost = {},
                                const std::string& signature = {}) {
  spec.validate();
  const auto owner = shard_owners(spec, count, cost);
  const std::size_t n = spec.points.size();
  const auto columns = spec.columns();
  std::vector<std::string> rows(n);
  const std::string of = " of " + std::to_string(count);
  for (std::size_t s = 1; s <= count; ++s) {
    const std::string path = shard_path(spec.csv_path, {s, count});
    const std::string who = "shard " + std::to_string(s) + of + " (" + path + ")";
    bool exists = false;
    detail::read_text(path, exists);
    if (!exists)
      throw shard_error("fdem: missing " + who + ": the file does not exist; run --shard " +
                        std::to_string(s) + "/" + std::to_string(count) + " first");
    if (!signature.empty()) {
      bool sig = false;
      const std::string found = detail::read_text(path + ".signature", sig);
      if (!sig || found != signature + "\n")
        throw shard_error("fdem: " + who + " was written with other settings: '" +
                          (sig ? found.substr(0, found.find('\n')) : "no .signature file") +
                          "' instead of '" + signature + "'");
    }
    const auto st = read_result_file(path, columns);
    if (!st.header_matches)
      throw shard_error("fdem: " + who + " has the header '" + st.header + "' instead of '" +
                        format_header(columns) + "'");
    if (!st.half_row.empty() || !st.bad_rows.empty())
      throw shard_error("fdem: " + who + " holds a " +
                        (st.half_row.empty() ? "row that does not parse: '" + st.bad_rows[0]
                                             : "half row (a killed run): '" + st.half_row) +
                        "'; rerun --shard " + std::to_string(s) + "/" + std::to_string(count) +
                        " to repair it");
    for (std::size_t r = 0; r < st.rows.size(); ++r) {
      const std::size_t match = detail::find_point(spec, st.cells[r]);
      if (match == n)
        throw shard_error("fdem: " + who + " holds a row of a point outside this sweep: '" +
                          st.rows[r] + "'");
      const std::string pt = "point " + detail::describe_point(spec.points[match]);
      if (owner[match] != s - 1)
        throw shard_error("fdem: overlapping shards: " + who + " holds " + pt +
                          ", which belongs to shard " + std::to_string(owner[match] + 1) + of +
                          " (were the shards run with another count or other points?)");
      if (!rows[match].empty())
        throw shard_error("fdem: overlapping shards: " + who + " holds " + pt + " twice");
      rows[match] = st.rows[r];
    }
  }
  for (std::size_t s = 1; s <= count; ++s) {
    std::size_t missing = 0, total = 0;
    std::string first;
    for (std::size_t k = 0; k < n; ++k) {
      if (owner[k] != s - 1) continue;
      ++total;
      if (rows[k].empty() && missing++ == 0) first = detail::describe_point(spec.points[k]);
    }
    if (missing > 0)
      throw shard_error("fdem: shard " + std::to_string(s) + of + " (" +
                        shard_path(spec.csv_path, {s, count}) +
                        ") is incomplete: " + std::to_string(missing) + " of its " +
                        std::to_string(total) + " points have no row (first: " + first +
                        "); rerun --shard " + std::to_string(s) + "/" + std::to_string(count));
  }
  io::make_directories(detail::parent_directory(spec.csv_path));
  std::string text = format_header(columns) + "\n";
  for (const auto& r : rows)
    text += r + "\n";
  if (!signature.empty()) io::write_file_atomic(spec.csv_path + ".signature", signature + "\n");
  io::write_file_atomic(spec.csv_path, text);
  return n;
}

} // namespace fdem::sweep
