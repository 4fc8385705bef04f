#pragma once
// ROI feature vectors of 002_cc4ba08b552528cf.txt 3.2.1-3.2.2 (orbital) and 4.2 (rover): each ROI
// (its box with some context) resized to 20 x 20, then grey, RGB and HSV intensities, local
// entropy and a Gabor bank over sigma, theta and phase, concatenated per chosen feature set.
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rovernav::roi {

// Feature blocks (3.2.1); a feature set is a bit mask of them. kBlob is not in the paper: a few
// descriptors of the blob against its surroundings (size, shape, contrast to the local noise,
// the sunlit/shadow asymmetry along the shading direction), see BlobDescriptors.
enum FeatureBlock : unsigned { kGrey = 1, kRgb = 2, kHsv = 4, kEntropy = 8, kGabor = 16, kBlob = 32 };
inline constexpr unsigned kAllBlocks = kGrey | kRgb | kHsv | kEntropy | kGabor;  // the paper's five
inline constexpr unsigned kValidBlocks = kAllBlocks | kBlob;
inline constexpr unsigned kNumBlocks = 6;

// "grey+gabor+entropy" <-> bit mask (order of the names is kGrey, kRgb, kHsv, kEntropy, kGabor, kBlob).
std::string FeatureSetName(unsigned set);
// 0 when the name has an unknown block.
unsigned ParseFeatureSet(const std::string& name);

struct FeatureOptions {
  int patch_px = 20;                           // 3.2.2: every ROI resized to 20 x 20
  double context = 0.5;                        // box grown by this share of its size on each side ...
  int min_context_px = 2;                      // ... and at least this many pixels (2 px rocks need context)
  std::vector<double> gabor_sigmas_px = {2.0, 4.0};  // 3.2.1 Gabor bank, on the 20 x 20 patch
  int gabor_orientations = 4;                  // theta = k pi / n
  std::vector<double> gabor_phases_rad = {0.0, 1.5707963267948966};  // phi
  double gabor_wavelength_per_sigma = 2.0;     // lambda = this x sigma
  int ring_px = 3;                             // kBlob: width of the ring of background around the blob

  std::string Validate() const;
};

// The feature blocks of one ROI, each a flat vector, index = log2 of the FeatureBlock.
struct RoiFeatures {
  std::vector<std::vector<float>> blocks = std::vector<std::vector<float>>(kNumBlocks);
};

// Everything ExtractFeatures needs from one image, computed once per image.
struct FeatureImage {
  cv::Mat bgr8;      // CV_8UC3 (a grey image is replicated)
  cv::Mat grey8;     // CV_8U
  cv::Mat entropy;   // CV_32F local entropy (Eq. 1), bits; same size
  cv::Mat labels;    // CV_32S blob labels (BlobDetection::labels); empty: the blob is its whole box
  double noise_dn = 1;                 // robust image noise, DN (EstimateNoiseDn)
  cv::Point2d shading_dir{0, 0};       // unit (col, row) towards the sun; (0, 0): unknown
  cv::Mat relief_m;  // CV_32F on the image's grid: DEM minus its local median (DemReliefOnImage); empty: no DEM
};

// The DEM's local relief (each post minus the median of the window_posts x window_posts posts
// around it, no-data as 0) resampled bilinearly onto an image grid; both geotransforms north-up
// (GDAL order), in the same CRS. A rock of a post or more stands out; smooth ground does not.
cv::Mat DemReliefOnImage(const cv::Mat& dem32, const std::array<double, 6>& dem_gt, const std::array<double, 6>& image_gt,
                         cv::Size image_size, int window_posts = 5);

FeatureImage MakeFeatureImage(const cv::Mat& image8, const cv::Mat& entropy32);
// With the blob labels (for kBlob): the noise is estimated from the image; the shading direction
// stays unknown (its descriptors zero) until set with SunDirectionPx.
FeatureImage MakeFeatureImage(const cv::Mat& image8, const cv::Mat& entropy32, const cv::Mat& labels32);
// label: the blob's value in image.labels (0: the whole box is the blob).
RoiFeatures ExtractFeatures(const FeatureImage& image, const cv::Rect& box, const FeatureOptions& options,
                            int label = 0);

// Robust noise of an image: 1.4826 MAD of the difference to its 3 x 3 median, over a subsample, DN.
double EstimateNoiseDn(const cv::Mat& grey8);
// (col, row) unit vector towards the sun on a north-up image, the sun azimuth clockwise from north.
cv::Point2d SunDirectionPx(double sun_azimuth_deg);
// kBlob: log2 area, fill of the box, elongation, contrast of mean / min / max to the ring's median
// in noise units, ring spread in noise units, intensity moment along and across the shading
// direction, shadow-minus-sunlit brightness inside and just outside the blob along it
// (asinh-compressed), then the DEM relief under the blob, maximum and mean (asinh of 5 cm units;
// 0 without a DEM).
std::vector<float> BlobDescriptors(const FeatureImage& image, const cv::Rect& box, int label, const FeatureOptions& options);
// The chosen blocks concatenated, each block multiplied by its scale (scales indexed like blocks);
// kBlob's values are also multiplied one by one by blob_dim_scales when it is not empty.
std::vector<float> Concatenate(const RoiFeatures& features, unsigned set, const std::vector<float>& block_scales,
                               const std::vector<float>& blob_dim_scales = {});

}  // namespace rovernav::roi
