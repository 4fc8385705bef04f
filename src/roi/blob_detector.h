#pragma once
// Multiscale blob detection of 002_cc4ba08b552528cf.txt section 3.1 (orbital) and 4.1.1 (rover,
// larger sigmas and entropy neighbourhood): two-sigma speckle filter (3.1.1), Hessian eigenvalues
// outside 2 sigma of their distribution (3.1.2), local entropy (Eq. 1), OR, hole filling, minimum
// blob size, connected components.
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rovernav::roi {

struct BlobDetectorOptions {
  int two_sigma_window_px = 3;      // 3.1.1: neighbourhood side of the two-sigma filter
  int two_sigma_min_count = 4;      // 3.1.1: K, neighbours within mu +- 2 sigma needed to keep mu
  std::vector<double> hessian_sigmas_px = {1.0, 2.0, 4.0, 8.0};  // 3.1.2: Gaussian derivative scales
  double hessian_n_sigma = 2.0;     // 3.1.2: eigenvalues beyond mean +- n sigma are blob candidates
  bool robust_statistics = true;    // mean and sigma as median and 1.4826 MAD (not in the paper)
  int entropy_window_px = 9;        // Eq. 1 neighbourhood side (odd)
  int entropy_bins = 256;           // Eq. 1 intensity levels
  double entropy_n_sigma = 2.0;     // entropy above mean + n sigma is a candidate
  bool use_entropy = true;
  bool fill_holes = true;           // 3.1.3 binary filling
  bool separate_dark_blobs = true;  // dark Hessian blobs are components of their own (not in the paper)
  double pixel_scale_m = 0.25;      // ground size of a pixel (orbital) ...
  double min_blob_side_m = 0.5;     // ... and the minimum blob, 0.5 m x 0.5 m (3.1.3)
  int min_blob_area_px = 0;         // > 0 overrides the metric minimum (rover images)
  int max_blob_area_px = 0;         // > 0: larger components are dropped (0 = no limit)
  // Large blobs split (not in the paper): a component wider than split_blob_side_m squared holds a
  // small rock merged with the texture around it (entropy, coarse Hessian scales), so it is
  // replaced by its fine-scale Hessian cores (sigma <= split_core_max_sigma_px) and what remains.
  double split_blob_side_m = 0;     // 0: no split
  double split_core_max_sigma_px = 2.0;

  std::string Validate() const;  // empty when valid
  // Some Hessian scale is at most split_core_max_sigma_px (the split has cores to keep).
  bool HasSplitCoreScale() const;
};

struct Blob {
  int label = 0;                       // value in BlobDetection::labels
  cv::Rect box;                        // pixels
  int area_px = 0;
  cv::Point2d centroid_px;             // (col, row)
  std::vector<cv::Point2d> polygon_px; // outer contour (col, row)
};

struct BlobDetectionWorkload {
  long long pixels = 0;
  int scales = 0;
  int components = 0;        // before the size filter
  int blobs = 0;
};

struct BlobDetection {
  cv::Mat filtered;          // CV_32F after the two-sigma filter
  cv::Mat entropy;           // CV_32F local entropy, bits
  cv::Mat mask;              // CV_8U 255 where a blob is (after filling and size filter)
  cv::Mat labels;            // CV_32S component labels, 0 background, blobs[i] labelled i + 1
  std::vector<Blob> blobs;
  BlobDetectionWorkload workload;
};

// 3.1.1: Lee's two-sigma filter. Within each window the centre takes the mean of the values inside
// [mu - 2 sigma, mu + 2 sigma] when more than K of them are there, else the mean of its 8 neighbours.
cv::Mat TwoSigmaFilter(const cv::Mat& grey32, int window_px, int min_count);
// Eq. 1 over a window_px x window_px neighbourhood (sliding histogram), bits.
cv::Mat LocalEntropy(const cv::Mat& grey8, int window_px, int bins);
// 3.1.2: 255 where, at some scale, a scale-normalised Hessian eigenvalue is outside mean +- n sigma
// of its distribution with both eigenvalues of the same sign (a blob, bright or dark).
// fine_out: the same union over the scales up to fine_max_sigma_px only (each scale's threshold
// comes from its own distribution, so it equals a call with those scales).
cv::Mat HessianBlobMask(const cv::Mat& grey32, const std::vector<double>& sigmas_px, double n_sigma,
                        bool robust = true, cv::Mat* dark_out = nullptr, cv::Mat* fine_out = nullptr,
                        double fine_max_sigma_px = 0);
// Holes of a binary mask filled (flood fill of the background from the border).
cv::Mat FillHoles(const cv::Mat& mask8);
// Connected components of a mask with their boxes, centroids and outlines; smaller than min_area_px dropped.
std::vector<Blob> ConnectedBlobs(const cv::Mat& mask8, int min_area_px, int max_area_px, cv::Mat* labels_out);

// The whole chain of 3.1 on one 8-bit image (grey or BGR; colour is converted to grey).
BlobDetection DetectBlobs(const cv::Mat& image8, const BlobDetectorOptions& options);
// Same, with an extra candidate mask OR-ed in before filling (rover saliency) and an optional
// gate mask AND-ed after (rover V-disparity: above the ground line). Empty masks are ignored.
BlobDetection DetectBlobs(const cv::Mat& image8, const BlobDetectorOptions& options, const cv::Mat& extra_candidates,
                          const cv::Mat& gate);

}  // namespace rovernav::roi

namespace rovernav::roi {

// The truth class of a blob from a label image (0 ground, 1 rock, 2 outcrop, 255 ignored): rock
// when at least rock_share of its labelled pixels are rock, else outcrop when at least half are
// outcrop, else ground. Used for training labels and for scoring detections.
int TruthClassOfBlob(const cv::Mat& labels8, const cv::Mat& blob_labels32, const Blob& blob, double rock_share = 0.3);
// The same rule on pixel counts per label (ground, rock, outcrop), for regions that are not blobs.
int CoverageClass(const std::array<int, 3>& counts, double rock_share = 0.3);

// The diameter of the disc with the blob's area, sqrt(4 area / pi), pixels.
double EquivalentDiameterPx(const Blob& blob);

// Cast shadows displace a rock blob's centroid away from the sun: under a low sun the blob holds
// the rock and its shadow (section 3.1 segments image regions, not rocks). Measured on a tile with
// truth labels: for each rock blob, the centroid of the truth rock footprint it overlaps most (at
// least half of that footprint inside the blob), and the blob centroid's displacement from it per
// pixel of the blob's equivalent diameter; medians over the blobs (not in the paper).
struct ShadowShift {
  double along_per_diameter = 0;   // away from the sun
  double across_per_diameter = 0;  // perpendicular to it, counterclockwise on the image (a check: near 0)
  int rocks = 0;                   // blobs measured
};
// sun_dir_px: unit (col, row) towards the sun (SunDirectionPx); rock_label: the truth label of rocks.
ShadowShift MeasureShadowShift(const cv::Mat& truth_labels8, const BlobDetection& detection, const cv::Point2d& sun_dir_px,
                               int rock_label = 1);
// A blob's ground centre estimate: its centroid moved towards the sun by along_per_diameter times
// its equivalent diameter.
cv::Point2d ShadowCorrectedCentroid(const Blob& blob, const cv::Point2d& sun_dir_px, double along_per_diameter);

}  // namespace rovernav::roi
