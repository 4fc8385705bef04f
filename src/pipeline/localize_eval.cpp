#include "pipeline/localize_eval.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/raster.h"
#include "pipeline/localize_geo.h"
#include "pipeline/localize_stage.h"
#include "store/localize_table.h"

namespace rovernav::pipeline {
namespace {

struct Errors {
  double rms = 0, max = 0, final = 0;
};

Errors HorizontalErrors(const std::vector<Eigen::Vector3d>& estimate, const std::vector<Eigen::Vector3d>& truth) {
  Errors e;
  double sum2 = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double d = (estimate[k] - truth[k]).head<2>().norm();
    sum2 += d * d;
    e.max = std::max(e.max, d);
  }
  e.rms = std::sqrt(sum2 / static_cast<double>(truth.size()));
  e.final = (estimate.back() - truth.back()).head<2>().norm();
  return e;
}

// Top view over the orthoimage crop around the traverse: truth (green), VO alone (red), localized
// (cyan) with 1-sigma ellipses (yellow) every few keyframes.
std::string PlotTopView(const std::string& path, const GeoContext& geo, const store::TileRecord& tile,
                        const std::vector<Eigen::Vector3d>& truth, const std::vector<Eigen::Vector3d>& vo,
                        const std::vector<Eigen::Vector3d>& localized, const std::vector<Eigen::Matrix3d>& covariance) {
  std::vector<Eigen::Vector2d> all;
  auto to_px = [&](const Eigen::Vector3d& p) { return geo.MapToPixel(p); };
  for (const auto* track : {&truth, &vo, &localized}) {
    for (const auto& p : *track) all.push_back(to_px(p));
  }
  Eigen::Vector2d lo = all.front(), hi = all.front();
  for (const auto& p : all) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double margin = 0.08 * std::max(hi.x() - lo.x(), hi.y() - lo.y()) + 20;
  lo -= Eigen::Vector2d::Constant(margin);
  hi += Eigen::Vector2d::Constant(margin);
  constexpr int kSize = 900;
  const double scale = kSize / std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1.0});  // output px per tile px
  cv::Mat canvas(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
  std::string note = "over the orthoimage";
  try {
    cv::Mat pixels = io::ReadRasterPixels(tile.path);
    cv::Mat grey;
    if (pixels.depth() != CV_8U) {
      cv::normalize(pixels, grey, 0, 255, cv::NORM_MINMAX, CV_8U);
    } else {
      grey = pixels;
    }
    // Affine map from tile pixels to canvas pixels.
    cv::Mat affine = (cv::Mat_<double>(2, 3) << scale, 0, -lo.x() * scale, 0, scale, -lo.y() * scale);
    cv::Mat warped;
    cv::warpAffine(grey, warped, affine, cv::Size(kSize, kSize), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(255));
    cv::cvtColor(warped, canvas, cv::COLOR_GRAY2BGR);
  } catch (const Error& e) {
    note = std::string("no orthoimage behind it (") + e.what() + ")";
  }
  auto canvas_pt = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = (to_px(p) - lo) * scale;
    return cv::Point2d(q.x(), q.y());
  };
  auto draw = [&](const std::vector<Eigen::Vector3d>& track, const cv::Scalar& colour, int thickness) {
    for (std::size_t i = 1; i < track.size(); ++i) {
      cv::line(canvas, canvas_pt(track[i - 1]), canvas_pt(track[i]), colour, thickness, cv::LINE_AA);
    }
  };
  // Truth wide underneath, localized thin on top, so that both show where they agree.
  draw(vo, cv::Scalar(40, 40, 230), 2);
  draw(truth, cv::Scalar(40, 200, 40), 4);
  draw(localized, cv::Scalar(230, 200, 0), 1);
  // 1-sigma ellipses, exaggerated by the factor shown when they would be invisible.
  const double metres_per_canvas_px = tile.pixel_scale_m / scale;
  double largest_sigma = 0;
  for (const auto& c : covariance) largest_sigma = std::max(largest_sigma, std::sqrt(c.topLeftCorner<2, 2>().trace()));
  const double exaggeration = largest_sigma > 0 ? std::max(1.0, std::round(6 * metres_per_canvas_px / largest_sigma)) : 1.0;
  const std::size_t step = std::max<std::size_t>(1, localized.size() / 40);
  for (std::size_t k = 0; k < localized.size() && k < covariance.size(); k += step) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(covariance[k].topLeftCorner<2, 2>());
    const Eigen::Vector2d axes = eig.eigenvalues().cwiseMax(0).cwiseSqrt() * exaggeration / metres_per_canvas_px;
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    const double angle_deg = -std::atan2(major.y(), major.x()) * 180.0 / M_PI;  // canvas y points south
    cv::ellipse(canvas, cv::RotatedRect(canvas_pt(localized[k]), cv::Size2f(static_cast<float>(2 * axes[1]), static_cast<float>(2 * axes[0])),
                                        static_cast<float>(angle_deg)),
                cv::Scalar(0, 230, 255), 1, cv::LINE_AA);
  }
  char text[160];
  cv::putText(canvas, "truth", {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 200, 40), 2);
  cv::putText(canvas, "VO only", {80, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(40, 40, 230), 2);
  cv::putText(canvas, "localized", {180, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(230, 200, 0), 2);
  std::snprintf(text, sizeof text, "1-sigma ellipses x%.0f", exaggeration);
  cv::putText(canvas, text, {300, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 200, 230), 2);
  std::snprintf(text, sizeof text, "%.0f m across, north up", kSize * metres_per_canvas_px);
  cv::putText(canvas, text, {10, kSize - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(60, 60, 60), 2);
  if (!cv::imwrite(path, canvas)) throw InputError(path + ": cannot write the localization plot");
  std::snprintf(text, sizeof text, ", ellipses x%.0f", exaggeration);
  return note + text;
}

}  // namespace

LocalizeEvaluation EvaluateLocalization(store::Store& store, const LocalizeEvalOptions& options) {
  const std::string where = store.db().path();
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const auto run = store::FindLocalizationRun(store, traverse.id, options.run_id);
  if (!run) {
    throw InputError(where + ": traverse '" + traverse.name + "' has no localization run" +
                     (options.run_id ? " with id " + std::to_string(*options.run_id) : std::string()) +
                     "; run rovernav localize first");
  }
  const store::RigRecord rig = store.GetRig(run->rig_id);
  const std::vector<KeyframeRow> rows = LocalizationKeyframes(store, traverse, rig);
  LocalizeEvaluation e;
  e.run_id = run->run_id;
  e.decision = run->decision;
  e.reason = run->reason;
  e.ties = run->n_ties;
  e.solve_s = run->solve_s;
  e.keyframes = static_cast<int>(rows.size());
  std::vector<Eigen::Vector3d> truth, vo;
  std::map<std::int64_t, std::size_t> index;
  for (const KeyframeRow& r : rows) {
    if (!r.frame.T_site_body_truth) {
      throw InputError(where + ": frame " + std::to_string(r.frame.id.value) + " has no ground-truth pose");
    }
    index[r.frame.id.value] = truth.size();
    truth.push_back(r.frame.T_site_body_truth->translation());
  }
  if (truth.size() < 2) throw InputError(where + ": fewer than 2 keyframes to evaluate");
  // VO alone, anchored on the true first keyframe.
  const Rigid3d anchor = *rows.front().frame.T_site_body_truth * rows.front().vo.T_site_body.inverse();
  for (const KeyframeRow& r : rows) vo.push_back(anchor * r.vo.T_site_body.translation());
  const Errors vo_errors = HorizontalErrors(vo, truth);
  e.vo_only_rms_error_m = vo_errors.rms;
  e.vo_only_final_error_m = vo_errors.final;
  std::vector<Eigen::Vector3d> localized;
  std::vector<Eigen::Matrix3d> covariance;
  if (run->decision == "localized") {
    std::vector<Eigen::Vector3d> truth_of_pose;
    for (const store::LocalizedPoseRecord& p : store::ListLocalizedPoses(store, run->run_id)) {
      const auto it = index.find(p.frame_id.value);
      if (it == index.end()) continue;
      localized.push_back(p.T_map_body.translation());
      covariance.push_back(p.position_covariance);
      truth_of_pose.push_back(truth[it->second]);
    }
    if (localized.empty()) throw InputError(where + ": localization run " + std::to_string(run->run_id) + " has no poses");
    const Errors errors = HorizontalErrors(localized, truth_of_pose);
    e.rms_error_m = errors.rms;
    e.max_error_m = errors.max;
    e.final_error_m = errors.final;
  }
  if (!options.plot_path.empty()) {
    const store::TileRecord tile = store.GetTile(run->tile_id);
    const GeoContext geo(store.GetSite(traverse.site_id), tile);
    e.plot_note = PlotTopView(options.plot_path, geo, tile, truth, vo, localized, covariance);
  }
  return e;
}

}  // namespace rovernav::pipeline
