#include "roi/knn_classifier.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>

#include "core/error.h"

namespace rovernav::roi {
namespace {

// k-NN vote over neighbours sorted by squared distance: majority (or, weighted, the sum of
// 1 / distance), ties to the class of the nearest. min_rock_share > 0: see KnnModel::Predict.
Prediction Vote(const std::vector<std::pair<float, int>>& sorted, int k, bool weighted = false,
                double min_rock_share = 0) {
  std::array<double, kNumClasses> votes{};
  const int n = std::min<int>(k, static_cast<int>(sorted.size()));
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const auto& [d2, c] = sorted[static_cast<std::size_t>(i)];
    const double w = weighted ? 1.0 / (std::sqrt(static_cast<double>(d2)) + 1e-6) : 1.0;
    votes[static_cast<std::size_t>(c)] += w;
    total += w;
  }
  if (min_rock_share > 0 && total > 0) {
    const double rock_votes = votes[static_cast<std::size_t>(kRockClass)];
    if (rock_votes >= min_rock_share * total * (1 - 1e-12)) return {kRockClass, rock_votes / total};
    votes[static_cast<std::size_t>(kRockClass)] = -1;  // not rock: the best of the other classes
  }
  const double best_votes = *std::max_element(votes.begin(), votes.end());
  for (int i = 0; i < n; ++i) {
    const int c = sorted[static_cast<std::size_t>(i)].second;
    if (votes[static_cast<std::size_t>(c)] == best_votes) return {c, total > 0 ? best_votes / total : 0.0};
  }
  return {};
}

cv::Mat DataMatrix(const std::vector<const TrainingSample*>& samples, unsigned set, const std::vector<float>& scales,
                   const std::vector<float>& blob_dim_scales) {
  const std::size_t n = Concatenate(samples[0]->features, set, scales, blob_dim_scales).size();
  cv::Mat data(static_cast<int>(samples.size()), static_cast<int>(n), CV_32F);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::vector<float> v = Concatenate(samples[i]->features, set, scales, blob_dim_scales);
    if (v.size() != n) throw InputError("ROI feature vectors of different lengths");
    std::copy(v.begin(), v.end(), data.ptr<float>(static_cast<int>(i)));
  }
  return data;
}

std::vector<float> MatValues(const cv::Mat& m) {
  const cv::Mat c = m.isContinuous() ? m : m.clone();
  return {c.ptr<float>(), c.ptr<float>() + c.total()};
}

cv::Mat MatFrom(const nlohmann::json& j, const std::string& what) {
  const int rows = j.at("rows").get<int>(), cols = j.at("cols").get<int>();
  const std::vector<float> v = j.at("data").get<std::vector<float>>();
  if (rows < 0 || cols < 0 || v.size() != static_cast<std::size_t>(rows) * cols) throw InputError(what + ": bad matrix shape");
  cv::Mat m(rows, cols, CV_32F);
  std::copy(v.begin(), v.end(), m.ptr<float>());
  return m;
}

nlohmann::json MatJson(const cv::Mat& m) { return {{"rows", m.rows}, {"cols", m.cols}, {"data", MatValues(m)}}; }

}  // namespace

const char* ClassName(int roi_class) {
  switch (roi_class) {
    case kRockClass: return "rock";
    case kOutcropClass: return "outcrop";
    default: return "ground";
  }
}

int ClassFromName(const std::string& name) {
  return name == "rock" ? kRockClass : name == "outcrop" ? kOutcropClass : kGroundClass;
}

std::string TrainOptions::Validate() const {
  if (k_candidates.empty()) return "k_candidates is empty";
  for (int k : k_candidates)
    if (k < 1) return "k candidates must be >= 1";
  if (feature_sets.empty()) return "feature_sets is empty";
  for (unsigned s : feature_sets)
    if (s == 0 || (s & ~kValidBlocks)) return "bad feature set";
  if (!(retained_variance > 0 && retained_variance <= 1)) return "retained_variance must be in (0, 1]";
  if (max_per_class < 2) return "max_per_class must be >= 2";
  if (weightings.empty()) return "weightings is empty";
  return "";
}

Prediction KnnModel::Predict(const RoiFeatures& features, double min_rock_share) const {
  if (!(min_rock_share >= 0 && min_rock_share <= 1)) throw InputError("the rock vote share must be in [0, 1]");
  const std::vector<float> v = Concatenate(features, feature_set, block_scales, blob_dim_scales);
  if (static_cast<int>(v.size()) != mean.cols) throw InputError("ROI feature vector does not match the model's length");
  cv::Mat x(1, mean.cols, CV_32F, const_cast<float*>(v.data()));
  const cv::Mat p = (x - mean) * basis.t();
  std::vector<std::pair<float, int>> d(static_cast<std::size_t>(train.rows));
  for (int i = 0; i < train.rows; ++i) d[static_cast<std::size_t>(i)] = {static_cast<float>(cv::norm(p, train.row(i), cv::NORM_L2SQR)), labels[static_cast<std::size_t>(i)]};
  const int n = std::min<int>(k, train.rows);
  std::partial_sort(d.begin(), d.begin() + n, d.end());
  d.resize(static_cast<std::size_t>(n));
  return Vote(d, k, distance_weighted, min_rock_share);
}

