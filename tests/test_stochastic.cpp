// The Monte Carlo's sampler and statistics: uniforms and normals from the counter-based
// generator, the moments of normal, lognormal and truncated normal inputs and the copula's
// correlation against their closed forms, per-realisation reproducibility, the offsets, the
// Wilson interval, and the LEM fragility curve of sampled inputs against its closed form.
#include "fdem/lem/plane_failure.hpp"
#include "fdem/stochastic/fragility.hpp"
#include "fdem/stochastic/uncertainty.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace fdem;
using namespace fdem::stochastic;
using Catch::Matchers::Contains;

namespace {

// 200,000 draws: the sample mean of a unit-variance variable has a standard error of
// 1/sqrt(n) = 2.2e-3; every tolerance below is 5 standard errors of its statistic (a 1 in
// 1.7 million miss for a correct sampler; the seed is fixed, so the test is deterministic).
constexpr std::size_t n_draws = 200000;
constexpr double five_se = 5.0;

struct moments {
  double mean = 0, var = 0;
};

moments of(const std::vector<double>& x) {
  moments m;
  for (double v : x)
    m.mean += v;
  m.mean /= static_cast<double>(x.size());
  for (double v : x)
    m.var += (v - m.mean) * (v - m.mean);
  m.var /= static_cast<double>(x.size() - 1);
  return m;
}

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto mx = of(x), my = of(y);
  double c = 0;
  for (std::size_t i = 0; i < x.size(); ++i)
    c += (x[i] - mx.mean) * (y[i] - my.mean);
  return c / static_cast<double>(x.size() - 1) / std::sqrt(mx.var * my.var);
}

std::vector<double> draws(const distribution& d, std::uint64_t seed = 7) {
  std::vector<double> x;
  for (std::size_t i = 0; i < n_draws; ++i)
    x.push_back(d.quantile(uniform01(seed, i, 0)));
  return x;
}

/// The standard error of a sample variance of a normal variable: sigma^2 sqrt(2 / (n - 1)).
double var_se(double sigma2) { return sigma2 * std::sqrt(2.0 / (n_draws - 1)); }

} // namespace

TEST_CASE("uniforms lie in (0, 1) with the moments of U(0, 1), normals are standard") {
  std::vector<double> u, z;
  for (std::size_t i = 0; i < n_draws; ++i) {
    u.push_back(uniform01(3, i, 0));
    z.push_back(standard_normal(3, i, 1));
  }
  CHECK(*std::min_element(u.begin(), u.end()) > 0.0);
  CHECK(*std::max_element(u.begin(), u.end()) < 1.0);
  const auto mu = of(u), mz = of(z);
  CHECK(std::abs(mu.mean - 0.5) < five_se * std::sqrt(1.0 / 12 / n_draws));
  // U(0,1): variance 1/12, fourth central moment 1/80, so Var(s^2) = (1/80 - 1/144) / n.
  CHECK(std::abs(mu.var - 1.0 / 12) < five_se * std::sqrt((1.0 / 80 - 1.0 / 144) / n_draws));
  CHECK(std::abs(mz.mean) < five_se / std::sqrt(double(n_draws)));
  CHECK(std::abs(mz.var - 1.0) < five_se * var_se(1.0));
  // The tails: P(Z < -2) = 0.02275; binomial standard error sqrt(p (1 - p) / n) = 3.3e-4.
  double below = 0;
  for (double v : z)
    below += v < -2.0;
  const double p = normal_cdf(-2.0);
  CHECK(std::abs(below / n_draws - p) < five_se * std::sqrt(p * (1 - p) / n_draws));
}

TEST_CASE("the normal quantile inverts the CDF (AS241 against erfc)") {
  // Both are accurate to ~1e-16 relative; the round trip through erfc loses a few more bits.
  for (double x = -8.0; x <= 0.0; x += 0.01)
    CHECK(normal_quantile(normal_cdf(x)) == Approx(x).margin(1e-14).epsilon(1e-13));
  CHECK(normal_quantile(0.975) == Approx(1.959963984540054).epsilon(1e-15));
  CHECK(normal_quantile(1e-10) == Approx(-6.361340902404056).epsilon(1e-14));
}

