#include "roi/landmarks.h"

#include <algorithm>
#include <cmath>

namespace rovernav::roi {

Eigen::Matrix3d StereoPointCovariance(const Eigen::Vector3d& p_left, const RectifiedStereo& stereo,
                                      double disparity_sigma_px, double pixel_sigma_px) {
  const double z = p_left.z();
  const double sigma_z = z * z / (stereo.fx * stereo.baseline_m) * disparity_sigma_px;
  // Across the ray: a pixel moves the point by Z / f laterally.
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  J(0, 0) = z / stereo.fx * pixel_sigma_px;
  J(1, 1) = z / stereo.fy * pixel_sigma_px;
  // Along the ray: dp / dZ = (x / Z, y / Z, 1).
  const Eigen::Vector3d ray(p_left.x() / z, p_left.y() / z, 1.0);
  return J * J.transpose() + sigma_z * sigma_z * ray * ray.transpose();
}

Eigen::Vector3d LandmarkTrack::Mean() const {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const LandmarkObservation& o : observations) m += o.p_site;
  return m / static_cast<double>(observations.size());
}

int LandmarkTrack::FramesSeen() const {
  std::vector<std::int64_t> frames;
  for (const LandmarkObservation& o : observations) frames.push_back(o.frame_id);
  std::sort(frames.begin(), frames.end());
  return static_cast<int>(std::unique(frames.begin(), frames.end()) - frames.begin());
}

int MergeObservation(std::vector<LandmarkTrack>& landmarks, int roi_class, const LandmarkObservation& observation,
                     double merge_radius_m) {
  int landmark = -1;
  double best = 1e300;
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    if (landmarks[l].roi_class != roi_class) continue;
    const double dist = (landmarks[l].Mean() - observation.p_site).norm();
    const double gate =
        std::max(merge_radius_m, 0.5 * std::max(observation.size_m, landmarks[l].observations.front().size_m));
    if (dist < gate && dist < best) {
      best = dist;
      landmark = static_cast<int>(l);
    }
  }
  if (landmark < 0) {
    landmarks.push_back({roi_class, {}});
    landmark = static_cast<int>(landmarks.size()) - 1;
  }
  landmarks[static_cast<std::size_t>(landmark)].observations.push_back(observation);
  return landmark;
}

LandmarkEstimate EstimateLandmark(const LandmarkTrack& landmark) {
  LandmarkEstimate e;
  e.mean = landmark.Mean();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero(), scatter = Eigen::Matrix3d::Zero();
  double size = 0;
  for (const LandmarkObservation& ob : landmark.observations) {
    cov += ob.covariance;
    scatter += (ob.p_site - e.mean) * (ob.p_site - e.mean).transpose();
    size += ob.size_m;
  }
  const double n = static_cast<double>(landmark.observations.size());
  e.covariance = cov / (n * n) + (n > 1 ? Eigen::Matrix3d(scatter / (n * (n - 1))) : Eigen::Matrix3d::Zero());
  e.size_m = size / n;
  return e;
}

}  // namespace rovernav::roi
