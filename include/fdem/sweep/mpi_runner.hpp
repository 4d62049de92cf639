// Sweeps over MPI ranks: rank 0 reads the CSV back, hands the missing points out one at a time,
// the most costly first, to whichever rank asks (a thread of its own computes too), appends each
// finished row and rewrites the file in point order at the end: the same file, byte for byte, as
// a serial run, and a killed job resumes like a serial one. Each rank steps its point on its
// OpenMP threads. Needs MPI: link fdem::mpi (CMake option FDEM_USE_MPI), which defines
// FDEM_HAS_MPI. Only rank 0's main thread calls MPI (MPI_THREAD_FUNNELED).
#pragma once

#ifndef FDEM_HAS_MPI
#error "fdem/sweep/mpi_runner.hpp needs MPI: link fdem::mpi (configure with -DFDEM_USE_MPI=ON)"
#endif

#include "fdem/parallel/openmp.hpp"
#include "fdem/sweep/sweep.hpp"

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace fdem::sweep {

/// True when an MPI launcher started this process (Open MPI's mpirun, MPICH's hydra, PMIx
/// launchers such as srun --mpi=pmix set these variables); a binary started alone stays serial
/// and never calls MPI_Init.
inline bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

/// MPI for the lifetime of the object when a launcher started the process: initialises it
/// (funneled threads) unless someone already did, and finalises what it initialised.
class mpi_session {
public:
  mpi_session() {
    int ready = 0;
    MPI_Initialized(&ready);
    if (!ready && launched_by_mpi()) {
      int provided = MPI_THREAD_SINGLE;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      owner_ = true;
      ready = 1;
    }
    if (ready) {
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
  }
  ~mpi_session() {
    int done = 0;
    MPI_Finalized(&done);
    if (!owner_ || done) return;
    // MPI_Finalize synchronises the ranks and Open MPI busy-polls while it waits: the workers,
    // which end while rank 0 still writes the figure, would each spin a core. Meet idle first.
    MPI_Request req;
    MPI_Ibarrier(MPI_COMM_WORLD, &req);
    for (int flag = 0; !flag;) {
      MPI_Test(&req, &flag, MPI_STATUS_IGNORE);
      if (!flag) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    MPI_Finalize();
  }
  mpi_session(const mpi_session&) = delete;
  mpi_session& operator=(const mpi_session&) = delete;

  int rank() const { return rank_; } ///< 0 without MPI
  int size() const { return size_; } ///< 1 without MPI

private:
  bool owner_ = false;
  int rank_ = 0;
  int size_ = 1;
};

namespace detail {

enum mpi_tag : int { tag_ready = 1, tag_work = 2, tag_stop = 3, tag_result = 4 };

/// Waits for `req` without spinning a core (Open MPI's blocking calls busy-poll, which would take
/// the CPU from the ranks still computing on the same node).
inline void mpi_wait_idle(MPI_Request& req, MPI_Status* status = MPI_STATUS_IGNORE) {
  int flag = 0;
  while (true) {
    MPI_Test(&req, &flag, status);
    if (flag) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

/// Sends `text` from `root` to every rank (non-spinning waits).
inline void mpi_broadcast(std::string& text, int root, MPI_Comm comm) {
  long long n = static_cast<long long>(text.size());
  MPI_Request req;
  MPI_Ibcast(&n, 1, MPI_LONG_LONG, root, comm, &req);
  mpi_wait_idle(req);
  text.resize(static_cast<std::size_t>(n));
  if (n == 0) return;
  MPI_Ibcast(&text[0], static_cast<int>(n), MPI_CHAR, root, comm, &req);
  mpi_wait_idle(req);
}

/// The result of a sweep as text (counts, one line per point, errors) and back.
inline std::string pack_result(const sweep_result& r) {
  std::string s = std::to_string(r.resumed) + " " + std::to_string(r.computed) + " " +
                  std::to_string(r.failed) + " " + std::to_string(r.errors.size()) + "\n";
  for (const auto& row : r.rows)
    s += row + "\n";
  for (const auto& e : r.errors) {
    std::string one = e;
    for (char& c : one)
      if (c == '\n') c = ' ';
    s += one + "\n";
  }
  return s;
}

inline void unpack_result(const std::string& s, sweep_result& r) {
  std::size_t pos = s.find('\n');
  std::size_t nerr = 0;
  {
    std::istringstream head(s.substr(0, pos));
    head >> r.resumed >> r.computed >> r.failed >> nerr;
  }
  auto next_line = [&] {
    const std::size_t begin = pos + 1, end = s.find('\n', begin);
    pos = end;
    return s.substr(begin, end - begin);
  };
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    r.rows[k] = next_line();
    r.cells[k].clear();
    if (!r.rows[k].empty()) parse_row(r.rows[k], r.cells[k]);
  }
  r.errors.clear();
  for (std::size_t e = 0; e < nerr; ++e)
    r.errors.push_back(next_line());
}

} // namespace detail

/// run_sweep over the ranks of `comm` (collective: every rank calls it with the same spec and
/// options and gets the same result). Without MPI initialised, or on one rank, it is run_sweep.
/// Points run one at a time per rank, inside on `opt.threads` threads (`opt.mode` is not used);
/// keep_going, limit, the log and the file are rank 0's.
inline sweep_result run_sweep_mpi(const sweep_spec& spec, const problem& f,
                                  const sweep_options& opt = {}, MPI_Comm comm = MPI_COMM_WORLD) {
  int ready = 0;
  MPI_Initialized(&ready);
  int size = 1, rank = 0;
  if (ready) {
    MPI_Comm_size(comm, &size);
    MPI_Comm_rank(comm, &rank);
  }
  if (size == 1) return run_sweep(spec, f, opt);
  detail::validate_run(spec, opt);
  fdem::detail::require(static_cast<bool>(f), "sweep problem", "empty", "must be callable");
  const auto t0 = std::chrono::steady_clock::now();
  const auto now = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const int threads = opt.threads > 0 ? opt.threads : parallel::max_threads();
  sweep_result res;
  res.columns = spec.columns();
  res.rows.assign(spec.points.size(), {});
  res.cells.assign(spec.points.size(), {});
  res.mode = parallelism::inside_points;
  res.threads = threads;

  // Rank 0 reads the file back; a failure there (an unwritable directory...) reaches every rank.
  std::vector<std::size_t> pending;
  std::string setup_error;
  std::optional<io::file_lock> lock; // rank 0 writes the CSV: it holds the lock for the sweep
  if (rank == 0) {
    try {
      io::make_directories(detail::parent_directory(spec.csv_path));
      lock.emplace(spec.csv_path + ".lock", "the sweep CSV '" + spec.csv_path + "'");
      pending = detail::resume(spec, opt, res);
    } catch (const std::exception& e) {
      setup_error = std::string("fdem: rank 0 could not prepare the sweep: ") + e.what();
    }
  }
  detail::mpi_broadcast(setup_error, 0, comm);
  if (!setup_error.empty()) throw std::runtime_error(setup_error);

  if (rank != 0) {
    parallel::set_threads(threads);
    MPI_Send(nullptr, 0, MPI_CHAR, 0, detail::tag_ready, comm);
    while (true) {
      unsigned long long k = 0;
      MPI_Status st;
      MPI_Request req; // not MPI_Recv: it would spin while rank 0 records the last row
      MPI_Irecv(&k, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_ANY_TAG, comm, &req);
      detail::mpi_wait_idle(req, &st);
      if (st.MPI_TAG == detail::tag_stop) break;
      const double t_point = now();
      std::string error;
      const std::string row =
          detail::compute_row(spec, f, static_cast<std::size_t>(k), threads, opt.precision, error);
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%.17g", now() - t_point);
      std::string msg = std::to_string(k) + "\n" + seconds + "\n" + (error.empty() ? "1" : "0") +
                        "\n" + (error.empty() ? row : error);
      MPI_Send(msg.data(), static_cast<int>(msg.size()), MPI_CHAR, 0, detail::tag_result, comm);
    }
  } else {
    const std::size_t to_run =
        opt.limit > 0 && opt.limit < pending.size() ? opt.limit : pending.size();
    detail::sweep_recorder rec(spec, opt, res, to_run,
                               "over " + std::to_string(size) + " ranks (costliest first), " +
                                   std::to_string(threads) + " thread(s) inside each point");
    std::mutex lock; // guards next_pending, stop and rec
    std::size_t next_pending = 0;
    bool stop = false;
    auto take = [&](std::size_t& k) {
      std::lock_guard<std::mutex> g(lock);
      if (stop || next_pending >= to_run) return false;
      k = pending[next_pending++];
      return true;
    };
    auto record = [&](std::size_t k, const std::string& row, const std::string& error,
                      double seconds) {
      std::lock_guard<std::mutex> g(lock);
      if (!rec.record(k, row, error, now(), seconds)) stop = true;
    };
    // Rank 0 computes too, on a thread of its own, while its main thread serves the others.
    std::thread local([&] {
      parallel::set_threads(threads);
      std::size_t k = 0;
      while (take(k)) {
        const double t_point = now();
        std::string error;
        const std::string row = detail::compute_row(spec, f, k, threads, opt.precision, error);
        record(k, row, error, now() - t_point);
      }
    });
    int serving = size - 1;
    std::string buf;
    while (serving > 0) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, &st);
      if (!flag) {
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        continue;
      }
      int count = 0;
      MPI_Get_count(&st, MPI_CHAR, &count);
      buf.assign(static_cast<std::size_t>(count), '\0');
      MPI_Recv(count > 0 ? &buf[0] : nullptr, count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, comm,
               MPI_STATUS_IGNORE);
      if (st.MPI_TAG == detail::tag_result) {
        const std::size_t a = buf.find('\n'), b = buf.find('\n', a + 1), c = buf.find('\n', b + 1);
        const auto k = static_cast<std::size_t>(std::stoull(buf.substr(0, a)));
        const double seconds = std::strtod(buf.substr(a + 1, b - a - 1).c_str(), nullptr);
        const bool ok = buf.substr(b + 1, c - b - 1) == "1";
        const std::string text = buf.substr(c + 1);
        record(k, ok ? text : std::string{}, ok ? std::string{} : text, seconds);
      }
      std::size_t k = 0;
      if (take(k)) {
        const auto kk = static_cast<unsigned long long>(k);
        MPI_Send(&kk, 1, MPI_UNSIGNED_LONG_LONG, st.MPI_SOURCE, detail::tag_work, comm);
      } else {
        const unsigned long long none = 0;
        MPI_Send(&none, 1, MPI_UNSIGNED_LONG_LONG, st.MPI_SOURCE, detail::tag_stop, comm);
        --serving;
      }
    }
    local.join();
    rec.finish(now(), to_run);
  }

  std::string packed = rank == 0 ? detail::pack_result(res) : std::string{};
  detail::mpi_broadcast(packed, 0, comm);
  if (rank != 0) detail::unpack_result(packed, res);
  res.remaining = 0;
  for (std::size_t k = 0; k < res.rows.size(); ++k)
    if (!res.done(k)) ++res.remaining;
  res.complete = res.remaining == 0;
  res.wall_seconds = now();
  return res;
}

} // namespace fdem::sweep