TEST_CASE("normal, lognormal and truncated normal inputs have their closed-form moments") {
  SECTION("normal") {
    const auto m = of(draws(distribution::normal(30, 3)));
    CHECK(std::abs(m.mean - 30) < five_se * 3 / std::sqrt(double(n_draws)));
    CHECK(std::abs(m.var - 9) < five_se * var_se(9));
  }
  SECTION("lognormal: mean and stdev of X as given, ln X normal") {
    const auto d = distribution::lognormal(0.13e6, 0.0325e6); // COV 0.25
    auto x = draws(d);
    const auto m = of(x);
    CHECK(std::abs(m.mean - 0.13e6) < five_se * 0.0325e6 / std::sqrt(double(n_draws)));
    for (double& v : x)
      v = std::log(v);
    const auto ml = of(x);
    const double s = std::sqrt(std::log1p(0.25 * 0.25));
    CHECK(std::abs(ml.mean - (std::log(0.13e6) - s * s / 2)) <
          five_se * s / std::sqrt(double(n_draws)));
    CHECK(std::abs(ml.var - s * s) < five_se * var_se(s * s));
  }
  SECTION("truncated normal: the textbook mean and variance, every draw inside") {
    const double mu = 30, sigma = 3, a = 25, b = 32;
    auto x = draws(distribution::normal(mu, sigma, a, b));
    CHECK(*std::min_element(x.begin(), x.end()) >= a);
    CHECK(*std::max_element(x.begin(), x.end()) <= b);
    const double al = (a - mu) / sigma, be = (b - mu) / sigma;
    const double zz = normal_cdf(be) - normal_cdf(al);
    const double dm = (normal_pdf(al) - normal_pdf(be)) / zz;
    const double mean = mu + sigma * dm;
    const double var =
        sigma * sigma * (1 + (al * normal_pdf(al) - be * normal_pdf(be)) / zz - dm * dm);
    const auto m = of(x);
    CHECK(std::abs(m.mean - mean) < five_se * std::sqrt(var / n_draws));
    // A bounded variable: Var(s^2) <= (b - a)^2 var / n bounds the standard error loosely.
    CHECK(std::abs(m.var - var) < five_se * std::sqrt((b - a) * (b - a) * var / n_draws));
  }
  SECTION("uniform over [lo, hi]") {
    const auto m = of(draws(distribution::uniform(2, 6)));
    CHECK(std::abs(m.mean - 4) < five_se * std::sqrt(16.0 / 12 / n_draws));
  }
}

TEST_CASE("cohesion and friction have the copula's correlation coefficient") {
  // Pearson's r of a bivariate normal has standard error (1 - rho^2) / sqrt(n).
  for (double rho : {-0.5, 0.0, 0.7}) {
    uncertainty u;
    u.cohesion = distribution::normal(0.13e6, 0.03e6, -INFINITY, INFINITY);
    u.friction_angle = distribution::normal(deg(30), deg(3), -INFINITY, INFINITY);
    u.correlation = rho;
    std::vector<double> c, phi, lc, lphi;
    auto ul = u;
    ul.cohesion = distribution::lognormal(0.13e6, 0.0325e6);
    ul.friction_angle = distribution::lognormal(deg(30), deg(3));
    for (std::size_t i = 0; i < n_draws; ++i) {
      const auto r = sample(u, i), rl = sample(ul, i);
      c.push_back(r.cohesion), phi.push_back(r.friction_angle);
      lc.push_back(std::log(rl.cohesion)), lphi.push_back(std::log(rl.friction_angle));
    }
    const double se = (1 - rho * rho) / std::sqrt(double(n_draws));
    CHECK(std::abs(pearson(c, phi) - rho) < five_se * se + 1e-12);
    // Lognormal marginals: rho is the correlation of the logarithms (the normal scores).
    CHECK(std::abs(pearson(lc, lphi) - rho) < five_se * se + 1e-12);
  }
}

