// Shared plumbing of the paper-reproduction examples: the command line (CLI11), CSV files written
// atomically, gnuplot PNGs, and the fdem-versus-paper table. Not part of the library.
#pragma once

#include "fdem/io/atomic_file.hpp"

#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace example {

/// Command line of every example: `--out DIR` (default results/<name>), `--quick` (coarser
/// settings for smoke tests), `--threads N|auto`.
struct options {
  std::string out;
  bool quick = false;
  int threads = 0; ///< 0 = auto (OpenMP's default: every core)
};

/// The text as a number if all of it is one and it is finite, else NaN.
inline double whole_number(const std::string& text) {
  std::size_t used = 0;
  double v = NAN;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  return !text.empty() && used == text.size() && std::isfinite(v) ? v : NAN;
}

/// A number option's allowed values, as CLI11 validators: the text must be a whole finite
/// number inside the interval, else the message names the value and the interval.
inline CLI::Validator number_in(double lo, double hi, bool lo_open = false, bool hi_open = false,
                                std::string unit = "") {
  std::ostringstream range;
  range.precision(10);
  if (std::isfinite(lo) && std::isfinite(hi))
    range << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  else if (std::isfinite(lo))
    range << (lo_open ? "> " : ">= ") << lo;
  else if (std::isfinite(hi))
    range << (hi_open ? "< " : "<= ") << hi;
  else
    range << "finite";
  if (!unit.empty()) range << " " << unit;
  const std::string allowed = range.str();
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const double v = whole_number(text);
        if (std::isnan(v)) return "'" + text + "' is not a number (must be " + allowed + ")";
        if ((lo_open ? !(v > lo) : !(v >= lo)) || (hi_open ? !(v < hi) : !(v <= hi)))
          return text + " is out of range: must be " + allowed;
        return {};
      },
      "NUMBER " + allowed);
}
inline CLI::Validator positive(std::string unit = "") {
  return number_in(0, INFINITY, true, true, std::move(unit));
}
inline CLI::Validator non_negative(std::string unit = "") {
  return number_in(0, INFINITY, false, true, std::move(unit));
}
/// A comma-separated list of numbers, each as `each` allows.
inline CLI::Validator number_list(const CLI::Validator& each) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        std::stringstream ss(text);
        int n = 0;
        for (std::string t; std::getline(ss, t, ',');) {
          ++n;
          std::string item = t;
          const std::string e = each(item);
          if (!e.empty()) return "list item " + std::to_string(n) + ": " + e;
        }
        if (n == 0 || text.back() == ',') return "'" + text + "' is not a comma-separated list";
        return {};
      },
      "LIST");
}
/// One of the given words.
inline CLI::Validator one_of(std::vector<std::string> words) {
  std::string list;
  for (const auto& w : words)
    list += (list.empty() ? "" : "|") + w;
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        for (const auto& w : words)
          if (text == w) return {};
        return "'" + text + "' is not one of " + list;
      },
      list);
}

/// `--threads`: a count >= 1, or `auto` (every core OpenMP offers); returns 0 for auto.
inline int parse_threads(const std::string& text) { return text == "auto" ? 0 : std::stoi(text); }
inline CLI::Validator thread_count() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text == "auto") return {};
        std::size_t used = 0;
        long v = 0;
        try {
          v = std::stol(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (text.empty() || used != text.size() || v < 1 || v > 4096)
          return "'" + text + "' is not a thread count: give an integer in [1, 4096] or auto";
        return {};
      },
      "N|auto");
}

/// Adds `--out`, `--quick` and `--threads` to `app`, `out` defaulting to results/<name>.
inline void add_common_options(CLI::App& app, options& o, std::string& threads_text,
                               const std::string& name) {
  o.out = "results/" + name;
  app.add_option("--out", o.out, "directory of the results (default results/" + name + ")");
  app.add_flag("--quick", o.quick, "coarser settings, for smoke tests");
  app.add_option("--threads", threads_text, "OpenMP threads: N >= 1, or auto (default: every core)")
      ->check(thread_count());
}

/// Parses argv with `app`: --help prints the usage and exits 0; a bad option prints
/// "name: message" on stderr and exits 2 (nothing written). Then creates the output directory.
inline void parse_app(CLI::App& app, int argc, char** argv, options& o,
                      const std::string& threads_text, const std::string& name) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    std::exit(0);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (try --help)\n";
    std::exit(2);
  }
  o.threads = parse_threads(threads_text);
  fdem::io::make_directories(o.out);
}

/// The common options only.
inline options parse(int argc, char** argv, const std::string& name) {
  CLI::App app(name);
  options o;
  std::string threads = "auto";
  add_common_options(app, o, threads, name);
  parse_app(app, argc, argv, o, threads, name);
  return o;
}

/// A CSV table built in memory and written atomically.
class csv {
public:
  explicit csv(std::string header) : text_(std::move(header) + "\n") {}
  template <class... Cols> void row(const Cols&... cols) {
    std::ostringstream os;
    os << std::setprecision(10);
    bool first = true;
    ((os << (first ? "" : ",") << cols, first = false), ...);
    text_ += os.str() + "\n";
  }
  void write(const std::string& path) const { fdem::io::write_file_atomic(path, text_); }
  const std::string& text() const { return text_; }

private:
  std::string text_;
};

/// Runs a gnuplot script (PNG via pngcairo); a missing gnuplot is reported, not fatal.
inline bool gnuplot(const std::string& script_path, const std::string& script) {
  fdem::io::write_file_atomic(script_path, script);
  const std::string cmd = "gnuplot '" + script_path + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << "warning: gnuplot failed on " << script_path
              << " (install gnuplot-nox for the PNG; the CSV is complete)\n";
    return false;
  }
  return true;
}

/// Prints "quantity | paper | fdem | difference" rows.
struct comparison {
  struct line {
    std::string what;
    std::string paper;
    double fdem;
    double reference;
  };
  std::vector<line> lines;
  void add(std::string what, double paper, double fdem) {
    std::ostringstream os;
    os << paper;
    lines.push_back({std::move(what), os.str(), fdem, paper});
  }
  void add_text(std::string what, std::string paper, double fdem) {
    lines.push_back({std::move(what), std::move(paper), fdem, NAN});
  }
  void print(std::ostream& os = std::cout) const {
    os << std::left << std::setw(44) << "quantity" << std::setw(12) << "paper" << std::setw(12)
       << "fdem"
       << "difference\n";
    for (const auto& l : lines) {
      os << std::left << std::setw(44) << l.what << std::setw(12) << l.paper << std::setw(12)
         << std::setprecision(4) << l.fdem;
      if (std::isfinite(l.reference) && l.reference != 0)
        os << std::showpos << std::setprecision(3) << 100.0 * (l.fdem / l.reference - 1.0) << " %"
           << std::noshowpos;
      os << "\n";
    }
  }
};

/// Wall-clock stopwatch.
struct stopwatch {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

} // namespace example
