// Orbital ROI extraction over a 2000 x 2000 tile (002_cc4ba08b552528cf.txt section 3.1-3.2.2;
// issue 8 target: <= 10 s on one core): two-sigma filter, four Hessian scales, local entropy,
// fill, components, and the feature vectors of every ROI (the paper's blocks and kBlob). The tile: seeded noisy ground at
// 0.25 m/px with 3000 dark rocks of 0.5-2 m and 40 bright salars of 3-10 m radius.
// Peer, in the same run: OpenCV's SimpleBlobDetector on the same tile (its default blob
// extraction: thresholds, contours, filters). Single-threaded (cv::setNumThreads(1)); medians.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "roi/blob_detector.h"
#include "roi/roi_features.h"

namespace {

using namespace rovernav;

const cv::Mat& Tile() {
  static const cv::Mat tile = [] {
    std::mt19937_64 rng(8);
    cv::Mat img(2000, 2000, CV_32F);
    cv::randn(img, 100, 3);
    std::uniform_real_distribution<double> u(0, 2000), r_rock(1, 4), r_salar(12, 40);
    for (int i = 0; i < 40; ++i)
      cv::circle(img, cv::Point(static_cast<int>(u(rng)), static_cast<int>(u(rng))), static_cast<int>(r_salar(rng)),
                 cv::Scalar(190), cv::FILLED, cv::LINE_AA);
    for (int i = 0; i < 3000; ++i)
      cv::circle(img, cv::Point(static_cast<int>(u(rng)), static_cast<int>(u(rng))), static_cast<int>(r_rock(rng)),
                 cv::Scalar(55), cv::FILLED, cv::LINE_AA);
    cv::Mat out;
    img.convertTo(out, CV_8U);
    return out;
  }();
  return tile;
}

void BM_OrbitalExtraction(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& tile = Tile();
  const roi::BlobDetectorOptions options;  // 0.25 m/px, 0.5 m minimum blob
  const roi::FeatureOptions features;
  int blobs = 0;
  for (auto _ : state) {
    const roi::BlobDetection d = roi::DetectBlobs(tile, options);
    roi::FeatureImage fi = roi::MakeFeatureImage(tile, d.entropy, d.labels);
    fi.shading_dir = roi::SunDirectionPx(135.0);  // the blob block's shading descriptors too
    std::size_t dims = 0;
    for (const roi::Blob& b : d.blobs) dims += roi::ExtractFeatures(fi, b.box, features, b.label).blocks[4].size();
    benchmark::DoNotOptimize(dims);
    blobs = static_cast<int>(d.blobs.size());
  }
  state.counters["blobs"] = blobs;
}
BENCHMARK(BM_OrbitalExtraction)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_OpenCvSimpleBlobDetector(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat& tile = Tile();
  cv::SimpleBlobDetector::Params p;
  p.minArea = 4;
  p.filterByCircularity = p.filterByConvexity = p.filterByInertia = false;
  const cv::Ptr<cv::SimpleBlobDetector> detector = cv::SimpleBlobDetector::create(p);
  int blobs = 0;
  for (auto _ : state) {
    std::vector<cv::KeyPoint> keypoints;
    detector->detect(tile, keypoints);
    blobs = static_cast<int>(keypoints.size());
  }
  state.counters["blobs"] = blobs;
}
BENCHMARK(BM_OpenCvSimpleBlobDetector)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.aggregate_name != "median") continue;
      const double seconds = run.GetAdjustedCPUTime() / 1e3;  // kMillisecond; CPU time (shared machine)
      if (run.run_name.function_name == "BM_OrbitalExtraction") ours_s_ = seconds;
      if (run.run_name.function_name == "BM_OpenCvSimpleBlobDetector") peer_s_ = seconds;
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (ours_s_ > 0 && peer_s_ > 0) {
      std::printf("orbital ROI extraction, 2000x2000, 1 thread: %.2f s CPU (median; target <= 10 s)\n", ours_s_);
      std::printf("OpenCV SimpleBlobDetector: %.2f s; ratio ours/peer = %.2fx\n", peer_s_, ours_s_ / peer_s_);
    }
  }

 private:
  double ours_s_ = 0, peer_s_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
