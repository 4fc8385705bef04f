#include "pipeline/sim_truth.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"
#include "geometry/crs.h"

namespace rovernav::pipeline {

std::vector<TruthRock> ReadTruthRocks(const std::filesystem::path& path) {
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
  for (const char* need : {"x_m", "y_m", "z_top_m", "lat_deg", "lon_deg", "diameter_m", "visible"})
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
      TruthRock r;
      r.x_m = std::stod(f[static_cast<std::size_t>(col["x_m"])]);
      r.y_m = std::stod(f[static_cast<std::size_t>(col["y_m"])]);
      r.z_top_m = std::stod(f[static_cast<std::size_t>(col["z_top_m"])]);
      r.lat_deg = std::stod(f[static_cast<std::size_t>(col["lat_deg"])]);
      r.lon_deg = std::stod(f[static_cast<std::size_t>(col["lon_deg"])]);
      r.diameter_m = std::stod(f[static_cast<std::size_t>(col["diameter_m"])]);
      r.height_m = col.count("height_m") ? std::stod(f[static_cast<std::size_t>(col["height_m"])]) : 0.0;
      r.visible = std::stoi(f[static_cast<std::size_t>(col["visible"])]) != 0;
      rocks.push_back(r);
    } catch (const std::exception&) {
      throw InputError(path.string() + ":" + std::to_string(line_no) + ": not a number");
    }
  }
  return rocks;
}

cv::Mat RockCentres(const std::vector<TruthRock>& rocks, double from_m, double below_m, const std::string& crs_wkt,
                    std::span<const double> gt, cv::Size size) {
  if (gt.size() != 6) throw InputError("RockCentres: a geotransform has 6 values");
  cv::Mat mask = cv::Mat::zeros(size, CV_8U);
  const CrsConverter crs(crs_wkt);
  for (const TruthRock& rock : rocks) {
    if (rock.diameter_m < from_m || rock.diameter_m >= below_m) continue;
    const Eigen::Vector2d en = crs.ProjectedFromGeodetic(rock.lat_deg, rock.lon_deg);
    const cv::Point pixel(static_cast<int>(std::lround((en.x() - gt[0]) / gt[1] - 0.5)),
                          static_cast<int>(std::lround((en.y() - gt[3]) / gt[5] - 0.5)));
    if (pixel.inside(cv::Rect(0, 0, size.width, size.height))) mask.at<std::uint8_t>(pixel) = 1;
  }
  return mask;
}

bool BoxHoldsMarkedPixel(const cv::Mat& mask8, const cv::Rect& box) {
  const cv::Rect inside = box & cv::Rect(0, 0, mask8.cols, mask8.rows);
  return !inside.empty() && cv::countNonZero(mask8(inside)) > 0;
}

}  // namespace rovernav::pipeline
