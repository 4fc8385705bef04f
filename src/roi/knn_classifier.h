#pragma once
// ROI classification of 002_cc4ba08b552528cf.txt 3.2.2-3.2.3 (orbital) and 4.2 (rover): PCA keeping
// 99 % of the variance, then k-NN, with k and the feature set chosen by leave-one-out accuracy
// among the candidates (k in {1, 5, 7, 11, 13}: odd, not a multiple of the three classes).
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "roi/roi_features.h"

namespace rovernav::roi {

// Class ids equal the simulator's label values (truth.json "labels").
enum RoiClass : int { kGroundClass = 0, kRockClass = 1, kOutcropClass = 2 };
inline constexpr int kNumClasses = 3;
const char* ClassName(int roi_class);  // "ground", "rock", "outcrop"
int ClassFromName(const std::string& name);  // ClassName's inverse; any other name is ground

struct TrainingSample {
  RoiFeatures features;
  int label = kGroundClass;
};

struct TrainOptions {
  std::vector<int> k_candidates = {1, 5, 7, 11, 13};  // 3.2.3
  std::vector<bool> weightings = {false};            // votes tried: false = majority (the paper), true = 1 / distance
  // The paper's sets, then the same with the blob descriptors (kBlob, not in the paper).
  std::vector<unsigned> feature_sets = {kHsv | kGabor | kEntropy, kGrey | kGabor | kEntropy, kGrey | kEntropy,
                                        kRgb | kHsv | kEntropy,   kGrey,                   kHsv,
                                        kGabor,                   kAllBlocks,              kBlob,
                                        kBlob | kGrey,            kBlob | kGabor | kEntropy, kBlob | kGrey | kGabor | kEntropy};
  double retained_variance = 0.99;  // 3.2.2: PCA keeps 99 % of the variance
  bool standardize_blob = false;    // kBlob descriptors scaled one by one to unit variance (lower LOO on atacama/rocky)
  int max_per_class = 80;           // seeded subsample per class: balances the classes (ground dominates); PCA and LOO cost grow with T^2
  std::uint64_t seed = 1;

  std::string Validate() const;
};

struct Prediction {
  int label = kGroundClass;
  double score = 0;  // share of the k neighbours voting for the label
};

class KnnModel {
 public:
  unsigned feature_set = 0;
  int k = 1;
  bool distance_weighted = false;   // votes weighted by 1 / distance
  std::vector<float> block_scales;  // per feature block (equal weight per block)
  std::vector<float> blob_dim_scales;  // per kBlob descriptor (TrainOptions::standardize_blob); empty: none
  cv::Mat mean;                     // 1 x N, CV_32F
  cv::Mat basis;                    // M x N principal axes, CV_32F
  cv::Mat train;                    // T x M projected training vectors
  std::vector<int> labels;          // T
  double loo_accuracy = 0;
  std::array<std::array<int, kNumClasses>, kNumClasses> loo_confusion{};  // [truth][predicted]

  // min_rock_share > 0 (not in the paper, whose vote is the majority): rock when at least this
  // share of the k votes is rock, else the majority of the other classes. Training is balanced
  // per class while a tile holds several false detections per rock, so the majority over-calls
  // rock; a share above one half is the operator's precision/recall setting.
  Prediction Predict(const RoiFeatures& features, double min_rock_share = 0) const;
  int dims() const { return basis.rows; }

  // Binary form for the store (CBOR, owned by src/roi). Deserialize throws InputError on a bad blob.
  std::vector<std::uint8_t> Serialize() const;
  static KnnModel Deserialize(const std::vector<std::uint8_t>& bytes, const std::string& what);
};

struct SelectionRow {
  unsigned feature_set = 0;
  int k = 0;
  int dims = 0;
  double loo_accuracy = 0;
  bool distance_weighted = false;
};

struct TrainResult {
  KnnModel model;
  std::vector<SelectionRow> table;              // every (feature set, k) tried
  std::array<int, kNumClasses> samples_per_class{};  // after subsampling
};

// Throws InputError when fewer than two classes or fewer than k_max + 1 samples are given.
TrainResult TrainKnn(const std::vector<TrainingSample>& samples, const TrainOptions& options);

}  // namespace rovernav::roi
