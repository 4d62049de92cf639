// Counter-based random numbers: draw k of realisation i under a seed is a pure function of
// (seed, i, k) (SplitMix64 of the three), so a Monte Carlo gives the same realisations whatever
// ranks, threads or order compute them. Standard normals come from the inverse CDF (Wichura's
// AS241, relative error ~1e-16), not std::normal_distribution, whose output is
// implementation-defined; only std::log, std::sqrt and std::erfc enter, so results are portable
// up to the libm's last bits.
#pragma once

#include <cmath>
#include <cstdint>

namespace fdem::stochastic {

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijection of 64-bit words whose outputs
/// pass BigCrush for consecutive inputs.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Uniform on (0, 1), never 0 or 1: draw `k` of realisation `index` under `seed` (53 bits,
/// centred in their 2^-53 cell).
inline double uniform01(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
  const std::uint64_t x = splitmix64(splitmix64(splitmix64(seed) ^ index) ^ k);
  return (static_cast<double>(x >> 11) + 0.5) * 0x1.0p-53;
}

/// The standard normal CDF Phi(x).
inline double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// The standard normal density phi(x).
inline double normal_pdf(double x) {
  return std::exp(-0.5 * x * x) / std::sqrt(2.0 * 3.14159265358979323846);
}

/// Phi^{-1}(p) for p in (0, 1): Wichura (1988), Algorithm AS241 PPND16.
inline double normal_quantile(double p) {
  const double q = p - 0.5;
  if (std::abs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q *
           (((((((2509.0809287301226727 * r + 33430.575583588128105) * r + 67265.770927008700853) *
                    r +
                45921.953931549871457) *
                   r +
               13731.693765509461125) *
                  r +
              1971.5909503065514427) *
                 r +
             133.14166789178437745) *
                r +
            3.387132872796366608) /
           (((((((5226.495278852545925 * r + 28729.085735721942674) * r + 39307.89580009271061) *
                    r +
                21213.794301586595867) *
                   r +
               5394.1960214247511077) *
                  r +
              687.1870074920579083) *
                 r +
             42.313330701600911252) *
                r +
            1.0);
  }
  double r = q < 0 ? p : 1.0 - p;
  r = std::sqrt(-std::log(r));
  double x;
  if (r <= 5.0) {
    r -= 1.6;
    x = (((((((7.7454501427834140764e-4 * r + 0.0227238449892691845833) * r +
              0.24178072517745061177) *
                 r +
             1.27045825245236838258) *
                r +
            3.64784832476320460504) *
               r +
           5.7694972214606914055) *
              r +
          4.6303378461565452959) *
             r +
         1.42343711074968357734) /
        (((((((1.05075007164441684324e-9 * r + 5.475938084995344946e-4) * r +
              0.0151986665636164571966) *
                 r +
             0.14810397642748007459) *
                r +
            0.68976733498510000455) *
               r +
           1.6763848301838038494) *
              r +
          2.05319162663775882187) *
             r +
         1.0);
  } else {
    r -= 5.0;
    x = (((((((2.01033439929228813265e-7 * r + 2.71155556874348757815e-5) * r +
              0.0012426609473880784386) *
                 r +
             0.026532189526576123093) *
                r +
            0.29656057182850489123) *
               r +
           1.7848265399172913358) *
              r +
          5.4637849111641143699) *
             r +
         6.6579046435011037772) /
        (((((((2.04426310338993978564e-15 * r + 1.4215117583164458887e-7) * r +
              1.8463183175100546818e-5) *
                 r +
             7.868691311456132591e-4) *
                r +
            0.0148753612908506148525) *
               r +
           0.13692988092273580531) *
              r +
          0.59983220655588793769) *
             r +
         1.0);
  }
  return q < 0 ? -x : x;
}

/// A standard normal: draw `k` of realisation `index` under `seed` through Phi^{-1}.
inline double standard_normal(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
  return normal_quantile(uniform01(seed, index, k));
}

} // namespace fdem::stochastic
