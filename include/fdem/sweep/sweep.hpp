// Parameter sweeps: many independent problems (points), each a set of named parameters that a
// problem function turns into one result row. Points run in parallel across problems (each
// model stepping on one thread) or one after the other with every thread inside each model.
// Each finished point is appended to the CSV as one whole row, so a killed run loses no finished
// point; a rerun skips the points already in the file; a completed sweep is rewritten in point
// order, so the file does not depend on the thread count or on the order points finished in.
#pragma once

#include "fdem/detail/require.hpp"
#include "fdem/io/atomic_file.hpp"
#include "fdem/io/file_lock.hpp"
#include "fdem/parallel/openmp.hpp"
#include "fdem/parallel/run_across.hpp"
#include "fdem/sweep/point.hpp"
#include "fdem/sweep/progress.hpp"
#include "fdem/sweep/result_file.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace fdem::sweep {

/// Where the threads go: across points (one point per thread, each stepping serially), inside
/// points (points one after the other, each stepping on every thread), or chosen per run.
enum class parallelism { automatic, across_points, inside_points };

inline const char* to_string(parallelism p) {
  switch (p) {
  case parallelism::across_points:
    return "across";
  case parallelism::inside_points:
    return "inside";
  default:
    return "auto";
  }
}

/// "auto", "across" or "inside"; throws invalid_parameter otherwise.
inline parallelism parse_parallelism(const std::string& s) {
  if (s == "auto") return parallelism::automatic;
  if (s == "across") return parallelism::across_points;
  if (s == "inside") return parallelism::inside_points;
  fdem::detail::require(false, "sweep parallelism", s, "must be auto, across or inside");
  return parallelism::automatic;
}

/// The automatic choice: across points when there are at least as many points to run as
/// threads, else inside (a lone point can use threads only inside). Across points costs no more
/// CPU than a serial run; inside, a ~1000-block plane-strain model pays two barriers a step
/// (+38 % CPU on 2 cores, 8x when the other core is busy): docs/REPRODUCTION.md, Figs. 7-12.
inline parallelism choose_parallelism(parallelism requested, std::size_t to_run, int threads) {
  if (requested != parallelism::automatic) return requested;
  return threads > 1 && to_run >= static_cast<std::size_t>(threads) ? parallelism::across_points
                                                                    : parallelism::inside_points;
}

/// What a problem function is told about the run of its point.
struct point_context {
  std::size_t index = 0; ///< the point's position in the sweep
  int threads = 1;       ///< threads the point may use inside (1 when running across points)
};

/// A problem: one point in, one result cell per result column out. It must be deterministic and
/// must not depend on `point_context::threads` (fdem's stepper is bitwise thread-count
/// independent); it may throw, which leaves the point without a row for a rerun to retry.
using problem = std::function<std::vector<double>(const point&, const point_context&)>;

/// A sweep: its name (for progress lines), its CSV, its points and the result column names.
/// The CSV's columns are the points' parameter names followed by the result columns.
struct sweep_spec {
  std::string name;
  std::string csv_path;
  std::vector<point> points;
  std::vector<std::string> result_columns;

  std::vector<std::string> key_columns() const {
    return points.empty() ? std::vector<std::string>{} : points.front().names();
  }
  std::vector<std::string> columns() const {
    auto c = key_columns();
    c.insert(c.end(), result_columns.begin(), result_columns.end());
    return c;
  }
  /// Throws invalid_parameter for no points, points with other parameter names, duplicate
  /// points or column names, or names that would break the CSV.
  void validate() const {
    fdem::detail::require(!csv_path.empty(), "sweep csv_path", "''", "must not be empty");
    fdem::detail::require(!points.empty(), "sweep points", 0, "must not be empty");
    const auto keys = key_columns();
    fdem::detail::require(!keys.empty(), "sweep point parameters", 0, "must not be empty");
    const auto cols = columns();
    for (std::size_t i = 0; i < cols.size(); ++i) {
      fdem::detail::require(!cols[i].empty() &&
                                cols[i].find_first_of(",\n\r\"") == std::string::npos,
                            "sweep column name", "'" + cols[i] + "'",
                            "must be non-empty without commas, quotes or newlines");
      for (std::size_t j = 0; j < i; ++j)
        fdem::detail::require(cols[i] != cols[j], "sweep column name", cols[i], "appears twice");
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      fdem::detail::require(points[k].names() == keys, "sweep point", k,
                            "has other parameter names than the first point");
      for (std::size_t j = 0; j < k; ++j) {
        bool same = true;
        for (std::size_t i = 0; i < keys.size() && same; ++i)
          same = same_key(points[k].params[i].value, points[j].params[i].value);
        fdem::detail::require(!same, "sweep point", k, "repeats an earlier point");
      }
    }
  }
};

