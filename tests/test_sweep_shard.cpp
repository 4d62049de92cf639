// Shards of a sweep (job arrays): the shards split the points without overlap and with costs
// dealt evenly, the merge of complete shards is the single run's file byte for byte, and a merge
// refuses missing, incomplete, overlapping, foreign or differently-configured shards, naming the
// shard and writing nothing.
#include "fdem/sweep/shard.hpp"
#include "fdem/sweep/sweep.hpp"
#include "sweep_test_support.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace fdem;
using namespace fdem::sweep;
using Catch::Matchers::Contains;
using namespace sweep_test;

namespace {

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

sweep_spec spec_in(const temp_dir& dir) {
  sweep_spec s;
  s.name = "sharded";
  s.csv_path = dir.file("study_points.csv");
  s.points = grid({{"a", range(1, 5, 1)}, {"b", range(0.0, 1.5, 0.5)}});
  s.result_columns = {"sum", "ratio"};
  return s;
}

std::vector<double> f(const point& p, const point_context&) {
  return {p.get("a") + p.get("b"), p.get("b") / p.get("a")};
}

double cost(const point& p) { return p.get("a") * 10 + p.get("b"); }

sweep_options quiet() {
  sweep_options o;
  o.log = nullptr;
  o.threads = 1;
  o.signature = "test settings";
  o.cost = cost;
  return o;
}

/// Runs every shard of `count` into its file.
void run_shards(const sweep_spec& spec, std::size_t count) {
  for (std::size_t k = 1; k <= count; ++k)
    REQUIRE(run_sweep(shard_spec(spec, {k, count}, cost), f, quiet()).complete);
}

} // namespace

TEST_CASE("a shard is K of N with whole numbers 1 <= K <= N, anything else is refused") {
  CHECK(parse_shard("3/8").index == 3);
  CHECK(parse_shard("3/8").count == 8);
  CHECK(parse_shard("1/1").count == 1);
  for (const char* bad : {"0/4", "5/4", "4", "/4", "4/", "a/4", "1/-2", "1.5/4", "2/0"})
    CHECK_THROWS_WITH(parse_shard(bad), Contains("--shard") && Contains("K/N"));
  CHECK(shard_path("out/fig07_points.csv", {2, 5}) == "out/fig07_points.shard-2-of-5.csv");
  CHECK(shard_path("out/plain", {1, 2}) == "out/plain.shard-1-of-2");
}

TEST_CASE("shards partition the points and deal the costs round robin") {
  temp_dir dir("partition");
  const auto spec = spec_in(dir);
  const std::size_t n = spec.points.size(); // 5 x 4 = 20
  for (std::size_t count : {1u, 3u, 7u}) {
    std::vector<int> seen(n, 0);
    double heaviest = 0, lightest = 1e300;
    for (std::size_t k = 1; k <= count; ++k) {
      const auto s = shard_spec(spec, {k, count}, cost);
      double total = 0;
      for (const auto& p : s.points) {
        for (std::size_t j = 0; j < n; ++j)
          seen[j] += spec.points[j].get("a") == p.get("a") && spec.points[j].get("b") == p.get("b");
        total += cost(p);
      }
      heaviest = std::max(heaviest, total), lightest = std::min(lightest, total);
    }
    for (int s : seen)
      CHECK(s == 1);
    // Dealing in decreasing cost: each round gives every shard one point no cheaper than the
    // next round's, so two shards differ by at most the costliest point (a = 5, b = 1.5: 51.5).
    CHECK(heaviest - lightest <= 51.5);
  }
  CHECK_THROWS_WITH(shard_spec(spec, {21, 21}, cost), Contains("more shards than points"));
}

TEST_CASE("the merge of complete shards is the single run's file byte for byte") {
  temp_dir dir("merge");
  const auto spec = spec_in(dir);
  auto single = spec;
  single.csv_path = dir.file("single.csv");
  REQUIRE(run_sweep(single, f, quiet()).complete);
  run_shards(spec, 3);
  CHECK(merge_shards(spec, 3, cost, "test settings") == spec.points.size());
  CHECK(read(spec.csv_path) == read(single.csv_path));
  CHECK(read(spec.csv_path + ".signature") == "test settings\n");
  // The merged file then resumes as a finished sweep: nothing is recomputed.
  const auto again = run_sweep(spec, f, quiet());
  CHECK(again.resumed == spec.points.size());
  CHECK(again.computed == 0);
}

TEST_CASE("a merge refuses missing, incomplete, overlapping and foreign shards") {
  temp_dir dir("refuse");
  const auto spec = spec_in(dir);
  run_shards(spec, 2);
  const std::string s1 = shard_path(spec.csv_path, {1, 2}), s2 = shard_path(spec.csv_path, {2, 2});
  const std::string text1 = read(s1), text2 = read(s2);
  auto refused = [&](const std::string& what) {
    CHECK_THROWS_WITH(merge_shards(spec, 2, cost, "test settings"), Contains(what));
    CHECK_FALSE(fs::exists(spec.csv_path)); // nothing half-merged
  };
  SECTION("a missing shard file") {
    fs::remove(s2);
    refused("missing shard 2 of 2");
  }
  SECTION("merging with another count finds no such shards") {
    CHECK_THROWS_WITH(merge_shards(spec, 3, cost, "test settings"),
                      Contains("missing shard 1 of 3"));
  }
  SECTION("an incomplete shard (a point without a row)") {
    write(s2, text2.substr(0, text2.rfind('\n', text2.size() - 2) + 1)); // drop its last row
    refused("shard 2 of 2");
    refused("is incomplete: 1 of its 10 points have no row");
  }
  SECTION("a half row left by a killed shard") {
    write(s1, text1 + "5,1");
    refused("half row");
  }
  SECTION("overlapping shards: a row of shard 2 in shard 1's file") {
    const std::string row2 = text2.substr(text2.find('\n') + 1);
    write(s1, text1 + row2.substr(0, row2.find('\n') + 1));
    refused("overlapping shards: shard 1 of 2");
    refused("which belongs to shard 2 of 2");
  }
  SECTION("overlapping shards: a point twice in one file") {
    const std::string row1 = text1.substr(text1.find('\n') + 1);
    write(s1, text1 + row1.substr(0, row1.find('\n') + 1));
    refused("twice");
  }
  SECTION("a row of a point outside the sweep") {
    write(s1, text1 + "99,0,99,0\n");
    refused("outside this sweep");
  }
  SECTION("a shard written with other settings") {
    write(s2 + ".signature", "other settings\n");
    refused("shard 2 of 2");
    refused("other settings");
  }
}
