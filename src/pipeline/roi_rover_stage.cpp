// `rovernav roi --traverse`: rover-side ROIs (002_cc4ba08b552528cf.txt 4.1-4.2) and landmarks (4.3).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "geometry/cahv_rectify.h"
#include "geometry/rectified_stereo.h"
#include "io/image_decode.h"
#include "pipeline/provenance.h"
#include "pipeline/roi_stage.h"
#include "pipeline/stage_config.h"
#include "roi/landmarks.h"
#include "store/localize_table.h"
#include "store/roi_table.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace fs = std::filesystem;
namespace {

void CheckRectified(const StereoRig& rig, const std::string& where) {
  if (!IsRectified(rig))
    throw InputError(where + ": rig '" + rig.name + "' is not a rectified horizontal pair (rover ROIs need one)");
}

// Samples of one frame: detections labelled by the truth label image.
void AddTrainingFrame(const cv::Mat& left, const cv::Mat& right, const cv::Mat& labels, const RoverRoiRunOptions& o,
                      std::vector<roi::TrainingSample>* samples, int detected[3]) {
  const roi::RoverDetection d = roi::DetectRoverRois(left, right, o.detector);
  const roi::FeatureImage fi = roi::MakeFeatureImage(left, d.blobs.entropy);
  for (const roi::Blob& blob : d.blobs.blobs) {
    roi::TrainingSample s;
    s.label = roi::TruthClassOfBlob(labels, d.blobs.labels, blob);
    s.features = roi::ExtractFeatures(fi, blob.box, o.features);
    ++detected[s.label];
    samples->push_back(std::move(s));
  }
}

TrainedModel TrainRoverFromSimulator(const RoverRoiRunOptions& o) {
  const fs::path dir = o.model.train_from;
  const fs::path truth_path = dir / "truth" / "truth.json", manifest_path = dir / "traverse" / "traverse.json";
  for (const fs::path& p : {truth_path, manifest_path})
    if (!fs::exists(p)) throw InputError(p.string() + ": missing (--train-from needs a rovernav simulate output folder)");
  nlohmann::json truth, manifest;
  try {
    truth = nlohmann::json::parse(ReadFileText(truth_path));
    manifest = nlohmann::json::parse(ReadFileText(manifest_path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(dir.string() + ": truth.json or traverse.json is not valid JSON (" + e.what() + ")");
  }
  std::map<double, std::pair<std::string, std::string>> images;
  for (const auto& f : manifest.value("frames", nlohmann::json::array()))
    if (f.value("rig", "") == o.rig) images[f.at("timestamp_s").get<double>()] = {f.at("left"), f.at("right")};
  std::vector<std::pair<double, std::string>> labelled;
  for (const auto& f : truth.value("frames", nlohmann::json::array()))
    if (f.value("rig", "") == o.rig && f.contains("labels_left"))
      labelled.emplace_back(f.at("timestamp_s").get<double>(), f.at("labels_left").get<std::string>());
  if (labelled.empty()) throw InputError(truth_path.string() + ": no labelled frame of rig '" + o.rig + "'");
  const std::size_t step = std::max<std::size_t>(1, labelled.size() / static_cast<std::size_t>(std::max(1, o.max_training_frames)));
  std::vector<roi::TrainingSample> samples;
  int detected[3] = {0, 0, 0}, frames = 0;
  for (std::size_t i = 0; i < labelled.size(); i += step) {
    const auto it = images.find(labelled[i].first);
    if (it == images.end()) throw InputError(manifest_path.string() + ": no frame at timestamp_s " + std::to_string(labelled[i].first));
    auto read = [&](const fs::path& p, int flags) {
      cv::Mat m = cv::imread(p.string(), flags);
      if (m.empty()) throw InputError(p.string() + ": cannot read the image");
      return m;
    };
    const cv::Mat left = io::ToGray8(read(dir / "traverse" / it->second.first, cv::IMREAD_UNCHANGED));
    const cv::Mat right = io::ToGray8(read(dir / "traverse" / it->second.second, cv::IMREAD_UNCHANGED));
    const cv::Mat labels = read(dir / "truth" / labelled[i].second, cv::IMREAD_GRAYSCALE);
    if (labels.size() != left.size()) throw InputError((dir / "truth" / labelled[i].second).string() + ": label image size differs from the frame's");
    AddTrainingFrame(left, right, labels, o, &samples, detected);
    ++frames;
  }
  TrainedModel trained;
  trained.result = roi::TrainKnn(samples, o.train);
  const auto& n = trained.result.samples_per_class;
  trained.provenance_json =
      nlohmann::json{{"source", "simulator"},
                     {"dir", fs::absolute(dir).lexically_normal().string()},
                     {"preset", truth.value("preset", "")},
                     {"seed", truth.value("seed", 0)},
                     {"rig", o.rig},
                     {"frames", frames},
                     {"label_rule", "rock if >= 30 % of the blob's pixels are rock, else outcrop if >= 50 %, else ground"},
                     {"detected_per_class", {{"ground", detected[0]}, {"rock", detected[1]}, {"outcrop", detected[2]}}},
                     {"samples_per_class", {{"ground", n[0]}, {"rock", n[1]}, {"outcrop", n[2]}}}}
          .dump();
  return trained;
}

// Whole rocks: the nearest cluster standing high enough whose footprint holds the fragment's
// centroid; null when none does.
const hazard::ObstacleCandidate* ClusterHolding(const std::vector<hazard::ObstacleCandidate>& clusters,
                                                const Eigen::Vector3d& fragment_site, const RoverRoiRunOptions& o) {
  const hazard::ObstacleCandidate* best = nullptr;
  double best_m = 1e300;
  for (const hazard::ObstacleCandidate& c : clusters) {
    const double d = (c.position_site - fragment_site).head<2>().norm();
    if (c.height_m >= o.whole_rock_min_height_m && d <= c.radius_m + o.whole_rock_margin_m && d < best_m) {
      best_m = d;
      best = &c;
    }
  }
  return best;
}

// 4.1.3 Eq. 2: the left-camera point of pixel (x, y) of a rectified pair's disparity map; nullopt
// where the disparity is unknown.
std::optional<Eigen::Vector3d> PointOfDisparity(const cv::Mat& disparity, int x, int y, const StereoRig& rig) {
  const float disp = disparity.at<float>(y, x);
  if (!std::isfinite(disp) || disp <= 0) return std::nullopt;
  return RectifiedStereo::Of(rig).PointOfDisparity(x, y, disp);
}

// 4.3.1: the frame's stereo points in the body frame, every step_px-th pixel, no farther than
// max_depth_m.
std::vector<Eigen::Vector3d> BodyCloud(const cv::Mat& disparity, const StereoRig& rig, double max_depth_m, int step_px) {
  std::vector<Eigen::Vector3d> cloud;
  for (int y = 0; y < disparity.rows; y += step_px)
    for (int x = 0; x < disparity.cols; x += step_px)
      if (const auto p_left = PointOfDisparity(disparity, x, y, rig); p_left && p_left->z() <= max_depth_m)
        cloud.push_back(rig.T_body_left * *p_left);
  return cloud;
}

struct IcpFrame {
  std::vector<Eigen::Vector3d> cloud_body;
  Rigid3d T_site_body_source, T_site_body_refined;
};

}  // namespace

RoverRoiRunSummary RunRoverRoi(store::Store& store, const RoverRoiRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const store::TraverseRecord traverse = store.ResolveTraverse(options.traverse);
  const store::RigRecord rig = store.ResolveRig(traverse, options.rig);
  RoverRoiRunOptions o = options;
  o.rig = rig.rig.name;
  if (o.detector.num_disparities == 0) {
    // Disparity range from the rig: down to min_depth_m, in SGBM's multiples of 16, at most 256.
    if (!(o.min_depth_m > 0)) throw InputError("roi: min_depth_m must be > 0");
    const double d_max = RectifiedStereo::Of(rig.rig).DisparityOfDepth(o.min_depth_m);
    o.detector.num_disparities = std::clamp(16 * static_cast<int>(std::ceil(d_max / 16)), 16, 256);
  }
  if (const std::string p = o.detector.Validate(); !p.empty()) throw InputError("roi rover detector options: " + p);
  if (const std::string p = o.features.Validate(); !p.empty()) throw InputError("roi feature options: " + p);
  if (!(o.max_depth_m > 0) || !(o.merge_radius_m > 0) || !(o.disparity_sigma_px > 0))
    throw InputError("roi: max_depth_m, merge_radius_m and disparity_sigma_px must be > 0");
  if (!(o.min_spacing_m >= 0)) throw InputError("roi: rover.min_spacing_m must be >= 0");
  if (o.min_observations < 0) throw InputError("roi: rover.min_observations must be >= 0 (0: automatic)");
  if (const std::string p = o.icp_options.Validate(); !p.empty()) throw InputError("roi ICP options: " + p);
  if (!(o.icp_max_depth_m > 0) || o.icp_step_px < 1) throw InputError("roi: icp_max_depth_m must be > 0 and icp_step_px >= 1");
  CheckRectified(rig.rig, store.db().path());
  RoverRoiRunSummary summary;
  summary.min_observations_used = o.min_observations > 0 ? o.min_observations : o.min_spacing_m > 0 ? 1 : 3;
  // The traverse's landmarks come from one configuration: keeping them under another is refused.
  const nlohmann::json config = {{"rover", config::ToJson(options)}};
  const StageTarget target{"roi_rover", "roi of traverse '" + traverse.name + "', rig '" + rig.rig.name + "'",
                           traverse.id.value, rig.id.value, std::nullopt};
  if (!o.restart) RefuseOtherConfiguration(store, target, config, !store::ListLandmarks(store, traverse.id, rig.id).empty());
  const ResolvedModel resolved = ResolveRoiModel(store, "rover", o.model, [&] { return TrainRoverFromSimulator(o); });
  summary.model = resolved.summary;
  const std::vector<store::LandmarkRecord> stored_landmarks = store::ListLandmarks(store, traverse.id, rig.id);
  if (!stored_landmarks.empty() && !o.restart) {
    summary.already_done = true;
    summary.landmarks = static_cast<int>(stored_landmarks.size());
    summary.pose_source = stored_landmarks.front().pose_source;
    for (const store::FrameInfo& info : store.ListFrames(traverse.id, rig.id)) {
      const std::vector<store::RoverRoiRecord> stored = store::ListRoverRois(store, info.id);
      for (const store::RoverRoiRecord& r : stored) {
        ++summary.rois;
        ++summary.per_class[roi::ClassFromName(r.roi_class)];
        summary.rois_placed += r.x_site_m.has_value();
      }
      if (!o.overlay_png.empty() && !summary.overlay_written && !stored.empty()) {  // the first frame with ROIs
        // Rover ROIs keep their boxes, not their outlines: the overlay draws the boxes.
        std::vector<cv::Rect> boxes;
        std::vector<int> classes;
        for (const store::RoverRoiRecord& r : stored) {
          boxes.emplace_back(r.box_x_px, r.box_y_px, r.box_w_px, r.box_h_px);
          classes.push_back(roi::ClassFromName(r.roi_class));
        }
        const store::FrameRecord frame = store.GetFrame(info.id);
        const cv::Mat left = io::ToGray8(
            io::DecodeImage(frame.left_image, "frame " + std::to_string(info.id.value) + " left image").pixels);
        WriteRoiOverlay(left, {}, boxes, classes, o.overlay_png,
                        "Rover ROIs on frame " + std::to_string(info.id.value) + ", left image (stored)");
        summary.overlay_written = true;
      }
    }
    if (resolved.pending) {
      store::Transaction transaction(store.db());
      summary.model.model_id = store::InsertRoiModel(store, *resolved.pending);
      transaction.Commit();
    }
    return summary;
  }

  const std::vector<store::FrameInfo> frames = store.ListFrames(traverse.id, rig.id);
  const double fx = rig.rig.left.fx;
  const RectifiedStereo stereo = RectifiedStereo::Of(rig.rig);
  const StereoRectifier rectifier(rig.rig);  // CAHV-family rigs: the linearized pair
  std::vector<store::RoverRoiRecord> rois;
  std::vector<int> roi_landmark;  // index into landmarks, -1 none
  std::vector<roi::LandmarkTrack> landmarks;
  std::optional<Progress> progress;
  if (o.show_progress) progress.emplace("roi " + o.rig, frames.size());
  std::string pose_source;
  std::optional<Eigen::Vector3d> last_processed_m;
  std::optional<IcpFrame> icp_previous;
  double icp_correction_sum_m = 0;
  std::optional<hazard::ObstacleDetector> whole_rocks;
  if (o.whole_rocks) whole_rocks.emplace(rig.rig, o.whole_rock_detector);
  for (const store::FrameInfo& info : frames) {
    if (progress) progress->Advance();
    const PlacedPose pose = PoseOf(store, info, o.pose_source);
    if (last_processed_m && (pose.T_site_body.translation() - *last_processed_m).norm() < o.min_spacing_m) {
      ++summary.frames_skipped;
      continue;
    }
    last_processed_m = pose.T_site_body.translation();
    if (pose_source.empty()) pose_source = pose.source;
    if (pose.source != pose_source) pose_source = "mixed:" + pose_source;  // recorded as the first source
    const store::FrameRecord frame = store.GetFrame(info.id);
    const std::string name = "frame " + std::to_string(info.id.value);
    const cv::Mat left = rectifier.Left(io::ToGray8(io::DecodeImage(frame.left_image, name + " left image").pixels));
    const cv::Mat right = rectifier.Right(io::ToGray8(io::DecodeImage(frame.right_image, name + " right image").pixels));
    const roi::RoverDetection d = roi::DetectRoverRois(left, right, o.detector);
    const roi::FeatureImage fi = roi::MakeFeatureImage(left, d.blobs.entropy);
    Rigid3d T_site_body = pose.T_site_body;
    if (o.icp) {
      IcpFrame current{BodyCloud(d.disparity, rig.rig, o.icp_max_depth_m, o.icp_step_px), pose.T_site_body, pose.T_site_body};
      if (icp_previous) {
        const Rigid3d T_prev_cur = icp_previous->T_site_body_source.inverse() * pose.T_site_body;
        const std::optional<IcpResult> r = Icp(current.cloud_body, icp_previous->cloud_body, T_prev_cur, o.icp_options);
        const bool refined = r && r->converged;
        const Rigid3d increment = refined ? r->T_target_source : T_prev_cur;
        ++(refined ? summary.icp_refined : summary.icp_failed);
        icp_correction_sum_m += (increment.translation() - T_prev_cur.translation()).norm();
        current.T_site_body_refined = icp_previous->T_site_body_refined * increment;
      }
      T_site_body = current.T_site_body_refined;
      icp_previous = std::move(current);
    }
    const Rigid3d T_site_left = T_site_body * rig.rig.T_body_left;
    // Whole rocks: the frame's clusters, computed at its first rock ROI (none in many frames).
    std::optional<std::vector<hazard::ObstacleCandidate>> rock_clusters;
    std::vector<std::vector<cv::Point>> outlines;
    std::vector<cv::Rect> boxes;
    std::vector<int> classes;
    for (const roi::Blob& blob : d.blobs.blobs) {
      const roi::Prediction p = resolved.model.Predict(roi::ExtractFeatures(fi, blob.box, o.features));
      store::RoverRoiRecord r;
      r.frame_id = info.id;
      r.roi_class = roi::ClassName(p.label);
      r.class_score = p.score;
      r.box_x_px = blob.box.x;
      r.box_y_px = blob.box.y;
      r.box_w_px = blob.box.width;
      r.box_h_px = blob.box.height;
      r.area_px = blob.area_px;
      ++summary.per_class[p.label];
      // 4.1.3 Eq. 2: the blob's 3D centroid from its pixels' disparities.
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int with_depth = 0;
      for (int y = blob.box.y; y < blob.box.y + blob.box.height; ++y)
        for (int x = blob.box.x; x < blob.box.x + blob.box.width; ++x) {
          if (d.blobs.labels.at<int>(y, x) != blob.label) continue;
          if (const auto p_left = PointOfDisparity(d.disparity, x, y, rig.rig)) {
            sum += *p_left;
            ++with_depth;
          }
        }
      int landmark = -1;
      if (with_depth >= 3) {
        Eigen::Vector3d p_cam = sum / static_cast<double>(with_depth);
        double size_m = roi::EquivalentDiameterPx(blob) * p_cam.z() / fx;
        if (whole_rocks && p.label == roi::kRockClass) {
          if (!rock_clusters) rock_clusters = whole_rocks->Detect(left, right, T_site_body).candidates;
          if (const hazard::ObstacleCandidate* best = ClusterHolding(*rock_clusters, T_site_left * p_cam, o)) {
            Eigen::Vector3d centre_site = best->position_site;
            const Eigen::Vector2d away = (centre_site - T_site_left.translation()).head<2>().normalized();
            centre_site.head<2>() += o.whole_rock_face_shift * best->radius_m * away;
            p_cam = T_site_left.inverse() * centre_site;
            size_m = std::max(size_m, 2 * best->radius_m);
          }
        }
        r.x_cam_m = p_cam.x();
        r.y_cam_m = p_cam.y();
        r.z_cam_m = p_cam.z();
        const Eigen::Vector3d p_site = T_site_left * p_cam;
        r.x_site_m = p_site.x();
        r.y_site_m = p_site.y();
        r.z_site_m = p_site.z();
        r.size_m = size_m;
        ++summary.rois_placed;
        if (p.label != roi::kGroundClass && p_cam.z() <= o.max_depth_m) {
          // Stereo covariance of one observation (4.1.3 Eq. 2 differentiated), into the site frame;
          // 4.3: merged with the nearest landmark of the class within the gate, else a new one.
          const Eigen::Matrix3d cov_cam = roi::StereoPointCovariance(p_cam, stereo, o.disparity_sigma_px);
          const Eigen::Matrix3d R = T_site_left.linear();
          const roi::LandmarkObservation ob{rois.size(), info.id.value, p_site, R * cov_cam * R.transpose(), *r.size_m};
          landmark = roi::MergeObservation(landmarks, p.label, ob, o.merge_radius_m);
        }
      }
      rois.push_back(std::move(r));
      roi_landmark.push_back(landmark);
      std::vector<cv::Point> outline;
      for (const cv::Point2d& q : blob.polygon_px) outline.emplace_back(static_cast<int>(q.x), static_cast<int>(q.y));
      outlines.push_back(outline);
      boxes.push_back(blob.box);
      classes.push_back(p.label);
    }
    if (!o.overlay_png.empty() && summary.frames == 0) {
      WriteRoiOverlay(left, outlines, boxes, classes, o.overlay_png, "Rover ROIs on the first frame with ROIs, left image");
      summary.overlay_written = true;
    }
    ++summary.frames;
  }
  if (pose_source.empty()) pose_source = "truth";
  if (pose_source.rfind("mixed:", 0) == 0) pose_source = pose_source.substr(6);
  summary.pose_source = pose_source;

  store::Transaction transaction(store.db());
  std::optional<std::int64_t> model_id = resolved.summary.model_id;
  if (resolved.pending) model_id = summary.model.model_id = store::InsertRoiModel(store, *resolved.pending);
  // Only this rig's results are replaced: another rig's landmarks and their localization runs stay.
  summary.localization_runs_dropped = store::DeleteLocalizationRunsOfTraverse(store, traverse.id, rig.id);
  store::DeleteRoverRois(store, traverse.id, rig.id);
  RecordStageRun(store, target, config, options.restart);
  std::vector<std::optional<std::int64_t>> landmark_ids;
  for (const roi::LandmarkTrack& l : landmarks) {
    // Frames, not observations: two ROIs of one frame merged into a landmark are one sighting.
    if (l.FramesSeen() < summary.min_observations_used) {
      ++summary.landmarks_unconfirmed;
      landmark_ids.push_back(std::nullopt);
      continue;
    }
    store::LandmarkRecord rec;
    rec.traverse_id = traverse.id;
    rec.roi_class = roi::ClassName(l.roi_class);
    const roi::LandmarkEstimate estimate = roi::EstimateLandmark(l);
    rec.x_m = estimate.mean.x();
    rec.y_m = estimate.mean.y();
    rec.z_m = estimate.mean.z();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) rec.covariance.push_back(estimate.covariance(i, j));
    rec.size_m = estimate.size_m;
    rec.n_obs = static_cast<int>(l.observations.size());
    rec.first_frame_id = store::FrameId{l.observations.front().frame_id};
    rec.last_frame_id = store::FrameId{l.observations.back().frame_id};
    rec.pose_source = pose_source;
    landmark_ids.push_back(store::InsertLandmark(store, rec));
  }
  for (std::size_t i = 0; i < rois.size(); ++i) {
    rois[i].model_id = model_id;
    if (roi_landmark[i] >= 0) rois[i].landmark_id = landmark_ids[static_cast<std::size_t>(roi_landmark[i])];  // none if unconfirmed
    store::InsertRoverRoi(store, rois[i]);
  }
  transaction.Commit();
  summary.rois = static_cast<int>(rois.size());
  summary.landmarks = static_cast<int>(landmarks.size()) - summary.landmarks_unconfirmed;
  if (summary.icp_refined > 0) summary.icp_mean_correction_m = icp_correction_sum_m / summary.icp_refined;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace rovernav::pipeline
