#include "eval/sim_truth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "sim/truth_layout.h"

namespace rovernav::eval {

void CheckTruthOfTraverse(const std::filesystem::path& truth_dir, const std::string& traverse_name,
                          const std::vector<FrameTruthPosition>& frames) {
  const std::filesystem::path index_path = truth_dir / sim::kTruthIndex;
  if (!std::filesystem::is_regular_file(index_path)) {
    throw InputError(index_path.string() + ": missing (is --truth the simulator's truth/ folder?)");
  }
  // (rig, timestamp) -> truth position of truth.json's frames.
  std::map<std::pair<std::string, double>, Eigen::Vector3d> truth_positions;
  try {
    const nlohmann::json index = nlohmann::json::parse(ReadFileText(index_path));
    for (const auto& f : index.at("frames")) {
      const auto& p = f.at("truth_pose").at("position");
      truth_positions[{f.at("rig").get<std::string>(), f.at("timestamp_s").get<double>()}] =
          Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>());
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(index_path.string() + ": not the simulator's truth index (" + e.what() + ")");
  }
  for (const FrameTruthPosition& f : frames) {
    const std::string& rig = f.rig;
    char when[64];
    std::snprintf(when, sizeof when, "%.3f", f.timestamp_s);
    const auto it = truth_positions.find({rig, f.timestamp_s});
    if (it == truth_positions.end()) {
      throw InputError(index_path.string() + ": not the truth of traverse '" + traverse_name +
                       "' (no frame of rig " + rig + " at " + when + " s)");
    }
    const double off_m = (it->second - f.position).norm();
    if (!(off_m <= kTruthPoseToleranceM)) {
      char off[32];
      std::snprintf(off, sizeof off, "%.3f", off_m);
      throw InputError(index_path.string() + ": not the truth of traverse '" + traverse_name +
                       "' (its frame of rig " + rig + " at " + when + " s is " + off +
                       " m from the stored truth pose)");
    }
  }
}

std::vector<TruthRock> ReadTruthRocks(const std::filesystem::path& path, std::initializer_list<const char*> required) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string() + ": cannot read (is --truth the simulator's truth/ folder?)");
  std::string line;
  std::getline(in, line);
  std::map<std::string, int> col;
  {
    std::stringstream header(line);
    std::string name;
    for (int i = 0; std::getline(header, name, ','); ++i) col[name] = i;
  }
  for (const char* need : required)
    if (!col.count(need)) throw InputError(path.string() + ": no column '" + need + "'");
  std::vector<TruthRock> rocks;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream row(line);
    std::string cell;
    while (std::getline(row, cell, ',')) f.push_back(cell);
    if (f.size() < col.size()) throw InputError(path.string() + ":" + std::to_string(line_no) + ": too few columns");
    try {
      auto number = [&](const char* name) {
        const auto it = col.find(name);
        return it == col.end() ? 0.0 : std::stod(f[static_cast<std::size_t>(it->second)]);
      };
      TruthRock r;
      if (const auto it = col.find("id"); it != col.end()) r.id = std::stoll(f[static_cast<std::size_t>(it->second)]);
      r.x_m = number("x_m");
      r.y_m = number("y_m");
      r.z_top_m = number("z_top_m");
      r.lat_deg = number("lat_deg");
      r.lon_deg = number("lon_deg");
      r.diameter_m = number("diameter_m");
      r.height_m = number("height_m");
      r.visible = number("visible") != 0;
      rocks.push_back(r);
    } catch (const std::exception&) {
      throw InputError(path.string() + ":" + std::to_string(line_no) + ": not a number");
    }
  }
  return rocks;
}

GeodeticToPixel::GeodeticToPixel(const std::string& crs_wkt, std::span<const double> geotransform)
    : crs_(crs_wkt), geo_(GeoTransform::FromValues(geotransform)) {}

cv::Point2d GeodeticToPixel::operator()(double lat_deg, double lon_deg) const {
  const Eigen::Vector2d en = crs_.ProjectedFromGeodetic(lat_deg, lon_deg);
  const Eigen::Vector2d pixel = geo_.PixelOfProjected(en.x(), en.y());
  return cv::Point2d(pixel.x(), pixel.y());
}

namespace {

// The pixel holding the rock's centre, if it lies in a raster of `size`.
std::optional<cv::Point> CentrePixel(const TruthRock& rock, const GeodeticToPixel& to_pixel, cv::Size size) {
  const cv::Point2d p = to_pixel(rock.lat_deg, rock.lon_deg);
  const cv::Point pixel(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
  if (!pixel.inside(cv::Rect(0, 0, size.width, size.height))) return std::nullopt;
  return pixel;
}

}  // namespace

cv::Mat RockCentres(const std::vector<TruthRock>& rocks, double from_m, double below_m, const GeodeticToPixel& to_pixel,
                    cv::Size size) {
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  for (const TruthRock& rock : rocks) {
    if (rock.diameter_m < from_m || rock.diameter_m >= below_m) continue;
    if (const auto pixel = CentrePixel(rock, to_pixel, size)) mask.at<std::uint8_t>(*pixel) = 1;
  }
  return mask;
}

bool BoxHoldsMarkedPixel(const cv::Mat& mask8, const cv::Rect& box) {
  const cv::Rect inside = box & cv::Rect(0, 0, mask8.cols, mask8.rows);
  return !inside.empty() && cv::countNonZero(mask8(inside)) > 0;
}

RockMatcher::RockMatcher(const std::vector<TruthRock>& rocks, double min_diameter_m, double pixel_scale_m,
                         const GeodeticToPixel& to_pixel, cv::Size size)
    : pixel_scale_m_(pixel_scale_m) {
  for (const TruthRock& rock : rocks) {
    if (rock.diameter_m < min_diameter_m) continue;
    if (const auto pixel = CentrePixel(rock, to_pixel, size)) rocks_.push_back({*pixel, rock.diameter_m});
  }
}

bool RockMatcher::Matches(const cv::Rect& box, const Rock& rock) const {
  const double longest_side_m = std::max(box.width, box.height) * pixel_scale_m_;
  return cv::Rect(box.x - 1, box.y - 1, box.width + 2, box.height + 2).contains(rock.pixel) &&
         longest_side_m <= kMaxBoxSidePerDiameter * rock.diameter_m;
}

bool RockMatcher::MatchesAny(const cv::Rect& box) const {
  return std::any_of(rocks_.begin(), rocks_.end(), [&](const Rock& rock) { return Matches(box, rock); });
}

}  // namespace rovernav::eval