/// How a sweep runs.
struct sweep_options {
  parallelism mode = parallelism::automatic;
  int threads = 0;       ///< 0 = parallel::max_threads()
  std::size_t limit = 0; ///< compute at most this many points in this run (0 = all)
  /// Called after each finished point (with the lock held); false = start no further point
  /// (points already running finish and keep their rows).
  std::function<bool(const progress&)> keep_going;
  std::ostream* log = &std::cerr; ///< progress lines (nullptr = quiet)
  bool carriage_return = false;   ///< one `\r`-updated line instead of one line per point
  /// The settings that change results (resolution, step...). A file written under another
  /// signature (kept beside it in `<csv>.signature`) is moved to `<csv>.stale`, not resumed.
  std::string signature;
  bool fresh = false; ///< do not resume: move an existing file to `<csv>.stale`
  /// Optional relative cost of a point: points start in decreasing cost (longest first keeps
  /// the last thread from finishing alone); the file's final order is the point order anyway.
  std::function<double(const point&)> cost;
  int precision = 10; ///< significant digits of the cells
};

/// What a sweep run did; `rows[k]` / `cells[k]` belong to point k (empty when not done).
struct sweep_result {
  std::vector<std::string> columns;
  std::vector<std::string> rows;
  std::vector<std::vector<double>> cells;
  std::size_t resumed = 0;   ///< rows found in the file
  std::size_t computed = 0;  ///< rows this run appended
  std::size_t failed = 0;    ///< points whose problem threw in this run
  std::size_t remaining = 0; ///< points still without a row
  bool complete = false;     ///< every point has a row (the file is then in point order)
  parallelism mode = parallelism::inside_points; ///< what this run used
  int threads = 1;
  double wall_seconds = 0.0;
  std::vector<std::string> errors; ///< one per failed point: the point and what() it threw
  std::vector<std::string> notes;  ///< what resuming found: half rows, stale files, odd rows

  bool done(std::size_t k) const { return !rows.at(k).empty(); }
  /// Cell `column` of point k; throws when the point has no row or the column does not exist.
  double value(std::size_t k, const std::string& column) const {
    fdem::detail::require(done(k), "sweep point", k, "has no row");
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == column) return cells[k][i];
    fdem::detail::require(false, "sweep column", column, "does not exist");
    return 0.0;
  }
};

