#pragma once
// `rovernav roi`: regions of interest of 002_cc4ba08b552528cf.txt on an orbital tile (section 3)
// or over a traverse's stereo frames (section 4), classified by a stored k-NN model that is
// trained from the simulator's labels (--train-from) or copied from another store (--model-store).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/roi_model.h"
#include "roi/blob_detector.h"
#include "roi/knn_classifier.h"
#include "roi/roi_features.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct OrbitalRoiRunOptions {
  std::int64_t tile_id = 0;
  RoiModelChoice model;
  bool restart = false;              // drop the tile's stored ROIs and detect again
  // Large blobs split (split_blob_side_m 1.25 m) and 800 training samples per class: the settings
  // of the orbital headline rows, chosen on the atacama and rocky tuning tiles (docs/experiments.md,
  // "Splitting large blobs", "Training on several simulated tiles").
  roi::BlobDetectorOptions detector = [] {
    roi::BlobDetectorOptions d;
    d.split_blob_side_m = 1.25;
    return d;
  }();
  roi::FeatureOptions features;
  roi::TrainOptions train = [] {
    roi::TrainOptions t;
    t.max_per_class = 800;
    return t;
  }();
  std::string overlay_png;           // non-empty: the ROIs drawn over the tile (Figures 3-4)
  // Sun azimuth of the tile (clockwise from north, from the image's metadata) for the kBlob
  // shading features. NaN: training on a simulator folder takes its truth.json sun, and a run
  // takes the tile's (its image's SUN_AZIMUTH metadata), else the one recorded with the model.
  double sun_azimuth_deg = std::nan("");
  bool use_dem = true;               // kBlob: the DEM's relief under each blob (the tile's DEM / the simulator's dem.tif)
  // Training on a simulator folder: > 0 leaves out the ground blobs holding the centre of a rock
  // from a pixel up to this diameter (the don't-care ROIs of `eval roi`); 0 trains on every blob.
  double train_skip_small_rocks_below_m = 0.5;
  // More simulator folders whose labelled blobs join model.train_from's training set (pooled
  // before the per-class subsample); needs model.train_from.
  std::vector<std::string> train_also_from;
  // > 0: a ROI is rock when at least this share of its k neighbours' votes is rock
  // (roi::KnnModel::Predict); 0: the paper's majority vote. NaN: the share recorded with the model
  // when it was trained (its operating point travels with it; a training given none records 0.6),
  // 0 for a model that has none.
  double min_rock_vote_share = std::nan("");
  // Rock ROIs get a ground position: the centroid moved towards the sun by the shadow shift the
  // model measured on its training tile (roi::MeasureShadowShift), scaled to this tile's sun
  // elevation (NaN: the image's SUN_ELEVATION metadata, else the training tile's).
  bool shadow_correction = true;
  double sun_elevation_deg = std::nan("");
};

struct OrbitalRoiRunSummary {
  RoiModelSummary model;
  bool already_done = false;     // the tile had ROIs and restart was not asked
  bool overlay_written = false;  // overlay_png drawn (from the stored ROIs when already_done)
  int rois = 0;
  int per_class[3] = {0, 0, 0};  // ground, rock, outcrop
  double detect_seconds = 0, seconds = 0;
  double shading_azimuth_deg = std::nan("");  // the sun azimuth used for the kBlob features; NaN: none
  std::string sun_source;                     // "given", "model's training tile" or empty
  bool dem_relief = false;                    // the kBlob DEM relief descriptors had a DEM
  int localization_runs_dropped = 0;          // --restart: runs on this tile, which tied to the old ROIs
  double shadow_shift_per_diameter = std::nan("");  // applied to rock ROIs; NaN: no shadow correction
  // Detector settings of this run that differ from the model's training ("split_blobs_m 0 (the
  // model was trained with 1.25)"); empty when they agree or the provenance does not say.
  std::vector<std::string> detector_mismatches;
  double rock_vote_share = 0;             // the share this run classified with
  std::string rock_vote_share_source;     // "given", "model" or "majority" (none given or recorded)
};

OrbitalRoiRunSummary RunOrbitalRoi(store::Store& store, const OrbitalRoiRunOptions& options);


// ROIs over an image, as a titled figure (src/plot): outline per class (rock vermillion, outcrop
// green, ground sky blue, each over a white halo), a legend of the classes drawn with their
// counts; given the image's pixel scale (an orbital tile), axes in metres from its north-west
// corner and a scale bar, else pixel axes. A ROI without an outline (none given, or empty: stored
// rover ROIs keep only boxes) is drawn by its box. InputError when the file cannot be written.
void WriteRoiOverlay(const cv::Mat& image8, const std::vector<std::vector<cv::Point>>& outlines,
                     const std::vector<cv::Rect>& boxes, const std::vector<int>& classes, const std::string& png_path,
                     const std::string& title = "Regions of interest", double metres_per_px = 0);

}  // namespace rovernav::pipeline

#include "geometry/icp.h"
#include "hazard/obstacle_detector.h"
#include "pipeline/pose_source.h"
#include "roi/rover_detector.h"