std::vector<std::uint8_t> KnnModel::Serialize() const {
  nlohmann::json j = {{"format", "rovernav-roi-knn/1"},
                      {"feature_set", FeatureSetName(feature_set)},
                      {"k", k},
                      {"distance_weighted", distance_weighted},
                      {"block_scales", block_scales},
                      {"blob_dim_scales", blob_dim_scales},
                      {"mean", MatJson(mean)},
                      {"basis", MatJson(basis)},
                      {"train", MatJson(train)},
                      {"labels", labels},
                      {"loo_accuracy", loo_accuracy},
                      {"loo_confusion", loo_confusion}};
  return nlohmann::json::to_cbor(j);
}

KnnModel KnnModel::Deserialize(const std::vector<std::uint8_t>& bytes, const std::string& what) {
  KnnModel m;
  try {
    const nlohmann::json j = nlohmann::json::from_cbor(bytes);
    if (j.value("format", "") != "rovernav-roi-knn/1") throw InputError(what + ": not a rovernav ROI model");
    m.feature_set = ParseFeatureSet(j.at("feature_set").get<std::string>());
    m.k = j.at("k").get<int>();
    m.distance_weighted = j.value("distance_weighted", false);
    m.block_scales = j.at("block_scales").get<std::vector<float>>();
    if (j.contains("blob_dim_scales")) m.blob_dim_scales = j.at("blob_dim_scales").get<std::vector<float>>();
    m.mean = MatFrom(j.at("mean"), what + " mean");
    m.basis = MatFrom(j.at("basis"), what + " basis");
    m.train = MatFrom(j.at("train"), what + " train");
    m.labels = j.at("labels").get<std::vector<int>>();
    m.loo_accuracy = j.at("loo_accuracy").get<double>();
    m.loo_confusion = j.at("loo_confusion").get<std::array<std::array<int, kNumClasses>, kNumClasses>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": malformed ROI model (" + e.what() + ")");
  }
  if (m.feature_set == 0 || m.k < 1 || m.basis.cols != m.mean.cols || m.train.cols != m.basis.rows ||
      m.labels.size() != static_cast<std::size_t>(m.train.rows) || m.train.rows == 0)
    throw InputError(what + ": inconsistent ROI model");
  for (int l : m.labels)
    if (l < 0 || l >= kNumClasses) throw InputError(what + ": bad class label in the model");
  return m;
}

