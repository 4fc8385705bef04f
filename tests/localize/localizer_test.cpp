// Localization on synthetic traverses (issue 9 tests): exact recovery without noise, within sigma
// with noise, covariances against the spread over seeds, no confident wrong answer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "localize/association.h"
#include "localize/localizer.h"
#include "localize/synthetic_traverse.h"

namespace rovernav::localize {
namespace {

using testing::HorizontalErrors;
using testing::MakeSyntheticTraverse;
using testing::SyntheticOptions;

double WrapPi(double a) { return std::remainder(a, 2 * M_PI); }

TEST(LocalizerTest, NoiseFreeConstellationRecoversOffsetAndYawExactly) {
  SyntheticOptions o;
  o.path_length_m = 120;
  o.noise_free = true;
  o.seed = 11;
  const auto s = MakeSyntheticTraverse(o);
  const LocalizationResult r = Localize(s.input, LocalizeOptions{});
  ASSERT_TRUE(r.localized) << r.reason;
  EXPECT_NEAR(WrapPi(r.yaw_rad - s.truth_yaw_rad), 0, 1e-6);
  EXPECT_NEAR((r.translation_m - s.truth_translation_m).norm(), 0, 1e-4);
  const auto e = HorizontalErrors(r.T_map_body, s.truth_T_map_body);
  EXPECT_LT(e.max_m, 1e-4);
  for (std::size_t l = 0; l < s.truth_landmark_map.size(); ++l) {
    EXPECT_LT((r.landmark_map[l] - s.truth_landmark_map[l]).norm(), 1e-4) << "landmark " << l;
  }
  // Every tie is the true one.
  for (const Tie& tie : r.ties) EXPECT_EQ(s.truth_roi[static_cast<std::size_t>(tie.landmark)], tie.roi);
}

TEST(LocalizerTest, NoisyConstellationWithinSigma) {
  SyntheticOptions o;
  o.path_length_m = 150;
  o.seed = 12;
  const auto s = MakeSyntheticTraverse(o);
  const LocalizationResult r = Localize(s.input, LocalizeOptions{});
  ASSERT_TRUE(r.localized) << r.reason;
  ASSERT_TRUE(r.covariance_ok);
  const double yaw_sigma = std::sqrt(r.alignment_covariance(0, 0));
  EXPECT_GT(yaw_sigma, 0);
  EXPECT_LT(std::abs(WrapPi(r.yaw_rad - s.truth_yaw_rad)), 3 * yaw_sigma);
  // The last keyframe's horizontal position within 3 sigma of its marginal covariance.
  const std::size_t last = r.T_map_body.size() - 1;
  const Eigen::Vector2d d = (r.T_map_body[last].translation() - s.truth_T_map_body[last].translation()).head<2>();
  const Eigen::Matrix2d P = r.position_covariance[last].topLeftCorner<2, 2>();
  EXPECT_LT(std::sqrt(d.dot(P.inverse() * d)), 3.5);
  const auto e = HorizontalErrors(r.T_map_body, s.truth_T_map_body);
  EXPECT_LT(e.rms_m, 0.25);
}

// Found on simulated 100 m traverses: a rover landmark that merged two rocks seen from different
// keyframes has no position that fits its observations; under the Huber loss the solver pushes it
// along its rays towards infinity, where its Jacobian vanishes and the marginal covariance is
// rank-deficient, which made a sound localization "not_localized". Such a landmark is left out of
// the covariance and gets no localized position; the traverse still localizes.
TEST(LocalizerTest, ALandmarkEveryObservationRejectsIsLeftOutOfTheCovariance) {
  SyntheticOptions o;
  o.path_length_m = 150;
  o.seed = 12;
  auto s = MakeSyntheticTraverse(o);
  // Two rocks 3 m or more apart, seen first from keyframes at most 3 apart: their first
  // observations joined as one landmark (in front of both cameras, as a tracking mix-up is).
  const std::vector<RoverLandmark>& lms = s.input.landmarks;
  std::size_t a = 0, b = 0;
  for (std::size_t i = 0; i < lms.size() && b == 0; ++i) {
    for (std::size_t j = 0; j < lms.size() && b == 0; ++j) {
      if (lms[i].observations.empty() || lms[j].observations.empty()) continue;
      const int di = lms[j].observations.front().keyframe - lms[i].observations.front().keyframe;
      if (di >= 1 && di <= 3 && (lms[i].p_site - lms[j].p_site).norm() > 3.0) a = i, b = j;
    }
  }
  ASSERT_NE(b, 0u);
  RoverLandmark merged = lms[a];
  merged.landmark_id = 1000000;
  merged.observations = {lms[a].observations.front(), lms[b].observations.front()};
  s.input.landmarks.push_back(merged);
  const std::size_t m = s.input.landmarks.size() - 1;

  const LocalizationResult r = Localize(s.input, LocalizeOptions{});
  ASSERT_TRUE(r.localized) << r.reason;
  EXPECT_TRUE(r.covariance_ok);
  ASSERT_EQ(r.landmark_rejected.size(), s.input.landmarks.size());
  EXPECT_TRUE(r.landmark_rejected[m]);
  EXPECT_EQ(std::count(r.landmark_rejected.begin(), r.landmark_rejected.end(), 1), 1);
  const auto e = HorizontalErrors(r.T_map_body, s.truth_T_map_body);
  EXPECT_LT(e.rms_m, 0.25);
}

TEST(LocalizerTest, CovarianceMatchesTheSpreadOverSeeds) {
  // Over seeds (a new scene and new noise each), the errors normalized by their predicted sigma
  // (last keyframe east and north, alignment yaw, a mid-traverse landmark's east) have an RMS
  // within a factor of 2 of 1.
  constexpr int kSeeds = 20;
  double sum2[4] = {0, 0, 0, 0};
  int n = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SyntheticOptions o;
    o.path_length_m = 150;
    o.seed = 100 + static_cast<std::uint64_t>(seed);
    o.spurious_roi_fraction = 0;
    o.spurious_landmark_fraction = 0;
    const auto s = MakeSyntheticTraverse(o);
    const LocalizationResult r = Localize(s.input, LocalizeOptions{});
    if (!r.localized || !r.covariance_ok) continue;
    const std::size_t last = r.T_map_body.size() - 1;
    const Eigen::Vector3d d = r.T_map_body[last].translation() - s.truth_T_map_body[last].translation();
    const std::size_t mid = s.truth_landmark_map.size() / 2;
    const double landmark_east = r.landmark_map[mid].x() - s.truth_landmark_map[mid].x();
    const double z[4] = {d.x() / std::sqrt(r.position_covariance[last](0, 0)),
                         d.y() / std::sqrt(r.position_covariance[last](1, 1)),
                         WrapPi(r.yaw_rad - s.truth_yaw_rad) / std::sqrt(r.alignment_covariance(0, 0)),
                         landmark_east / std::sqrt(r.landmark_covariance[mid](0, 0))};
    for (int i = 0; i < 4; ++i) sum2[i] += z[i] * z[i];
    ++n;
  }
  ASSERT_GE(n, kSeeds - 2);
  const char* names[4] = {"east", "north", "yaw", "landmark east"};
  for (int i = 0; i < 4; ++i) {
    const double ratio = std::sqrt(sum2[i] / n);
    std::printf("empirical / predicted sigma, %s: %.2f over %d seeds\n", names[i], ratio, n);
    EXPECT_GT(ratio, 0.5) << names[i];
    EXPECT_LT(ratio, 2.0) << names[i];
  }
}

TEST(LocalizerTest, TileWithoutTheTraverseIsNeverLocalized) {
  for (int seed = 1; seed <= 6; ++seed) {
    SyntheticOptions o;
    o.path_length_m = 200;
    o.wrong_tile = true;
    o.seed = 200 + static_cast<std::uint64_t>(seed);
    const auto s = MakeSyntheticTraverse(o);
    const LocalizationResult r = Localize(s.input, LocalizeOptions{});
    EXPECT_FALSE(r.localized) << "seed " << seed << ": " << r.reason;
    EXPECT_EQ(r.decision, "not_localized");
    EXPECT_FALSE(r.reason.empty());
  }
}

TEST(LocalizerTest, LostModeOnAWrongTileIsNotLocalized) {
  SyntheticOptions o;
  o.path_length_m = 150;
  o.wrong_tile = true;
  o.margin_m = 80;
  o.seed = 300;
  const auto s = MakeSyntheticTraverse(o);
  LocalizeOptions lo;
  lo.lost = true;
  EXPECT_FALSE(Localize(s.input, lo).localized);
}

TEST(LocalizerTest, LostModeFindsATraverseFarFromItsPrior) {
  SyntheticOptions o;
  o.path_length_m = 250;
  o.prior_offset_m = 150;  // beyond the 2-sigma prior search
  o.prior_yaw_deg = 60;
  o.margin_m = 80;
  o.seed = 301;
  const auto s = MakeSyntheticTraverse(o);
  const LocalizationResult with_prior = Localize(s.input, LocalizeOptions{});
  EXPECT_FALSE(with_prior.localized) << with_prior.reason;
  LocalizeOptions lo;
  lo.lost = true;
  const LocalizationResult lost = Localize(s.input, lo);
  ASSERT_TRUE(lost.localized) << lost.reason;
  EXPECT_LT(HorizontalErrors(lost.T_map_body, s.truth_T_map_body).max_m, 0.5);
}

TEST(LocalizerTest, TwentySeedsPriorOffLocalizeWithinAMetreOrSayNotLocalized) {
  int localized = 0;
  for (int seed = 1; seed <= 20; ++seed) {
    SyntheticOptions o;
    o.path_length_m = 250;
    o.prior_offset_m = 30;
    o.prior_yaw_deg = seed % 2 ? 10 : -10;
    o.spurious_roi_fraction = 0.2;
    o.seed = 400 + static_cast<std::uint64_t>(seed);
    const auto s = MakeSyntheticTraverse(o);
    LocalizeOptions lo;
    lo.seed = static_cast<std::uint64_t>(seed);
    const LocalizationResult r = Localize(s.input, lo);
    if (!r.localized) continue;
    ++localized;
    EXPECT_LT(HorizontalErrors(r.T_map_body, s.truth_T_map_body).max_m, 1.0) << "seed " << seed << ": " << r.reason;
  }
  EXPECT_GE(localized, 18);  // says not_localized rarely on a tile that holds the traverse
}

TEST(LocalizerTest, WeakEvidenceIsNotLocalizedWithAReason) {
  SyntheticOptions o;
  o.path_length_m = 100;
  o.rock_density_per_m2 = 0.0015;  // a handful of rocks
  o.seed = 500;
  const auto s = MakeSyntheticTraverse(o);
  const LocalizationResult r = Localize(s.input, LocalizeOptions{});
  EXPECT_FALSE(r.localized);
  EXPECT_NE(r.reason.find("verified"), std::string::npos) << r.reason;
  EXPECT_EQ(r.T_map_body.size(), s.input.keyframes.size());
}

TEST(LocalizerTest, BadOptionsAndInputThrowInputError) {
  SyntheticOptions o;
  o.path_length_m = 30;
  auto s = MakeSyntheticTraverse(o);
  LocalizeOptions bad;
  bad.prior_sigma_m = -1;
  EXPECT_THROW(Localize(s.input, bad), InputError);
  bad = LocalizeOptions{};
  bad.min_inliers = 2;
  EXPECT_THROW(Localize(s.input, bad), InputError);
  LocalizationInput empty = s.input;
  empty.keyframes.clear();
  EXPECT_THROW(Localize(empty, LocalizeOptions{}), InputError);
  ASSERT_FALSE(s.input.landmarks.empty());
  LocalizationInput broken = s.input;
  broken.landmarks[0].observations[0].keyframe = static_cast<int>(broken.keyframes.size());
  EXPECT_THROW(Localize(broken, LocalizeOptions{}), InputError);
  broken = s.input;
  broken.pixel_scale_m = 0;
  EXPECT_THROW(Localize(broken, LocalizeOptions{}), InputError);
}

TEST(AssociationTest, AlignmentComposeAndInverse) {
  const Alignment2d a{0.3, {1, 2}}, b{-0.7, {4, -1}};
  const Eigen::Vector2d p(3, 5);
  EXPECT_LT((a.Compose(b).Apply(p) - a.Apply(b.Apply(p))).norm(), 1e-12);
  EXPECT_LT((a.Inverse().Apply(a.Apply(p)) - p).norm(), 1e-12);
}

TEST(AssociationTest, SizeCompatibility) {
  const LocalizeOptions o;
  EXPECT_TRUE(SizesCompatible(1.0, 1.3, o));
  EXPECT_FALSE(SizesCompatible(0.5, 2.5, o));
}

}  // namespace
}  // namespace rovernav::localize
