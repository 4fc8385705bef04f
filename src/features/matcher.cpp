#include "features/matcher.h"

#include <cmath>
#include <limits>

// The one index type used, not flann.hpp: its flann::Index instantiates every index type FLANN has.
#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_index.h>
#include <flann/util/random.h>
#include <opencv2/core/hal/intrin.hpp>

#include "features/upright_sift.h"

namespace rovernav::features {
namespace {

constexpr float kTiny = 1e-6f;  // makes 0 / 0 terms 0 without a branch

float ChiSquaredFloat(const float* a, const float* b) {
#if CV_SIMD
  cv::v_float32 acc = cv::vx_setzero_f32();
  const cv::v_float32 tiny = cv::vx_setall_f32(kTiny);
  constexpr int kLanes = cv::v_float32::nlanes;
  static_assert(kSiftDescriptorSize % kLanes == 0);
  for (int i = 0; i < kSiftDescriptorSize; i += kLanes) {
    const cv::v_float32 x = cv::vx_load(a + i), y = cv::vx_load(b + i);
    const cv::v_float32 d = x - y;
    acc += (d * d) / (x + y + tiny);
  }
  return cv::v_reduce_sum(acc);
#else
  float sum = 0;
  for (int i = 0; i < kSiftDescriptorSize; ++i) {
    const float d = a[i] - b[i];
    sum += d * d / (a[i] + b[i] + kTiny);
  }
  return sum;
#endif
}

bool PassesRatio(float best, float second, double ratio) {
  // The ratio applies to distances; chi2 is a squared distance, hence ratio^2.
  return second == std::numeric_limits<float>::infinity() || best < ratio * ratio * second;
}

// The two nearest train descriptors seen so far (for Lowe's ratio test).
struct TwoNearest {
  float best = std::numeric_limits<float>::infinity();
  float second = std::numeric_limits<float>::infinity();
  int best_index = -1;
  void Offer(float distance, int index) {
    if (distance < best) {
      second = best;
      best = distance;
      best_index = index;
    } else if (distance < second) {
      second = distance;
    }
  }
};

std::vector<Match> BruteForce(const cv::Mat& query, const cv::Mat& train, double ratio, MatchStats* stats) {
  std::vector<Match> matches;
  for (int q = 0; q < query.rows; ++q) {
    const float* a = query.ptr<float>(q);
    TwoNearest nearest;
    for (int t = 0; t < train.rows; ++t) nearest.Offer(ChiSquaredFloat(a, train.ptr<float>(t)), t);
    if (nearest.best_index >= 0 && train.rows >= 2 && PassesRatio(nearest.best, nearest.second, ratio)) {
      matches.push_back({q, nearest.best_index, nearest.best, nearest.second});
    }
  }
  if (stats) stats->pairs_compared += static_cast<std::int64_t>(query.rows) * train.rows;
  return matches;
}

std::vector<Match> Flann(const cv::Mat& query, const cv::Mat& train, const MatcherOptions& options,
                         MatchStats* stats) {
  std::vector<Match> matches;
  if (train.rows < 2 || query.rows == 0) return matches;
  cv::Mat train_c = train.isContinuous() ? train : train.clone();
  cv::Mat query_c = query.isContinuous() ? query : query.clone();
  flann::seed_random(options.flann_seed);
  flann::Matrix<float> dataset(train_c.ptr<float>(), train_c.rows, kSiftDescriptorSize);
  flann::KDTreeIndex<flann::ChiSquareDistance<float>> index(dataset, flann::KDTreeIndexParams(options.flann_trees));
  index.buildIndex();
  flann::Matrix<float> queries(query_c.ptr<float>(), query_c.rows, kSiftDescriptorSize);
  std::vector<int> indices_data(static_cast<std::size_t>(query.rows) * 2);
  std::vector<float> distances_data(indices_data.size());
  flann::Matrix<int> indices(indices_data.data(), query.rows, 2);
  flann::Matrix<float> distances(distances_data.data(), query.rows, 2);
  flann::SearchParams params(options.flann_checks);
  params.cores = 1;
  index.knnSearch(queries, indices, distances, 2, params);
  for (int q = 0; q < query.rows; ++q) {
    const int best = indices[q][0];
    if (best < 0 || indices[q][1] < 0) continue;
    if (PassesRatio(distances[q][0], distances[q][1], options.ratio)) {
      matches.push_back({q, best, distances[q][0], distances[q][1]});
    }
  }
  if (stats) stats->pairs_compared += static_cast<std::int64_t>(query.rows) * std::min(train.rows, options.flann_checks);
  return matches;
}

}  // namespace

std::string MatcherOptions::Validate() const {
  if (!(ratio > 0 && ratio <= 1)) return "matcher ratio must be in (0, 1]";
  if (flann_trees < 1) return "flann_trees must be >= 1";
  if (flann_checks < 1) return "flann_checks must be >= 1";
  return {};
}

float ChiSquaredDistance(const std::uint8_t* a, const std::uint8_t* b) {
  float sum = 0;
  for (int i = 0; i < kSiftDescriptorSize; ++i) {
    const int s = a[i] + b[i];
    if (s == 0) continue;
    const int d = a[i] - b[i];
    sum += static_cast<float>(d * d) / static_cast<float>(s);
  }
  return sum;
}

cv::Mat DescriptorsToFloat(const cv::Mat& descriptors_u8) {
  CV_Assert(descriptors_u8.empty() || (descriptors_u8.type() == CV_8U && descriptors_u8.cols == kSiftDescriptorSize));
  cv::Mat descriptors_f32;
  descriptors_u8.convertTo(descriptors_f32, CV_32F);
  return descriptors_f32;
}

std::vector<Match> MatchRatioTest(const cv::Mat& query_u8, const cv::Mat& train_u8, const MatcherOptions& options,
                                  MatchStats* stats) {
  const cv::Mat query = DescriptorsToFloat(query_u8), train = DescriptorsToFloat(train_u8);
  std::vector<Match> matches = options.type == MatcherType::kFlann ? Flann(query, train, options, stats)
                                                                   : BruteForce(query, train, options.ratio, stats);
  if (stats) {
    stats->queries += query.rows;
    stats->matches += static_cast<int>(matches.size());
  }
  return matches;
}

std::vector<Match> MatchGated(const cv::Mat& query_f32, const cv::Mat& train_f32, const CandidateFunction& candidates,
                              double ratio, MatchStats* stats) {
  std::vector<Match> matches;
  std::vector<int> list;
  std::int64_t compared = 0;
  for (int q = 0; q < query_f32.rows; ++q) {
    list.clear();
    candidates(q, &list);
    if (list.empty()) continue;
    const float* a = query_f32.ptr<float>(q);
    TwoNearest nearest;
    for (int t : list) nearest.Offer(ChiSquaredFloat(a, train_f32.ptr<float>(t)), t);
    compared += static_cast<std::int64_t>(list.size());
    if (PassesRatio(nearest.best, nearest.second, ratio))
      matches.push_back({q, nearest.best_index, nearest.best, nearest.second});
  }
  if (stats) {
    stats->pairs_compared += compared;
    stats->queries += query_f32.rows;
    stats->matches += static_cast<int>(matches.size());
  }
  return matches;
}

}  // namespace rovernav::features