TrainResult TrainKnn(const std::vector<TrainingSample>& all, const TrainOptions& options) {
  if (const std::string problem = options.Validate(); !problem.empty()) throw InputError("ROI training options: " + problem);
  // Seeded subsample per class.
  std::array<std::vector<const TrainingSample*>, kNumClasses> by_class;
  for (const TrainingSample& s : all) {
    if (s.label < 0 || s.label >= kNumClasses) throw InputError("training sample with class " + std::to_string(s.label));
    by_class[static_cast<std::size_t>(s.label)].push_back(&s);
  }
  std::mt19937_64 rng(options.seed);
  std::vector<const TrainingSample*> samples;
  TrainResult result;
  int classes_present = 0;
  for (int c = 0; c < kNumClasses; ++c) {
    auto& v = by_class[static_cast<std::size_t>(c)];
    std::shuffle(v.begin(), v.end(), rng);
    if (static_cast<int>(v.size()) > options.max_per_class) v.resize(static_cast<std::size_t>(options.max_per_class));
    result.samples_per_class[static_cast<std::size_t>(c)] = static_cast<int>(v.size());
    classes_present += !v.empty();
    samples.insert(samples.end(), v.begin(), v.end());
  }
  const int k_max = *std::max_element(options.k_candidates.begin(), options.k_candidates.end());
  if (classes_present < 2) throw InputError("ROI training needs samples of at least two classes");
  if (static_cast<int>(samples.size()) < k_max + 1)
    throw InputError("ROI training needs at least " + std::to_string(k_max + 1) + " samples, got " + std::to_string(samples.size()));

  // Equal weight per feature block: each block scaled to unit total standard deviation.
  std::vector<float> scales(kNumBlocks, 1.0f);
  for (unsigned b = 0; b < kNumBlocks; ++b) {
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (const TrainingSample* s : samples)
      for (float v : s->features.blocks[b]) {
        sum += v;
        sum2 += static_cast<double>(v) * v;
        ++n;
      }
    if (n == 0) continue;
    const double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
    const double dims = static_cast<double>(n) / samples.size();
    scales[b] = var > 1e-12 ? static_cast<float>(1.0 / std::sqrt(var * dims)) : 1.0f;
  }

  // kBlob's descriptors have different units (log area, shares, noise-scaled contrasts): each to
  // unit variance, times 1 / sqrt(dims) so that the block keeps unit total weight.
  std::vector<float> blob_dim_scales;
  const std::size_t blob_dims = samples[0]->features.blocks[5].size();
  if (options.standardize_blob && blob_dims > 0) {
    std::vector<double> sum(blob_dims, 0), sum2(blob_dims, 0);
    for (const TrainingSample* s : samples) {
      if (s->features.blocks[5].size() != blob_dims) throw InputError("ROI blob descriptors of different lengths");
      for (std::size_t d = 0; d < blob_dims; ++d) {
        sum[d] += s->features.blocks[5][d];
        sum2[d] += static_cast<double>(s->features.blocks[5][d]) * s->features.blocks[5][d];
      }
    }
    blob_dim_scales.assign(blob_dims, 0.0f);
    for (std::size_t d = 0; d < blob_dims; ++d) {
      const double mean = sum[d] / samples.size(), var = std::max(0.0, sum2[d] / samples.size() - mean * mean);
      // A constant descriptor (e.g. no sun direction) carries nothing: weight 0.
      blob_dim_scales[d] = var > 1e-12 ? static_cast<float>(1.0 / std::sqrt(var * blob_dims)) : 0.0f;
    }
    scales[5] = 1.0f;
  }

  const int t = static_cast<int>(samples.size());
  double best_accuracy = -1;
  for (unsigned set : options.feature_sets) {
    const cv::Mat data = DataMatrix(samples, set, scales, blob_dim_scales);
    // All components, then the fewest whose eigenvalues reach retained_variance of the total
    // (cv::PCA's own retainedVariance keeps one component fewer than that).
    cv::PCA pca(data, cv::noArray(), cv::PCA::DATA_AS_ROW, 0);
    const double total = cv::sum(pca.eigenvalues)[0];
    int keep = 0;
    for (double cumulative = 0; keep < pca.eigenvalues.rows && cumulative < options.retained_variance * total * (1 - 1e-9); ++keep)
      cumulative += pca.eigenvalues.at<float>(keep);
    pca.eigenvectors = pca.eigenvectors.rowRange(0, std::max(1, keep)).clone();
    pca.eigenvalues = pca.eigenvalues.rowRange(0, std::max(1, keep)).clone();
    const cv::Mat projected = pca.project(data);
    // Leave-one-out (3.2.3): each sample classified by the others, for every k at once.
    std::vector<std::vector<std::pair<float, int>>> neighbours(static_cast<std::size_t>(t));
    for (int i = 0; i < t; ++i) {
      std::vector<std::pair<float, int>> d;
      d.reserve(static_cast<std::size_t>(t));
      for (int j = 0; j < t; ++j)
        if (j != i) d.push_back({static_cast<float>(cv::norm(projected.row(i), projected.row(j), cv::NORM_L2SQR)), samples[static_cast<std::size_t>(j)]->label});
      std::partial_sort(d.begin(), d.begin() + k_max, d.end());
      d.resize(static_cast<std::size_t>(k_max));
      neighbours[static_cast<std::size_t>(i)] = std::move(d);
    }
    for (int weighting = 0; weighting < static_cast<int>(options.weightings.size()); ++weighting)
    for (int k : options.k_candidates) {
      const bool weighted = options.weightings[static_cast<std::size_t>(weighting)];
      std::array<std::array<int, kNumClasses>, kNumClasses> confusion{};
      int correct = 0;
      for (int i = 0; i < t; ++i) {
        const int truth = samples[static_cast<std::size_t>(i)]->label;
        const int predicted = Vote(neighbours[static_cast<std::size_t>(i)], k, weighted).label;
        ++confusion[static_cast<std::size_t>(truth)][static_cast<std::size_t>(predicted)];
        correct += predicted == truth;
      }
      const double accuracy = static_cast<double>(correct) / t;
      result.table.push_back({set, k, pca.eigenvectors.rows, accuracy, weighted});
      if (accuracy > best_accuracy) {  // strict: ties keep the earlier (smaller k, earlier set)
        best_accuracy = accuracy;
        KnnModel& m = result.model;
        m.feature_set = set;
        m.k = k;
        m.distance_weighted = weighted;
        m.block_scales = scales;
        m.blob_dim_scales = blob_dim_scales;
        m.mean = pca.mean.clone();
        m.basis = pca.eigenvectors.clone();
        m.train = projected.clone();
        m.labels.clear();
        for (const TrainingSample* s : samples) m.labels.push_back(s->label);
        m.loo_accuracy = accuracy;
        m.loo_confusion = confusion;
      }
    }
  }
  return result;
}

}  // namespace rovernav::roi
