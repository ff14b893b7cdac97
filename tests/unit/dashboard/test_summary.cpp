// Per-algorithm statistics on known values.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "fixture.hpp"
#include "uavloc/dashboard/summary.hpp"

namespace uavloc::dashboard {
namespace {

std::vector<double> one_to(int n) {
  std::vector<double> v(static_cast<size_t>(n));
  std::iota(v.begin(), v.end(), 1.0);
  return v;
}

TEST(Median, OddAndEvenCounts) {
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(median({4, 1, 3, 2}), 2.5);  // mean of the two middle values
  EXPECT_DOUBLE_EQ(median({10, 0}), 5.0);
  EXPECT_DOUBLE_EQ(median({7}), 7.0);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(Percentile, NearestRank) {
  EXPECT_DOUBLE_EQ(percentile_nearest_rank(one_to(20), 95), 19.0);   // rank ceil(19) = 19
  EXPECT_DOUBLE_EQ(percentile_nearest_rank(one_to(100), 95), 95.0);
  EXPECT_DOUBLE_EQ(percentile_nearest_rank(one_to(10), 95), 10.0);   // rank ceil(9.5) = 10
  EXPECT_DOUBLE_EQ(percentile_nearest_rank(one_to(21), 95), 20.0);   // rank ceil(19.95) = 20
  EXPECT_DOUBLE_EQ(percentile_nearest_rank({5, 1, 3}, 50), 3.0);     // unsorted input
  EXPECT_DOUBLE_EQ(percentile_nearest_rank({4.5}, 95), 4.5);
  EXPECT_DOUBLE_EQ(percentile_nearest_rank(one_to(20), 100), 20.0);
  EXPECT_TRUE(std::isnan(percentile_nearest_rank({}, 95)));
}

TEST(Summary, OverLocalizedEstimatesWithTruth) {
  const Snapshot s = test::finalized(test::fixed_snapshot());
  const AlgorithmSummary lsq = summarize(s, "lsq");
  EXPECT_EQ(lsq.gd_count, 5u);
  EXPECT_EQ(lsq.localized, 4u);  // GD1 final, GD2 provisional, GD10 final, GD11 final (no truth)
  EXPECT_EQ(lsq.final_count, 3u);
  EXPECT_EQ(lsq.failed_count, 0u);
  EXPECT_EQ(lsq.evaluated, 3u);  // errors 0.625, 5, 1.25; GD3 is insufficient
  EXPECT_DOUBLE_EQ(lsq.mean_error_m, (0.625 + 5 + 1.25) / 3);
  EXPECT_DOUBLE_EQ(lsq.median_error_m, 1.25);
  EXPECT_DOUBLE_EQ(lsq.p95_error_m, 5.0);  // rank ceil(2.85) = 3 of 3
  EXPECT_DOUBLE_EQ(lsq.max_error_m, 5.0);

  const AlgorithmSummary robust = summarize(s, "robust");
  EXPECT_EQ(robust.localized, 1u);
  EXPECT_EQ(robust.failed_count, 1u);
  EXPECT_DOUBLE_EQ(robust.mean_error_m, 0.125);
  EXPECT_DOUBLE_EQ(robust.median_error_m, 0.125);
}

TEST(Summary, EvenCountMedianAndNoData) {
  Snapshot s;
  const double errors[] = {1, 2, 3, 4};
  for (int i = 0; i < 4; ++i) {
    GdView g = test::gd("GD" + std::to_string(i + 1), 0, 0);
    g.estimates["lsq"] = test::estimate(errors[i], 0, kNaN, 10, EstimateStatus::kFinal);
    g.estimates["drf"] = test::estimate(kNaN, kNaN, kNaN, 0, EstimateStatus::kInsufficient);
    s.gds.push_back(g);
  }
  finalize(s);
  const auto all = summarize_all(s);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_DOUBLE_EQ(all.at("lsq").median_error_m, 2.5);
  EXPECT_DOUBLE_EQ(all.at("lsq").mean_error_m, 2.5);
  EXPECT_DOUBLE_EQ(all.at("lsq").p95_error_m, 4.0);
  EXPECT_DOUBLE_EQ(all.at("lsq").max_error_m, 4.0);
  EXPECT_EQ(all.at("drf").localized, 0u);
  EXPECT_TRUE(std::isnan(all.at("drf").mean_error_m));
  EXPECT_TRUE(std::isnan(all.at("drf").p95_error_m));
  EXPECT_EQ(summarize(s, "ioc").localized, 0u);  // an algorithm never seen
}

}  // namespace
}  // namespace uavloc::dashboard
