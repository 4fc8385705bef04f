#pragma once
// The simulator's rock list (truth/rocks.csv, docs/simulator.md) as read by the ROI and hazard
// evaluations and by training on a simulator folder; the check that a truth folder belongs to the
// traverse being scored; the rule that pairs an orbital ROI with a truth rock.
#include <filesystem>
#include <initializer_list>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "geometry/crs.h"
#include "geometry/geo_transform.h"

namespace rovernav::eval {

struct TruthRock {
  long long id = 0;
  double x_m = 0, y_m = 0, z_top_m = 0, lat_deg = 0, lon_deg = 0, diameter_m = 0, height_m = 0;
  bool visible = false;
};

// The columns the ROI evaluation needs; the hazard evaluation asks for kHazardRockColumns.
inline constexpr std::initializer_list<const char*> kRoiRockColumns = {"x_m", "y_m", "z_top_m", "lat_deg",
                                                                       "lon_deg", "diameter_m", "visible"};
inline constexpr std::initializer_list<const char*> kHazardRockColumns = {"id", "x_m", "y_m", "diameter_m",
                                                                          "height_m"};

// InputError naming the file and line when it cannot be read, a `required` column is missing or a
// cell is not a number. Columns present but not required are read too; absent ones stay 0.
std::vector<TruthRock> ReadTruthRocks(const std::filesystem::path& path,
                                      std::initializer_list<const char*> required = kRoiRockColumns);

// A stored frame's truth pose as CheckTruthOfTraverse compares it with truth.json.
struct FrameTruthPosition {
  std::string rig;
  double timestamp_s = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // site frame
};

// InputError naming truth_dir/truth.json when it is missing, not JSON, or not the truth of the
// traverse named traverse_name: every frame given (the stored frames with a truth pose) must have
// a frame of the same rig and timestamp in truth.json, at the same position (within
// kTruthPoseToleranceM). Evaluations call it before scoring, so that another scene's truth folder
// is refused rather than scored against.
inline constexpr double kTruthPoseToleranceM = 1e-3;
void CheckTruthOfTraverse(const std::filesystem::path& truth_dir, const std::string& traverse_name,
                          const std::vector<FrameTruthPosition>& frames);

// Latitude/longitude to the pixel-centre indices (col, row) of a raster in a projected CRS
// (geometry/geo_transform.h). InputError for a geotransform that has not 6 values or a CRS that
// does not parse.
class GeodeticToPixel {
 public:
  GeodeticToPixel(const std::string& crs_wkt, std::span<const double> geotransform);
  cv::Point2d operator()(double lat_deg, double lon_deg) const;

 private:
  CrsConverter crs_;
  GeoTransform geo_;
};

// An 8-bit mask of the raster's size with 1 at the pixel holding the centre of every rock with a
// diameter in [from_m, below_m): rocks a detector can resolve (from_m about a pixel) but under the
// size limit below_m, which the ROI evaluation neither asks for nor counts as false detections (a
// "don't care", as KITTI's DontCare regions).
cv::Mat RockCentres(const std::vector<TruthRock>& rocks, double from_m, double below_m, const GeodeticToPixel& to_pixel,
                    cv::Size size);

// True when the box holds a set pixel of the mask.
bool BoxHoldsMarkedPixel(const cv::Mat& mask8, const cv::Rect& box);

// The rule that pairs an orbital ROI with a truth rock, shared by `eval roi`'s recall and each
// ROI's truth class so that the two agree: the box, grown by 1 px on each side, holds the pixel of
// the rock's centre, and its longest side is at most kMaxBoxSidePerDiameter times the rock's
// diameter (a blob merged over many rocks finds none). Training labels blobs by label coverage.
class RockMatcher {
 public:
  static constexpr double kMaxBoxSidePerDiameter = 3.0;
  struct Rock {
    cv::Point pixel;
    double diameter_m = 0;
  };
  // The rocks of at least min_diameter_m whose centre pixel lies in a raster of `size`.
  RockMatcher(const std::vector<TruthRock>& rocks, double min_diameter_m, double pixel_scale_m,
              const GeodeticToPixel& to_pixel, cv::Size size);
  const std::vector<Rock>& rocks() const { return rocks_; }
  bool Matches(const cv::Rect& box, const Rock& rock) const;
  bool MatchesAny(const cv::Rect& box) const;

 private:
  std::vector<Rock> rocks_;
  double pixel_scale_m_;
};

}  // namespace rovernav::eval
