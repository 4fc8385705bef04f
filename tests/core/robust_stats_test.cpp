// The robust statistics and the union-find of src/core.
#include "core/robust_stats.h"

#include <gtest/gtest.h>

#include "core/union_find.h"

namespace rovernav {
namespace {

TEST(RobustStats, MedianIsTheUpperMiddleElement) {
  std::vector<double> odd = {5, 1, 3};
  EXPECT_EQ(MedianInPlace(odd), 3);
  std::vector<float> even = {4, 1, 3, 2};
  EXPECT_EQ(MedianInPlace(even), 3);  // element n/2 of 1 2 3 4
}

TEST(RobustStats, QuantileRanks) {
  std::vector<double> v = {9, 0, 8, 1, 7, 2, 6, 3, 5, 4};  // 0..9
  EXPECT_EQ(QuantileInPlace(v, 0.0), 0);
  EXPECT_EQ(QuantileInPlace(v, 1.0), 9);
  EXPECT_EQ(QuantileInPlace(v, 0.5), 5);                         // round(4.5) = 5
  EXPECT_EQ(QuantileInPlace(v, 0.5, QuantileRank::kFloor), 4);  // floor(4.5)
  EXPECT_EQ(QuantileInPlace(v, 0.9), 8);                         // round(8.1)
  EXPECT_EQ(QuantileInPlace(v, 0.9, QuantileRank::kUpper), 9);     // floor(9.0)
  EXPECT_EQ(QuantileInPlace(v, 0.85, QuantileRank::kUpper), 8);    // floor(8.5)
  EXPECT_EQ(QuantileInPlace(v, 1.0, QuantileRank::kUpper), 9);     // floor(10), at most n - 1
  EXPECT_EQ(QuantileInPlace(v, 0.95, QuantileRank::kCeilOfN), 9);  // ceil(9.5) - 1
  EXPECT_EQ(QuantileInPlace(v, 0.9, QuantileRank::kCeilOfN), 8);   // ceil(9.0) - 1
  EXPECT_EQ(QuantileInPlace(v, 0.0, QuantileRank::kCeilOfN), 0);   // at least 0
  std::vector<int> one = {7};
  for (QuantileRank r : {QuantileRank::kNearest, QuantileRank::kFloor, QuantileRank::kUpper, QuantileRank::kCeilOfN}) {
    EXPECT_EQ(QuantileInPlace(one, 0.95, r), 7);
  }
  // kUpper at q = 0.5 is MedianInPlace's element n/2.
  std::vector<double> even = {4, 1, 3, 2}, copy = even;
  EXPECT_EQ(QuantileInPlace(even, 0.5, QuantileRank::kUpper), MedianInPlace(copy));
}

TEST(RobustStats, MadSpreadOfANormalSampleIsItsSigma) {
  std::vector<double> v = {10, 11, 9, 10, 30};  // one outlier
  const MedianAndSpread s = MedianAndMadInPlace(v);
  EXPECT_EQ(s.median, 10);
  EXPECT_DOUBLE_EQ(s.mad_sigma, 1.4826 * 1);  // deviations 0 1 1 0 20: median 1
}

TEST(UnionFind, JoinsSetsTransitively) {
  UnionFind sets(5);
  sets.Union(0, 1);
  sets.Union(3, 4);
  EXPECT_EQ(sets.Find(0), sets.Find(1));
  EXPECT_NE(sets.Find(1), sets.Find(3));
  sets.Union(1, 4);
  EXPECT_EQ(sets.Find(0), sets.Find(3));
  EXPECT_EQ(sets.Find(0), 4) << "the second argument's root becomes the root";
  EXPECT_EQ(sets.Find(2), 2);
}

}  // namespace
}  // namespace rovernav