TEST_CASE("a realisation depends only on the seed and its index") {
  uncertainty u;
  u.cohesion = distribution::lognormal(0.13e6, 0.0325e6, 0.05e6, 0.3e6);
  u.friction_angle = distribution::normal(deg(30), deg(3), deg(20), deg(40));
  u.correlation = -0.5;
  u.tensile_strength = distribution::normal(0.6e6, 0.1e6, 0.2e6, 1.0e6);
  u.random_offsets = {true, true, true};
  u.validate();
  std::vector<realisation> forward, backward(100);
  for (std::uint64_t i = 0; i < 100; ++i)
    forward.push_back(sample(u, i));
  for (std::uint64_t i = 100; i-- > 0;)
    backward[i] = sample(u, i);
  for (std::size_t i = 0; i < 100; ++i) {
    CHECK(forward[i].cohesion == backward[i].cohesion);
    CHECK(forward[i].friction_angle == backward[i].friction_angle);
    CHECK(forward[i].tensile_strength == backward[i].tensile_strength);
    CHECK(forward[i].offset_shift == backward[i].offset_shift);
    CHECK(forward[i].cohesion >= 0.05e6);
    CHECK(forward[i].cohesion <= 0.3e6);
    for (double s : forward[i].offset_shift) {
      CHECK(s >= 0.0);
      CHECK(s < 1.0);
    }
  }
  // Switching the offsets off leaves the strengths as they were; another seed changes them.
  auto fixed_planes = u;
  fixed_planes.random_offsets = {};
  auto other_seed = u;
  other_seed.seed = 2;
  CHECK(sample(fixed_planes, 42).cohesion == forward[42].cohesion);
  CHECK(sample(fixed_planes, 42).shift(0) == 0.0);
  CHECK(sample(other_seed, 42).cohesion != forward[42].cohesion);
  // SplitMix64 against its published first output for state 0 (Vigna, splitmix64.c).
  CHECK(splitmix64(0) == 0xe220a8397b1dcdafULL);
}

TEST_CASE(
    "apply puts the realisation on the scene: strengths of the sampled sets, shifted planes") {
  slope_scene s;
  uncertainty u;
  u.sampled_sets = {true};
  u.random_offsets = {true};
  realisation r;
  r.cohesion = 0.1e6, r.friction_angle = deg(33), r.tensile_strength = 0.5e6;
  r.offset_shift = {0.25, 0.5, 0.5};
  const auto out = apply(s, u, r);
  CHECK(out.materials[0].cohesion == 0.1e6);
  CHECK(out.materials[0].friction_angle == deg(33));
  CHECK(out.materials[0].tensile_strength == 0.5e6);
  CHECK(out.materials[1].cohesion == s.materials[1].cohesion);
  CHECK(out.joint_sets()[0].offset == Approx(s.joint_sets()[0].offset + 0.25 * s.spacing[0]));
  CHECK(out.joint_sets()[1].offset == Approx(s.joint_sets()[1].offset));
  // A general scene: the same sets by position, planes shifted from where they resolve to.
  const scene g = to_scene(s);
  const scene moved = apply(g, u, r);
  CHECK(moved.sets[0].material.cohesion == 0.1e6);
  CHECK(moved.sets[1].material.cohesion == g.sets[1].material.cohesion);
  CHECK(scene_joint_sets(moved)[0].offset ==
        Approx(scene_joint_sets(g)[0].offset + 0.25 * g.sets[0].spacing));
  u.random_offsets = {true, true, true, true};
  CHECK_THROWS_WITH(apply(g, u, r), Contains("uncertainty.random_offsets size"));
}

TEST_CASE("Wilson's interval: published values and its limits") {
  // Newcombe (1998), Table I: 95 % intervals for 0/10 (0, 0.2775) and 5/10 (0.2366, 0.7634).
  const auto a = wilson_interval(0, 10), b = wilson_interval(5, 10), c = wilson_interval(10, 10);
  CHECK(a.lo == 0.0);
  CHECK(a.hi == Approx(0.2775).margin(5e-5));
  CHECK(b.lo == Approx(0.2366).margin(5e-5));
  CHECK(b.hi == Approx(0.7634).margin(5e-5));
  CHECK(c.hi == 1.0);
  CHECK(c.lo == Approx(1 - 0.2775).margin(5e-5));
  CHECK_THROWS_WITH(wilson_interval(3, 2), Contains("k"));
  CHECK(depth_quantile({3, 1, 2, NAN}, 0.5) == Approx(2.5));
  CHECK(std::isinf(depth_quantile({3, NAN, NAN, NAN}, 0.5)));
}