namespace rovernav::pipeline {

struct RoverRoiRunOptions {
  std::string traverse;               // empty: the store's only traverse
  std::string rig;                    // empty: the traverse's primary rig
  RoiModelChoice model;
  bool restart = false;               // drop the traverse's rover ROIs and landmarks and detect again
  PoseSource pose_source = PoseSource::kAuto;  // VO (same timestamp), else prior, else truth
  roi::RoverDetectorOptions detector = [] {
    roi::RoverDetectorOptions d;
    d.num_disparities = 0;  // 0: from the rig, down to min_depth_m
    return d;
  }();
  double min_depth_m = 1.0;           // nearest stereo depth searched when num_disparities is 0
  roi::FeatureOptions features;
  roi::TrainOptions train = [] {
    roi::TrainOptions t;
    t.k_candidates = {5};                                      // 4.2: k = 5
    t.feature_sets = {roi::kGrey | roi::kGabor | roi::kEntropy};  // 4.2: {Gray, Gabor, Entropy}
    return t;
  }();
  int max_training_frames = 40;       // --train-from: frames of the simulated traverse used
  double max_depth_m = 8.0;           // ROIs placed farther than this are not merged into landmarks
  // A frame is processed only once its pose is this far from the last processed one (0: every
  // frame); a long traverse's landmarks need a frame every metre or two, not every 0.5 m.
  double min_spacing_m = 2.0;
  // Whole rocks (not in the paper): the detector's blobs are often fragments of a large rock
  // (Hessian scales of 2-8 px), so its landmark would sit on a fragment with the fragment's size,
  // and orbital-visible rocks could not be told from pebbles. With this on, the frame's stereo
  // points above the local ground are clustered (hazard::ObstacleDetector's dense ground-relative
  // clusters) and a rock ROI inside a cluster's footprint takes the cluster's centroid and extent.
  // On by default: the localization figures of docs/accuracy.md are with it (false: the paper's
  // landmarks, one per ROI).
  bool whole_rocks = true;
  hazard::DetectorOptions whole_rock_detector = [] {
    hazard::DetectorOptions d;
    d.dense.max_depth_m = 10;
    d.clusters.link_m = 0.05;          // tighter than for hazards: dense small rocks must not merge
    d.clusters.link_per_m2 = 0.002;
    d.clusters.min_elevation_m = 0.08;
    return d;
  }();
  double whole_rock_margin_m = 0.1;  // a ROI belongs to a cluster within its radius + this ...
  double whole_rock_min_height_m = 0.1;  // ... standing this high (the boxes' ground candidates do not)
  // The cluster holds the rock's visible face only, so its centroid sits in front of the rock's
  // centre: moved away from the camera by this fraction of the cluster's radius (a sphere's
  // visible points average 2/3 r in front; measured 0.47 r, median of 50 rocks, sim rocky seed 1).
  double whole_rock_face_shift = 0.5;
  // 4.3.1: ICP between the stereo point clouds of consecutive processed frames refines the pose
  // increment the pose source gives (VO's drift); the first frame keeps its pose. A frame whose
  // ICP fails (too few pairs within the gate, or no convergence) keeps the source's increment.
  bool icp = false;
  IcpOptions icp_options;
  double icp_max_depth_m = 6.0;       // cloud points: SGBM disparity no farther than this ...
  int icp_step_px = 4;                // ... on every icp_step_px-th row and column
  double merge_radius_m = 0.3;        // 4.3: same class within max(this, size / 2) = same landmark
  // 4.3 sequential detection: a landmark is stored only once this many frames observed it. A rock
  // within max_depth_m stays in view for many frames; single sightings are mostly texture, gravel
  // and shadows (atacama seed 2: 1-2 observations at 0.4-2.4 m from any rock, 0.01-0.03 m "size").
  // Their ROIs stay stored, without a landmark. 1: every merged ROI makes a landmark (the paper).
  // 0 (default): 3 when every frame is processed, 1 with min_spacing_m > 0, whose frames overlap
  // too little for three sightings (demo seed 201, frames 2 m apart: 3 kept 12 of 495 landmarks
  // and localization failed).
  int min_observations = 0;
  double disparity_sigma_px = 0.5;    // stereo covariance of one observation
  std::string overlay_png;            // the first frame's ROIs over its left image (Figure 5)
  bool show_progress = true;
};

struct RoverRoiRunSummary {
  RoiModelSummary model;
  bool already_done = false;
  bool overlay_written = false;  // overlay_png drawn (when already_done: the stored boxes, rover ROIs keep no outlines)
  int frames = 0, frames_skipped = 0, rois = 0, rois_placed = 0, landmarks = 0;
  int landmarks_unconfirmed = 0;      // merged from fewer than min_observations frames: not stored
  int min_observations_used = 0;      // min_observations, resolved when 0
  int icp_refined = 0, icp_failed = 0;  // frames after the first whose increment ICP refined / kept
  double icp_mean_correction_m = 0;   // mean |refined - source| increment translation, refined frames
  int localization_runs_dropped = 0;  // --restart: runs of this traverse, which used the old landmarks
  int per_class[3] = {0, 0, 0};
  std::string pose_source;
  double seconds = 0;
};

RoverRoiRunSummary RunRoverRoi(store::Store& store, const RoverRoiRunOptions& options);

}  // namespace rovernav::pipeline
