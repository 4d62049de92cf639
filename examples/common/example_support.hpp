// Shared plumbing of the paper-reproduction examples: the --out option, CSV files written
// atomically, gnuplot PNGs, and the fdem-versus-paper table. Not part of the library.
#pragma once

#include "fdem/io/atomic_file.hpp"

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
/// settings for smoke tests), `--threads N`.
struct options {
  std::string out;
  bool quick = false;
  int threads = 0;
};

inline options parse(int argc, char** argv, const std::string& name) {
  options o;
  o.out = "results/" + name;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(name + ": " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--out")
      o.out = value();
    else if (a == "--quick")
      o.quick = true;
    else if (a == "--threads")
      o.threads = std::stoi(value());
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: " << name << " [--out DIR] [--quick] [--threads N]\n";
      std::exit(0);
    } else
      throw std::invalid_argument(name + ": unknown option '" + a + "' (try --help)");
  }
  fdem::io::make_directories(o.out);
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