namespace detail {

inline std::string describe_point(const point& p) {
  std::string s;
  for (const auto& q : p.params)
    s += (s.empty() ? "" : " ") + q.name + "=" + format_cell(q.value);
  return s;
}

inline std::string read_text(const std::string& path, bool& exists) {
  std::ifstream in(path, std::ios::binary);
  exists = static_cast<bool>(in);
  if (!exists) return {};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void set_aside(const std::string& path, std::vector<std::string>& notes, const char* why) {
  const std::string stale = path + ".stale";
  if (std::rename(path.c_str(), stale.c_str()) != 0)
    throw io::io_error(io::errno_text("rename to " + stale, path));
  notes.push_back(std::string(why) + ": moved " + path + " to " + stale + ", starting afresh");
}

inline std::string parent_directory(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string{} : path.substr(0, slash);
}

} // namespace detail

namespace detail {

/// The point whose keys lead `cells` (same_key), or points.size() when none does.
inline std::size_t find_point(const sweep_spec& spec, const std::vector<double>& cells) {
  const std::size_t n = spec.points.size(), nkeys = spec.key_columns().size();
  for (std::size_t k = 0; k < n; ++k) {
    bool same = cells.size() >= nkeys;
    for (std::size_t i = 0; i < nkeys && same; ++i)
      same = same_key(cells[i], spec.points[k].params[i].value);
    if (same) return k;
  }
  return n;
}

/// The options' checks shared by every runner.
inline void validate_run(const sweep_spec& spec, const sweep_options& opt) {
  spec.validate();
  fdem::detail::require(opt.precision >= 6 && opt.precision <= 17, "sweep precision", opt.precision,
                        "must be in [6, 17]");
  fdem::detail::require(opt.threads >= 0, "sweep_options.threads", opt.threads,
                        "must be >= 0 (0 = parallel::max_threads())");
}

/// One process per CSV: a second sweep on the same file is refused, not interleaved. Held by the
/// process that writes the CSV for the whole sweep (taken before resume()).
inline io::file_lock lock_result_file(const sweep_spec& spec) {
  io::make_directories(parent_directory(spec.csv_path));
  return io::file_lock(spec.csv_path + ".lock", "the sweep CSV '" + spec.csv_path + "'");
}

/// Reads the CSV of `spec` back (setting aside a stale or foreign one, rewriting one with half or
/// bad rows), fills `res` with the rows found, and returns the points still to run, the most
/// costly first when `opt.cost` is set.
inline std::vector<std::size_t> resume(const sweep_spec& spec, const sweep_options& opt,
                                       sweep_result& res) {
  const std::size_t n = spec.points.size();
  res.columns = spec.columns();
  res.rows.assign(n, {});
  res.cells.assign(n, {});
  const std::string header = format_header(res.columns);
  const std::string& path = spec.csv_path;
  io::make_directories(parent_directory(path));

  // Resume: decide whether the file belongs to this sweep, then match its rows to points.
  const std::string sig_path = path + ".signature";
  bool exists = false;
  read_text(path, exists);
  if (exists && opt.fresh) {
    set_aside(path, res.notes, "--fresh");
  } else if (exists && !opt.signature.empty()) {
    bool sig_exists = false;
    const std::string old = read_text(sig_path, sig_exists);
    if (!sig_exists || old != opt.signature + "\n")
      set_aside(path, res.notes, "the file was written with other settings");
  }
  if (!opt.signature.empty()) io::write_file_atomic(sig_path, opt.signature + "\n");
  auto st = read_result_file(path, res.columns);
  if (st.exists && !st.header_matches) {
    set_aside(path, res.notes, ("its header is '" + st.header + "'").c_str());
    st = result_file_state{};
  }
  std::size_t foreign = 0, duplicates = 0;
  for (std::size_t r = 0; r < st.rows.size(); ++r) {
    const std::size_t match = find_point(spec, st.cells[r]);
    if (match == n) {
      ++foreign;
    } else if (res.done(match)) {
      ++duplicates;
    } else {
      res.rows[match] = st.rows[r];
      res.cells[match] = st.cells[r];
      ++res.resumed;
    }
  }
  if (!st.half_row.empty())
    res.notes.push_back("ignored a half row (no newline) at the end of " + path + ": '" +
                        st.half_row + "'");
  for (const auto& b : st.bad_rows)
    res.notes.push_back("ignored a row that does not parse in " + path + ": '" + b + "'");
  if (foreign > 0)
    res.notes.push_back(std::to_string(foreign) + " row(s) of points outside this sweep in " +
                        path + " (dropped when the sweep completes)");
  if (duplicates > 0)
    res.notes.push_back(std::to_string(duplicates) + " duplicate row(s) in " + path +
                        " (the first is kept)");
  if (!st.half_row.empty() || !st.bad_rows.empty()) {
    // Appending after a half row would glue the next row onto it: rewrite the good rows first.
    std::string text = header + "\n";
    for (const auto& r : st.rows)
      text += r + "\n";
    io::write_file_atomic(path, text);
  }

  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < n; ++k)
    if (!res.done(k)) pending.push_back(k);
  if (opt.cost) {
    std::vector<double> c(n, 0.0);
    for (std::size_t k : pending) {
      c[k] = opt.cost(spec.points[k]);
      // A NaN would break the sort's strict weak ordering (undefined behaviour).
      fdem::detail::require(
          std::isfinite(c[k]),
          ("sweep_options.cost of point " + describe_point(spec.points[k])).c_str(), c[k],
          "must be finite");
    }
    std::stable_sort(pending.begin(), pending.end(),
                     [&](std::size_t a, std::size_t b) { return c[a] > c[b]; });
  }
  return pending;
}

/// The result row of point `p` as the file's text: its keys, then `out` (checked against the
/// result column count).
inline std::string make_row(const sweep_spec& spec, const point& p, const std::vector<double>& out,
                            int precision) {
  fdem::detail::require(out.size() == spec.result_columns.size(), "sweep problem result size",
                        out.size(), "must equal the number of result columns");
  std::vector<double> all;
  for (const auto& q : p.params)
    all.push_back(q.value);
  all.insert(all.end(), out.begin(), out.end());
  return format_row(all, precision);
}

/// Runs the problem on point k: its row, or the error it threw (row empty).
inline std::string compute_row(const sweep_spec& spec, const problem& f, std::size_t k, int threads,
                               int precision, std::string& error) {
  try {
    return make_row(spec, spec.points[k], f(spec.points[k], point_context{k, threads}), precision);
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "unknown exception";
  }
  return {};
}

/// Progress lines of one run: one line per event, or one `\r`-updated line.
struct sweep_log {
  const sweep_options& opt;
  void say(const std::string& line, bool transient) const {
    if (!opt.log) return;
    if (opt.carriage_return && transient)
      *opt.log << "\r" << line << "   " << std::flush;
    else
      *opt.log << (opt.carriage_return ? "\r" : "") << line << "\n" << std::flush;
  }
};

/// The bookkeeping of finished points (one caller at a time): appends the row, updates the
/// result and the progress, logs, and asks keep_going; returns false once the run should stop.
struct sweep_recorder {
  const sweep_spec& spec;
  const sweep_options& opt;
  sweep_result& res;
  progress pr;
  std::string header;
  sweep_log log;

