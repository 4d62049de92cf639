// Load test: the memory one block and one contact cost, and a large 3D lattice stepping under
// gravity for a fixed time while its resident memory is sampled (it must not grow: no step
// allocates). Run by scripts/load_soak.sh; the figures are in docs/PERFORMANCE.md.
//   load_soak [--blocks N] [--minutes M] [--sample S] [--csv PATH]
// N is the target block count of the soak model (a cubic lattice n x n x n/2), M its stepping
// time, S the seconds between memory samples.
#include "bench_common.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <malloc.h>
#include <string>
#include <unistd.h>

namespace {

/// Resident memory of this process [bytes] (/proc/self/statm).
double resident_bytes() {
  std::ifstream in("/proc/self/statm");
  double pages = 0, resident = 0;
  in >> pages >> resident;
  return resident * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

/// Bytes allocated from the heap and by mmap (glibc's mallinfo2): exact, unlike the resident
/// size, which keeps freed heap pages.
double allocated_bytes() {
  const struct mallinfo2 mi = ::mallinfo2();
  return static_cast<double>(mi.uordblks + mi.hblkhd);
}

/// Bytes a lattice model allocates (built, lists and state), its blocks and contacts.
struct footprint {
  double bytes;
  int blocks, contacts;
};
footprint measure(int nx, int ny, int nz) {
  const double before = allocated_bytes();
  auto m = fdem_bench::make_lattice<fdem::space_3d, double>(nx, ny, nz, false);
  // One step allocates what the stepper keeps (its per-block diagnostics).
  fdem::dynamic_relaxation<> st;
  st.do_steps(*m, 1e-5, 1, fdem::no_hook{}, true);
  return {allocated_bytes() - before, m->num_blocks(), m->num_contacts()};
}

} // namespace

int main(int argc, char** argv) {
  double target = 1e6, minutes = 10, sample = 10;
  std::string csv = "results/load/soak.csv";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* v = argv[i + 1];
    if (key == "--blocks")
      target = std::atof(v);
    else if (key == "--minutes")
      minutes = std::atof(v);
    else if (key == "--sample")
      sample = std::atof(v);
    else if (key == "--csv")
      csv = v;
    else {
      std::fprintf(stderr, "load_soak: unknown option '%s'\n", key.c_str());
      return 2;
    }
  }
  if (!(target >= 1000 && minutes > 0 && sample > 0)) {
    std::fprintf(stderr, "load_soak: --blocks >= 1000, --minutes > 0 and --sample > 0 needed\n");
    return 2;
  }
  // Memory per block and per contact from two lattices of ~100k blocks with different contacts
  // per block: a cube (~3 per block) and a one-cell slab (~2 per block); bytes = a B + b C.
  const footprint cube = measure(46, 46, 46), slab = measure(1, 316, 316);
  const double det = static_cast<double>(cube.blocks) * slab.contacts -
                     static_cast<double>(slab.blocks) * cube.contacts;
  const double per_block = (cube.bytes * slab.contacts - slab.bytes * cube.contacts) / det;
  const double per_contact = (static_cast<double>(cube.blocks) * slab.bytes -
                              static_cast<double>(slab.blocks) * cube.bytes) /
                             det;
  std::printf("calibration: cube %d blocks %d contacts %.1f MiB; slab %d blocks %d contacts "
              "%.1f MiB\n",
              cube.blocks, cube.contacts, cube.bytes / 1048576, slab.blocks, slab.contacts,
              slab.bytes / 1048576);
  std::printf("memory: %.0f bytes per block + %.0f bytes per contact\n", per_block, per_contact);

  const int n = static_cast<int>(std::ceil(std::cbrt(2 * target)));
  const double r0 = resident_bytes(), a0 = allocated_bytes();
  const auto t_build = std::chrono::steady_clock::now();
  auto m = fdem_bench::make_lattice<fdem::space_3d, double>(n, n, n / 2, false);
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build).count();
  fdem::dynamic_relaxation<> st;
  const double dt = 0.8 * m->stable_time_step(1.0);
  st.do_steps(*m, dt, 1, fdem::no_hook{}, true);
  const double r_model = resident_bytes() - r0, a_model = allocated_bytes() - a0;
  std::printf("soak model: %d x %d x %d lattice, %d blocks, %d contacts, %.2f GiB allocated, "
              "%.2f GiB resident (%.0f bytes per block all in), built in %.1f s, %d threads\n",
              n, n, n / 2, m->num_blocks(), m->num_contacts(), a_model / 1073741824.0,
              r_model / 1073741824.0, a_model / m->num_blocks(), build_s,
              fdem::parallel::max_threads());
  std::fflush(stdout);

  fdem::io::make_directories(
      csv.substr(0, csv.rfind('/') == std::string::npos ? 0 : csv.rfind('/')));
  std::string rows = "seconds,steps,steps_per_second,resident_mib,allocated_mib\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  long steps = 0, last_steps = 0;
  double last_t = 0, next = sample, first_rss = -1, peak = 0, lowest = 1e300;
  while (elapsed() < minutes * 60) {
    st.do_steps(*m, dt, 50, fdem::no_hook{}, true);
    steps += 50;
    const double t = elapsed();
    if (t >= next) {
      const double rss = resident_bytes();
      if (first_rss < 0) first_rss = rss;
      peak = std::max(peak, rss);
      lowest = std::min(lowest, rss);
      const double rate = static_cast<double>(steps - last_steps) / (t - last_t);
      char line[160];
      std::snprintf(line, sizeof line, "%.1f,%ld,%.2f,%.2f,%.2f\n", t, steps, rate, rss / 1048576,
                    allocated_bytes() / 1048576);
      rows += line;
      std::printf("%s", line);
      std::fflush(stdout);
      last_steps = steps;
      last_t = t;
      next += sample;
    }
  }
  fdem::io::write_file_atomic(csv, rows);
  const double total = elapsed();
  std::printf("soak: %ld steps in %.0f s (%.2f steps/s, %.3g block-steps/s); resident memory "
              "first sample %.1f MiB, lowest %.1f, highest %.1f (growth %.3f MiB)\n",
              steps, total, steps / total, steps / total * m->num_blocks(), first_rss / 1048576,
              lowest / 1048576, peak / 1048576, (peak - first_rss) / 1048576);
  const auto e = m->energy();
  if (!std::isfinite(e.total())) {
    std::printf("soak: the energy is not finite\n");
    return 1;
  }
  return 0;
}
