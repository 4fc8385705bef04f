// The dense point back-end of the obstacle detector (not in 001_e93c7ad28761889e.txt, whose 2.2.2
// triangulates FAST corners): cv::StereoBM or cv::StereoSGBM on the rectified pair, a grid of its
// disparities triangulated through the one disparity-to-point conversion
// (geometry/rectified_stereo.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "hazard/detector_steps.h"

namespace rovernav::hazard {

double RectifiedGroundPlane::DisparityPx(double u, double v) const {
  const Eigen::Vector3d ray = R_body_rect * Eigen::Vector3d((u - cx_left) / fx, (v - cy) / fy, 1);
  if (!(ray.z() < 0) || !(camera_height_m > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double depth_m = camera_height_m / -ray.z();  // rectified z of the ground point
  return fx * baseline_m / depth_m + (cx_left - cx_right);
}

bool RectifiedGroundPlane::SeenByRight(double u, double v) const {
  const double d = DisparityPx(u, v);
  return std::isnan(d) || u - d >= 0;
}

namespace detail {
namespace {

// cv::stereoRectify on the calibration, with the remap tables. The boxes (left-image pixels) are
// used as they are on the rectified left image, which is close for a well-aligned rig.
void RectifyByOpenCv(const StereoRig& rig, DenseStereo& s) {
  auto to_cv = [](const PinholeIntrinsics& in, cv::Mat* K, cv::Mat* D) {
    *K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.cx, 0, in.fy, in.cy, 0, 0, 1);
    *D = (cv::Mat_<double>(1, 5) << in.distortion[0], in.distortion[1], in.distortion[2], in.distortion[3],
          in.distortion[4]);
  };
  cv::Mat K1, D1, K2, D2, R, T, R1, R2, P1, P2, Q;
  to_cv(rig.left, &K1, &D1);
  to_cv(rig.right, &K2, &D2);
  const Eigen::Matrix3d rotation = rig.T_right_left.rotation();
  const Eigen::Vector3d translation = rig.T_right_left.translation();
  R = (cv::Mat_<double>(3, 3) << rotation(0, 0), rotation(0, 1), rotation(0, 2), rotation(1, 0), rotation(1, 1),
       rotation(1, 2), rotation(2, 0), rotation(2, 1), rotation(2, 2));
  T = (cv::Mat_<double>(3, 1) << translation.x(), translation.y(), translation.z());
  const cv::Size size(rig.left.width, rig.left.height);
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0, size);
  if (!(P2.at<double>(0, 3) < 0)) {
    throw InputError("obstacle detector rig: the right camera is not to the right of the left one after "
                     "rectification (dense disparity needs a horizontal rig; use the sparse path)");
  }
  cv::initUndistortRectifyMap(K1, D1, R1, P1, size, CV_16SC2, s.map_left_1, s.map_left_2);
  cv::initUndistortRectifyMap(K2, D2, R2, P2, size, CV_16SC2, s.map_right_1, s.map_right_2);
  s.remap = true;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s.R_left_rect(r, c) = R1.at<double>(c, r);  // transpose: rect -> left
  }
  s.rect = {P1.at<double>(0, 0), P1.at<double>(1, 1), P1.at<double>(0, 2), P2.at<double>(0, 2), P1.at<double>(1, 2),
            -P2.at<double>(0, 3) / P2.at<double>(0, 0)};
}

// The matcher's disparities (CV_16S, x16, < 0 invalid) of rows [y0, y1), the pair padded on the left
// by `pad` columns so that boxes at the left border get disparities too (the matchers leave that many
// columns invalid); or the given depth map in the same encoding.
cv::Mat BandDisparity(const DenseStereo& s, const cv::Mat& left_rect, const cv::Mat& right_rect,
                      const cv::Mat& depth_left_m, int y0, int y1, int pad, Workload& work) {
  cv::Mat disparity;
  if (depth_left_m.empty()) {
    cv::Mat left_band, right_band;
    cv::copyMakeBorder(left_rect.rowRange(y0, y1), left_band, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(right_rect.rowRange(y0, y1), right_band, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    s.matcher->compute(left_band, right_band, disparity);
    work.disparity_ops += static_cast<std::int64_t>(left_band.total()) * s.disparities;
    return disparity;
  }
  // A rectified rig: the rectified image is the left image.
  disparity.create(y1 - y0, left_rect.cols + pad, CV_16S);
  disparity.setTo(-16);
  for (int v = y0; v < y1; ++v) {
    const float* z = depth_left_m.ptr<float>(v);
    std::int16_t* row = disparity.ptr<std::int16_t>(v - y0) + pad;
    for (int u = 0; u < left_rect.cols; ++u) {
      if (z[u] > 0) row[u] = cv::saturate_cast<std::int16_t>(16 * s.rect.DisparityOfDepth(z[u]));
    }
  }
  return disparity;
}

}  // namespace

// Either matcher drops disparity blobs smaller than this (px) as mismatches.
constexpr int kSpeckleWindowPx = 40;

DenseStereo SetUpDenseStereo(const StereoRig& rig, const DetectorOptions::Dense& o) {
  DenseStereo s;
  if (IsRectified(rig)) {
    s.rect = RectifiedStereo::Of(rig);
  } else {
    RectifyByOpenCv(rig, s);
  }
  s.ground_plane = {rig.T_body_left.rotation() * s.R_left_rect,
                    rig.T_body_left.translation().z(),
                    s.rect.fx,
                    s.rect.fy,
                    s.rect.cx_left,
                    s.rect.cx_right,
                    s.rect.cy,
                    s.rect.baseline_m};
  const double max_disparity = s.rect.DisparityOfDepth(o.min_depth_m);
  s.disparities = std::max(16, static_cast<int>(std::ceil(max_disparity / 16.0)) * 16);
  if (o.matcher == DetectorOptions::Dense::Matcher::kSemiGlobal) {
    // OpenCV's recommended smoothness penalties for a grey image: P1 = 8 w^2, P2 = 32 w^2.
    const int w = o.sgbm_block_px;
    s.matcher = cv::StereoSGBM::create(0, s.disparities, w, 8 * w * w, 32 * w * w, 1, 63, o.uniqueness_percent,
                                       kSpeckleWindowPx, 2, cv::StereoSGBM::MODE_SGBM);
    return s;
  }
  cv::Ptr<cv::StereoBM> bm = cv::StereoBM::create(s.disparities, o.block_px);
  bm->setUniquenessRatio(o.uniqueness_percent);
  bm->setTextureThreshold(o.texture_threshold);
  bm->setSpeckleWindowSize(kSpeckleWindowPx);
  bm->setSpeckleRange(32);  // a blob: disparities within 2 px of each other (fixed point x16)
  s.matcher = bm;
  return s;
}

std::vector<StereoPoint> DensePoints(const DenseStereo& s, const cv::Mat& left, const cv::Mat& right,
                                     const cv::Mat& depth_left_m, const std::vector<BoxMatch>& matches,
                                     const DetectorOptions& o, Workload& work) {
  std::vector<StereoPoint> points;
  if (matches.empty() && !o.dense.whole_image) return points;
  cv::Mat left_rect = left, right_rect = right;
  if (s.remap) {
    cv::remap(left, left_rect, s.map_left_1, s.map_left_2, cv::INTER_LINEAR);
    cv::remap(right, right_rect, s.map_right_1, s.map_right_2, cv::INTER_LINEAR);
  }
  // Block matching on the rows of the boxes only (or on every row).
  int y0 = left.rows, y1 = 0;
  for (const BoxMatch& m : matches) {
    y0 = std::min(y0, m.box.y);
    y1 = std::max(y1, m.box.br().y);
  }
  if (o.dense.whole_image) y0 = 0, y1 = left.rows;
  const int half = o.dense.block_px / 2 + 1;
  y0 = std::max(0, y0 - half);
  y1 = std::min(left.rows, y1 + half);
  if (y1 - y0 < o.dense.block_px) return points;
  const int pad = s.disparities + half;
  const cv::Mat disparity = BandDisparity(s, left_rect, right_rect, depth_left_m, y0, y1, pad, work);
  const double max_depth_m = std::min(o.dense.max_depth_m, o.candidates.zero_confidence_depth_m);
  // Left-border pixels whose ground the right camera does not see: their matches are false. Such
  // points fell metres below the ground and, taken as the local ground, made the real ground around
  // them look 0.5-3.6 m tall (most of katwijk's false obstacles at 2-5 m).
  auto sample = [&](const cv::Rect& region, int stride, const cv::Mat* box_of_pixel, int box) {
    for (int v = region.y + stride / 2; v < region.br().y; v += stride) {
      const std::int16_t* row = disparity.ptr<std::int16_t>(v - y0) + pad;
      for (int u = region.x + stride / 2; u < region.br().x; u += stride) {
        if (row[u] <= 0) continue;
        if (u < s.disparities && !s.ground_plane.SeenByRight(u, v)) continue;
        const std::optional<Eigen::Vector3d> point = s.rect.PointOfDisparity(u, v, row[u] / 16.0);
        if (!point || point->z() > max_depth_m) continue;
        StereoPoint p;
        p.p_left = s.R_left_rect * *point;
        p.v_px = v;
        p.u_px = u;
        p.disparity_px = static_cast<int>(std::lround(row[u] / 16.0));
        p.box = box_of_pixel ? box_of_pixel->at<int>(v, u) : box;
        points.push_back(p);
      }
    }
  };
  if (o.dense.whole_image) {
    cv::Mat box_of_pixel(left.rows, left.cols, CV_32S, cv::Scalar(-1));
    for (std::size_t i = 0; i < matches.size(); ++i) box_of_pixel(matches[i].box).setTo(static_cast<int>(i));
    sample(cv::Rect(0, 0, left.cols, left.rows), o.dense.stride_px, &box_of_pixel, -1);
  } else {
    for (std::size_t i = 0; i < matches.size(); ++i) {
      const cv::Rect box = matches[i].box & cv::Rect(0, y0, left.cols, y1 - y0);
      const int stride = std::max(o.dense.stride_px, static_cast<int>(std::ceil(std::sqrt(
                                                         static_cast<double>(box.area()) / o.dense.max_points_per_box))));
      sample(box, stride, nullptr, static_cast<int>(i));
    }
  }
  work.points_triangulated += static_cast<int>(points.size());
  return points;
}

}  // namespace detail
}  // namespace rovernav::hazard
