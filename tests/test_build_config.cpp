// Checks of the build itself: Eigen's headers compile under fdem's warning flags (they come in as
// system headers), and FDEM_HAS_OPENMP agrees with the compiler's _OPENMP.
#include <fdem/fdem.hpp>

#include <Eigen/Dense>
#include <catch2/catch.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

#if defined(FDEM_HAS_OPENMP) != defined(_OPENMP)
#error "FDEM_HAS_OPENMP and _OPENMP disagree: fdem::fdem's OpenMP usage requirement is broken"
#endif

TEST_CASE("Eigen is usable through fdem::fdem", "[build]") {
  Eigen::Matrix3d a;
  a << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::Vector3d b(1, 2, 3);
  const Eigen::Vector3d x = a.ldlt().solve(b);
  CHECK((a * x - b).norm() < 1e-12);
}

TEST_CASE("parallel reduction gives the serial result", "[build]") {
  const long n = 100000;
  long sum = 0;
#ifdef _OPENMP
#pragma omp parallel for reduction(+ : sum)
#endif
  for (long i = 1; i <= n; ++i)
    sum += i;
  CHECK(sum == n * (n + 1) / 2);
#ifdef _OPENMP
  CHECK(omp_get_max_threads() >= 1);
#endif
}
