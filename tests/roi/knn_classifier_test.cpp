#include "roi/knn_classifier.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace rovernav::roi {
namespace {

// Samples with only the grey block filled: class c centred at 10 c on the first axis.
std::vector<TrainingSample> Clusters(int per_class, int dims, double spread, double label_flip, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TrainingSample> samples;
  for (int c = 0; c < kNumClasses; ++c)
    for (int i = 0; i < per_class; ++i) {
      TrainingSample s;
      s.features.blocks[0].resize(static_cast<std::size_t>(dims));
      for (int d = 0; d < dims; ++d) s.features.blocks[0][static_cast<std::size_t>(d)] = static_cast<float>(spread * normal(rng));
      s.features.blocks[0][0] += 10.0f * c;
      s.features.blocks[0][1] += 5.0f * (c == 2);
      s.label = u(rng) < label_flip ? (c + 1 + static_cast<int>(u(rng) * 2)) % kNumClasses : c;
      samples.push_back(s);
    }
  return samples;
}

TrainOptions GreyOnly() {
  TrainOptions o;
  o.feature_sets = {kGrey};
  return o;
}

TEST(TrainKnn, LooPicksOneForSmallCleanClusters) {
  // 6 per class: k = 1 is always right, k >= 11 must take votes from other classes.
  const TrainResult r = TrainKnn(Clusters(6, 8, 0.5, 0.0, 1), GreyOnly());
  EXPECT_EQ(r.model.k, 1);
  EXPECT_DOUBLE_EQ(r.model.loo_accuracy, 1.0);
  ASSERT_EQ(r.table.size(), 5u);
  EXPECT_LT(r.table.back().loo_accuracy, 0.8);  // k = 13
}

TEST(TrainKnn, LooPicksALargeKUnderLabelNoise) {
  // 25 % flipped labels on separable clusters: single neighbours copy the noise, votes do not.
  const TrainResult r = TrainKnn(Clusters(60, 8, 0.5, 0.25, 2), GreyOnly());
  EXPECT_GE(r.model.k, 7);
  double k1 = 0;
  for (const SelectionRow& row : r.table)
    if (row.k == 1) k1 = row.loo_accuracy;
  EXPECT_GT(r.model.loo_accuracy, k1 + 0.05);
}

TEST(TrainKnn, PcaKeeps99PercentOfVariance) {
  // Three independent strong directions (variances 100, 25, 9: two of them hold 93 %) and 37 of
  // tiny noise: 99 % needs exactly three components.
  std::vector<TrainingSample> samples = Clusters(30, 40, 0.001, 0.0, 3);
  std::mt19937_64 rng(4);
  std::normal_distribution<float> normal(0, 1);
  for (TrainingSample& s : samples) {
    s.features.blocks[0][0] = 10 * normal(rng);
    s.features.blocks[0][1] = 5 * normal(rng);
    s.features.blocks[0][2] = 3 * normal(rng);
  }
  const TrainResult r = TrainKnn(samples, GreyOnly());
  EXPECT_EQ(r.model.dims(), 3);
  TrainOptions all = GreyOnly();
  all.retained_variance = 1.0;
  EXPECT_GT(TrainKnn(samples, all).model.dims(), 3);
}

TEST(TrainKnn, ChoosesTheInformativeFeatureSet) {
  // Grey carries the classes, entropy is pure noise.
  std::vector<TrainingSample> samples = Clusters(20, 6, 0.5, 0.0, 5);
  std::mt19937_64 rng(6);
  std::normal_distribution<float> normal(0, 1);
  for (TrainingSample& s : samples) {
    s.features.blocks[3].resize(6);
    for (float& v : s.features.blocks[3]) v = normal(rng);
  }
  TrainOptions o;
  o.feature_sets = {kEntropy, kGrey};
  const TrainResult r = TrainKnn(samples, o);
  EXPECT_EQ(r.model.feature_set, static_cast<unsigned>(kGrey));
  EXPECT_EQ(r.table.size(), 10u);
}

TEST(KnnModel, PredictsAndRoundTrips) {
  const TrainResult r = TrainKnn(Clusters(20, 8, 0.5, 0.0, 7), GreyOnly());
  const std::vector<TrainingSample> test = Clusters(5, 8, 0.5, 0.0, 8);
  const KnnModel copy = KnnModel::Deserialize(r.model.Serialize(), "test model");
  EXPECT_EQ(copy.k, r.model.k);
  EXPECT_EQ(copy.feature_set, r.model.feature_set);
  for (const TrainingSample& s : test) {
    const Prediction p = r.model.Predict(s.features);
    EXPECT_EQ(p.label, s.label);
    EXPECT_EQ(copy.Predict(s.features).label, p.label);
    EXPECT_GT(p.score, 0.5);
  }
}

TEST(TrainKnn, StandardizesTheBlobDescriptorsOneByOne) {
  // kBlob: the class is in a descriptor of small spread (0.01 per class step), the other two are
  // noise of spread 5. Scaled one by one the informative one counts; with one scale for the block
  // it is lost in the noise. The standardized model also survives serialization.
  std::mt19937_64 rng(11);
  std::normal_distribution<float> normal(0, 1);
  std::vector<TrainingSample> samples;
  for (int c = 0; c < kNumClasses; ++c)
    for (int i = 0; i < 30; ++i) {
      TrainingSample s;
      s.label = c;
      s.features.blocks[5] = {0.01f * c + 0.001f * normal(rng), 5 * normal(rng), 5 * normal(rng)};
      samples.push_back(s);
    }
  TrainOptions o;
  o.feature_sets = {kBlob};
  const TrainResult plain = TrainKnn(samples, o);  // the default: one scale for the block
  o.standardize_blob = true;
  const TrainResult standardized = TrainKnn(samples, o);
  EXPECT_TRUE(plain.model.blob_dim_scales.empty());
  EXPECT_GT(standardized.model.loo_accuracy, 0.9);
  EXPECT_LT(plain.model.loo_accuracy, 0.7);
  ASSERT_EQ(standardized.model.blob_dim_scales.size(), 3u);
  const KnnModel copy = KnnModel::Deserialize(standardized.model.Serialize(), "test model");
  EXPECT_EQ(copy.blob_dim_scales, standardized.model.blob_dim_scales);
  TrainingSample probe;
  probe.features.blocks[5] = {0.02f, 0.0f, 0.0f};
  EXPECT_EQ(copy.Predict(probe.features).label, kOutcropClass);
}

// A hand-made model on the grey block's one value: identity PCA, training vectors as given.
KnnModel OneDimensionalModel(int k, const std::vector<float>& train, const std::vector<int>& labels) {
  KnnModel m;
  m.feature_set = kGrey;
  m.k = k;
  m.block_scales = std::vector<float>(kNumBlocks, 1.0f);
  m.mean = cv::Mat::zeros(1, 1, CV_32F);
  m.basis = cv::Mat::ones(1, 1, CV_32F);
  m.train = cv::Mat(train, true).reshape(1, static_cast<int>(train.size()));
  m.labels = labels;
  return m;
}

// The rock vote share: 3 of the 5 neighbours are rock. The majority says rock; a share of 0.7
// asks for 4, so the query falls to the best of the other classes (ground, 2 votes against the
// outcrop's 0); 0.6 asks for 3 and keeps rock. A share outside [0, 1] is an error.
TEST(KnnModel, RockVoteShare) {
  KnnModel m = OneDimensionalModel(5, {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 9.0f},
                                   {kRockClass, kGroundClass, kRockClass, kGroundClass, kRockClass, kOutcropClass});
  RoiFeatures q;
  q.blocks[0] = {0.0f};
  EXPECT_EQ(m.Predict(q).label, kRockClass);
  EXPECT_EQ(m.Predict(q, 0.6).label, kRockClass);
  const Prediction strict = m.Predict(q, 0.7);
  EXPECT_EQ(strict.label, kGroundClass);
  EXPECT_NEAR(strict.score, 0.4, 1e-12);  // 2 of 5 votes
  m.labels = {kRockClass, kOutcropClass, kRockClass, kGroundClass, kRockClass, kGroundClass};
  EXPECT_EQ(m.Predict(q, 0.7).label, kOutcropClass) << "a tie between the others goes to the nearer";
  EXPECT_THROW(m.Predict(q, 1.5), InputError);
  EXPECT_THROW(m.Predict(q, -0.1), InputError);
}

TEST(KnnModel, DistanceWeightedVotes) {
  // One rock right next to the query, two ground samples far off: the majority of k = 3 says
  // ground, 1 / distance weights say rock. The flag survives serialization.
  KnnModel m = OneDimensionalModel(3, {0.1f, 5.0f, 5.1f}, {kRockClass, kGroundClass, kGroundClass});
  RoiFeatures q;
  q.blocks[0] = {0.0f};
  EXPECT_EQ(m.Predict(q).label, kGroundClass);
  m.distance_weighted = true;
  const Prediction p = m.Predict(q);
  EXPECT_EQ(p.label, kRockClass);
  EXPECT_GT(p.score, 0.9);
  EXPECT_TRUE(KnnModel::Deserialize(m.Serialize(), "test model").distance_weighted);
  // Training tries both when asked and records which won.
  TrainOptions o = GreyOnly();
  o.weightings = {false, true};
  const TrainResult r = TrainKnn(Clusters(20, 8, 0.5, 0.0, 12), o);
  EXPECT_EQ(r.table.size(), 10u);
  int weighted_rows = 0;
  for (const SelectionRow& row : r.table) weighted_rows += row.distance_weighted;
  EXPECT_EQ(weighted_rows, 5);
}

TEST(KnnModel, BadInputsThrow) {
  EXPECT_THROW(KnnModel::Deserialize({1, 2, 3}, "junk"), InputError);
  std::vector<TrainingSample> one_class = Clusters(20, 4, 0.5, 0.0, 9);
  for (auto& s : one_class) s.label = kRockClass;
  EXPECT_THROW(TrainKnn(one_class, GreyOnly()), InputError);
  EXPECT_THROW(TrainKnn(Clusters(2, 4, 0.5, 0.0, 9), GreyOnly()), InputError);  // 6 < 14 samples
  TrainOptions bad = GreyOnly();
  bad.k_candidates = {0};
  EXPECT_THROW(TrainKnn(Clusters(20, 4, 0.5, 0.0, 9), bad), InputError);
  const TrainResult r = TrainKnn(Clusters(20, 8, 0.5, 0.0, 7), GreyOnly());
  RoiFeatures wrong;
  wrong.blocks[0].resize(3);
  EXPECT_THROW(r.model.Predict(wrong), InputError);
}

// The stored class names (orbital_rois.class, rover_rois.class) read back as the ids they came from.
TEST(RoiClass, NamesReadBackAsTheirIds) {
  for (int c : {kGroundClass, kRockClass, kOutcropClass}) EXPECT_EQ(ClassFromName(ClassName(c)), c);
  EXPECT_EQ(ClassFromName("sand"), kGroundClass);
}

}  // namespace
}  // namespace rovernav::roi
