// Progress of a sweep: how many points are done out of how many, the elapsed wall time and an
// estimate of the time left from this run's throughput, as one line of text.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace fdem::sweep {

/// A snapshot of a sweep, taken each time a point finishes.
struct progress {
  std::string name;          ///< the sweep's name (printed in brackets)
  std::size_t done = 0;      ///< points with a row, resumed ones included
  std::size_t total = 0;     ///< points in the sweep
  std::size_t resumed = 0;   ///< points found done in the file when the run started
  std::size_t computed = 0;  ///< points this run has finished (rows appended)
  std::size_t failed = 0;    ///< points whose problem threw (no row; a rerun retries them)
  std::size_t to_run = 0;    ///< points this run set out to compute
  double elapsed = 0.0;      ///< wall seconds since the run started
  std::string last;          ///< the point that just finished, "name=value ..."
  double last_seconds = NAN; ///< its own wall time [s]
  bool last_failed = false;  ///< it threw

  /// Seconds left at this run's throughput (points finished per wall second); NaN before the
  /// first point finishes.
  double seconds_left() const {
    const std::size_t finished = computed + failed;
    if (finished == 0 || elapsed <= 0) return NAN;
    const double left = static_cast<double>(to_run > finished ? to_run - finished : 0);
    return left * elapsed / static_cast<double>(finished);
  }
};

/// "12.3 s" below 100 s, "4 min 05 s" above, "?" for NaN.
inline std::string format_seconds(double s) {
  if (!std::isfinite(s)) return "?";
  char buf[48];
  if (s < 99.95)
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  else
    std::snprintf(buf, sizeof buf, "%ld min %02ld s", static_cast<long>(s) / 60,
                  static_cast<long>(s) % 60);
  return buf;
}

/// One progress line without newline, e.g.
/// "[fig07] 4/11 done (2 resumed), elapsed 12.3 s, left ~25.0 s | alpha_deg=50 in 5.2 s".
inline std::string format_progress(const progress& p) {
  std::string s =
      "[" + p.name + "] " + std::to_string(p.done) + "/" + std::to_string(p.total) + " done";
  if (p.resumed > 0) s += " (" + std::to_string(p.resumed) + " resumed)";
  if (p.failed > 0) s += ", " + std::to_string(p.failed) + " failed";
  s += ", elapsed " + format_seconds(p.elapsed) + ", left ~" + format_seconds(p.seconds_left());
  if (!p.last.empty())
    s += " | " + p.last + (p.last_failed ? " FAILED after " : " in ") +
         format_seconds(p.last_seconds);
  return s;
}

} // namespace fdem::sweep
