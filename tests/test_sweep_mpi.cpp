// Sweeps over MPI: sweep_probe run serially and under `mpirun -np 2` (Open MPI, oversubscribed
// and as root, as CI runs) writes the same file byte for byte, synthetic points and tiny real
// slopes alike; a job whose rank 0 is killed mid-run resumes to that same file.
#include "sweep_test_support.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

using namespace sweep_test;

namespace {

/// Runs the probe with `args`: alone (no launcher: the serial path) or under mpirun with `ranks`
/// ranks; returns its exit status (-1 when it did not exit normally).
int probe(int ranks, const std::string& args) {
  // Under the ci preset's sanitizers: no leak check of the probe. Open MPI dlcloses its components
  // in MPI_Finalize, so their start-up allocations (never freed) are reported from an unknown
  // module that no LeakSanitizer suppression can name; ASan and UBSan still check every access.
  std::string cmd = "ASAN_OPTIONS=\"${ASAN_OPTIONS}:detect_leaks=0\" ";
  if (ranks > 0)
    cmd += std::string(FDEM_TEST_MPIEXEC) + " --oversubscribe --allow-run-as-root --bind-to none" +
           " --mca btl_vader_single_copy_mechanism none -np " + std::to_string(ranks) + " ";
  cmd += std::string(FDEM_TEST_PROBE) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace

TEST_CASE("mpirun -np 2 writes the serial file byte for byte (synthetic points)") {
  temp_dir dir("synthetic");
  REQUIRE(probe(0, "--csv " + dir.file("serial.csv")) == 0);
  REQUIRE(probe(2, "--csv " + dir.file("two.csv")) == 0);
  REQUIRE(probe(1, "--csv " + dir.file("one.csv")) == 0);
  const std::string serial = read(dir.file("serial.csv"));
  CHECK(lines(serial) == 1 + 4 * 11); // header + every point of the 4 x 11 grid
  CHECK(read(dir.file("two.csv")) == serial);
  CHECK(read(dir.file("one.csv")) == serial);
}

TEST_CASE("mpirun -np 2 writes the serial file byte for byte (tiny real slopes)") {
  temp_dir dir("slope");
  REQUIRE(probe(0, "--mode slope --csv " + dir.file("serial.csv")) == 0);
  REQUIRE(probe(2, "--mode slope --csv " + dir.file("two.csv")) == 0);
  const std::string serial = read(dir.file("serial.csv"));
  CHECK(lines(serial) == 1 + 4);
  CHECK(read(dir.file("two.csv")) == serial);
}

TEST_CASE("a killed MPI sweep resumes to the serial file") {
  temp_dir dir("killed");
  REQUIRE(probe(0, "--csv " + dir.file("serial.csv")) == 0);
  const std::string serial = read(dir.file("serial.csv"));
  // Rank 0 SIGKILLs itself after 10 rows of its run; mpirun then ends the job with an error.
  CHECK(probe(2, "--kill-after 10 --csv " + dir.file("mpi.csv")) != 0);
  const std::string partial = read(dir.file("mpi.csv"));
  // Every appended row is whole: 10 rows, or one more a rank finished in the same instant.
  CHECK(lines(partial) >= 1 + 10);
  CHECK(lines(partial) < lines(serial));
  CHECK(partial.back() == '\n');
  REQUIRE(probe(2, "--csv " + dir.file("mpi.csv")) == 0);
  CHECK(read(dir.file("mpi.csv")) == serial);
}
