// Recall split by size: bins from increasing edges, the last one open.
#include <gtest/gtest.h>

#include <cmath>

#include "eval/recall_bins.h"

namespace rovernav::eval {
namespace {

TEST(RecallBins, CountsEachObjectInTheBinOfItsSize) {
  std::vector<RecallBin> bins = MakeRecallBins({0.5, 1.0, 2.0});
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_DOUBLE_EQ(bins[0].max, 1.0);
  EXPECT_DOUBLE_EQ(bins[1].min, 1.0);
  EXPECT_TRUE(std::isinf(bins[2].max));
  CountRecall(bins, 0.4, true);   // below the first edge: no bin
  CountRecall(bins, 0.5, true);   // edges belong to the bin above them
  CountRecall(bins, 0.99, false);
  CountRecall(bins, 1.0, false);
  CountRecall(bins, 7.0, true);
  EXPECT_EQ(bins[0].truth, 2);
  EXPECT_EQ(bins[0].found, 1);
  EXPECT_DOUBLE_EQ(bins[0].Recall().value(), 0.5);
  EXPECT_EQ(bins[1].truth, 1);
  EXPECT_DOUBLE_EQ(bins[1].Recall().value(), 0.0);
  EXPECT_EQ(bins[2].found, 1);
}

TEST(RecallBins, SkipsEdgesThatDoNotIncrease) {
  // A size limit above the fixed edges (eval roi --min-rock-m 1.5) keeps the edges above it.
  const std::vector<RecallBin> bins = MakeRecallBins({1.5, 1.0, 2.0});
  ASSERT_EQ(bins.size(), 2u);
  EXPECT_DOUBLE_EQ(bins[0].min, 1.5);
  EXPECT_DOUBLE_EQ(bins[0].max, 2.0);
  EXPECT_FALSE(RecallBin{}.Recall().has_value()) << "an empty bin has no recall, not 0";
}

}  // namespace
}  // namespace rovernav::eval