  sweep_recorder(const sweep_spec& s, const sweep_options& o, sweep_result& r, std::size_t to_run,
                 const std::string& where)
      : spec(s), opt(o), res(r), header(format_header(r.columns)), log{o} {
    pr.name = spec.name.empty() ? spec.csv_path : spec.name;
    pr.total = spec.points.size();
    pr.done = res.resumed;
    pr.resumed = res.resumed;
    pr.to_run = to_run;
    for (const auto& note : res.notes)
      log.say("[" + pr.name + "] note: " + note, false);
    log.say("[" + pr.name + "] " + std::to_string(pr.total) +
                " points: " + std::to_string(res.resumed) + " already in " + spec.csv_path + ", " +
                std::to_string(to_run) + " to run " + where,
            false);
  }

  bool record(std::size_t k, const std::string& row, std::string error, double elapsed,
              double point_seconds) {
    const point& p = spec.points[k];
    if (error.empty()) {
      try {
        io::append_line(spec.csv_path, row, header);
        res.rows[k] = row;
        parse_row(row, res.cells[k]); // the file's text is the result: resumed and fresh agree
        ++res.computed;
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    if (!error.empty()) {
      ++res.failed;
      res.errors.push_back(describe_point(p) + ": " + error);
    }
    pr.done = res.resumed + res.computed;
    pr.computed = res.computed;
    pr.failed = res.failed;
    pr.elapsed = elapsed;
    pr.last = describe_point(p);
    pr.last_seconds = point_seconds;
    pr.last_failed = !error.empty();
    log.say(format_progress(pr), true);
    if (!error.empty()) log.say("[" + pr.name + "] error: " + res.errors.back(), false);
    if (!opt.keep_going) return true;
    try {
      return opt.keep_going(pr);
    } catch (...) {
      return false;
    }
  }

  /// Counts what is missing and, when nothing is, rewrites the file in point order.
  void finish(double wall_seconds, std::size_t to_run) {
    res.remaining = 0;
    for (std::size_t k = 0; k < res.rows.size(); ++k)
      if (!res.done(k)) ++res.remaining;
    res.complete = res.remaining == 0;
    if (res.complete) {
      std::string text = header + "\n";
      for (const auto& r : res.rows)
        text += r + "\n";
      io::write_file_atomic(spec.csv_path, text);
    }
    res.wall_seconds = wall_seconds;
    if (opt.carriage_return && opt.log && to_run > 0) *opt.log << "\n";
    const std::size_t n = res.rows.size();
    log.say("[" + pr.name + "] " +
                (res.complete ? "complete: " + std::to_string(n) + " points, " + spec.csv_path +
                                    " rewritten in point order"
                              : "stopped: " + std::to_string(res.remaining) + " of " +
                                    std::to_string(n) + " points still to run (rerun to resume)") +
                ", " + std::to_string(res.computed) + " computed in " +
                format_seconds(res.wall_seconds),
            false);
  }
};

} // namespace detail

/// Runs every point of `spec` that its CSV does not hold yet, appending one row per finished
/// point, and rewrites the CSV in point order once every point has a row.
inline sweep_result run_sweep(const sweep_spec& spec, const problem& f,
                              const sweep_options& opt = {}) {
  detail::validate_run(spec, opt);
  fdem::detail::require(static_cast<bool>(f), "sweep problem", "empty", "must be callable");
  const auto t0 = std::chrono::steady_clock::now();
  const auto now = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  sweep_result res;
  const io::file_lock lock = detail::lock_result_file(spec);
  const std::vector<std::size_t> pending = detail::resume(spec, opt, res);
  const std::size_t to_run =
      opt.limit > 0 && opt.limit < pending.size() ? opt.limit : pending.size();
  res.threads = opt.threads > 0 ? opt.threads : parallel::max_threads();
  res.mode = choose_parallelism(opt.mode, to_run, res.threads);
  detail::sweep_recorder rec(
      spec, opt, res, to_run,
      (res.mode == parallelism::across_points ? "across points" : "inside each point") +
          std::string(" on ") + std::to_string(res.threads) + " thread(s)");

  std::atomic<bool> stop{false};
  std::atomic<std::size_t> started{0};
  std::mutex record_lock;
  // One point: compute outside the lock, then append its row and report under the lock.
  auto run_one = [&](std::size_t k, int inner_threads) {
    if (stop.load() || started.fetch_add(1) >= to_run) return;
    const double t_point = now();
    std::string error;
    const std::string row = detail::compute_row(spec, f, k, inner_threads, opt.precision, error);
    {
      const std::lock_guard<std::mutex> g(record_lock);
      const double t = now();
      if (!rec.record(k, row, error, t, t - t_point)) stop.store(true);
    }
  };

  const long npend = static_cast<long>(pending.size());
  if (res.mode == parallelism::across_points) {
    // One point per thread; the last points running get the cores of threads with none left.
    parallel::run_across(pending.size(), res.threads,
                         [&](std::size_t q) { run_one(pending[q], 1); });
  } else {
    const int before = parallel::max_threads();
    parallel::set_threads(res.threads);
    for (long q = 0; q < npend; ++q)
      run_one(pending[static_cast<std::size_t>(q)], res.threads);
    parallel::set_threads(before);
  }
  rec.finish(now(), to_run);
  return res;
}

} // namespace fdem::sweep