TEST_CASE("the LEM fragility of sampled inputs follows its closed form (Eq. 9)") {
  // phi fixed and c normal: Eq. 9's Ds < D exactly when c < c*(D) = D gamma cos^2(theta)
  // (tan theta - tan phi) / 2, so P(failure | D) = Phi((c*(D) - mean) / sd).
  const double theta = deg(65), phi = deg(30), gamma = 26.46e3, mean = 0.13e6, sd = 0.03e6;
  uncertainty u;
  u.cohesion = distribution::normal(mean, sd, 0.0, INFINITY); // P(c < 0) = 7e-6: negligible
  u.friction_angle = distribution::fixed(phi);
  std::vector<double> ds;
  for (std::uint64_t i = 0; i < 4000; ++i) {
    const auto r = sample(u, i);
    ds.push_back(lem::critical_depth_triangle(theta, {r.cohesion, r.friction_angle}, gamma).depth);
  }
  for (double depth : {25.0, 30.0, 35.0, 40.0, 45.0}) {
    const double c_star =
        depth * gamma * std::cos(theta) * std::cos(theta) * (std::tan(theta) - std::tan(phi)) / 2;
    const double exact = normal_cdf((c_star - mean) / sd);
    // The 99.9 % Wilson band (z = 3.29) of 4000 realisations must hold the exact value.
    const auto p = failure_probability(ds, depth, 3.2905);
    CHECK(p.lo <= exact);
    CHECK(exact <= p.hi);
  }
}

TEST_CASE("the order-statistic band of a median: its ranks and its coverage") {
  // n = 200, q = 0.5: n q -+ 1.96 sqrt(50) = 100 -+ 13.86, so ranks 86 and 114 (1-based).
  std::vector<double> ds;
  for (int i = 200; i >= 1; --i)
    ds.push_back(i);
  const auto band = quantile_band(ds, 0.5);
  CHECK(band.first == 86);
  CHECK(band.second == 114);
  ds.back() = NAN; // the shallowest (1 m) never failed: it counts as the deepest
  CHECK(quantile_band(ds, 0.5).second == 115);
  // Coverage: over 2000 studies of 100 uniforms, the band holds the true median 0.5 in about
  // 95 % of them (the normal approximation of the binomial rounds outward: 95-97 % here); the
  // binomial error of 2000 studies is 0.5 %, so [0.93, 0.98] is four of its standard errors.
  int covered = 0;
  const int studies = 2000;
  for (int k = 0; k < studies; ++k) {
    std::vector<double> x;
    for (std::uint64_t i = 0; i < 100; ++i)
      x.push_back(uniform01(17, static_cast<std::uint64_t>(k) * 100 + i, 0));
    const auto b = quantile_band(x, 0.5);
    covered += b.first <= 0.5 && 0.5 <= b.second;
  }
  const double coverage = static_cast<double>(covered) / studies;
  CHECK(coverage >= 0.93);
  CHECK(coverage <= 0.98);
  CHECK_THROWS_WITH(quantile_band(ds, 1.0), Contains("quantile_band q"));
}

TEST_CASE("bad uncertain inputs are refused with the key and the value") {
  uncertainty u;
  u.cohesion = distribution::normal(0.13e6, 0.03e6); // untruncated: negative cohesions
  CHECK_THROWS_WITH(u.validate(), Contains("uncertainty.cohesion lowest value"));
  u.cohesion = distribution::lognormal(0.13e6, -1);
  CHECK_THROWS_WITH(u.validate(), Contains("uncertainty.cohesion.stdev"));
  u.cohesion = distribution::normal(0.13e6, 0.03e6, 1e9, 2e9);
  CHECK_THROWS_WITH(u.validate(), Contains("probability left by the truncation"));
  u.cohesion = distribution::fixed(0.1e6);
  u.correlation = 1.0;
  CHECK_THROWS_WITH(u.validate(), Contains("uncertainty.correlation"));
  u.correlation = 0;
  u.friction_angle = distribution::normal(deg(30), deg(3));
  CHECK_THROWS_WITH(u.validate(), Contains("uncertainty.friction_angle range"));
  CHECK_THROWS_WITH(parse_distribution_kind("gauss", "cohesion.kind"), Contains("cohesion.kind"));
}
