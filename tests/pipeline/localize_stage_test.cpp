// rovernav localize / eval localize over a store filled from a synthetic traverse: VO rows, frames
// with truth, the 0006 tables (written here through store/localize_table.h until rovernav roi lands).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/test_traverse.h"
#include "core/error.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "localize/synthetic_traverse.h"
#include "pipeline/evaluate.h"
#include "pipeline/localize_geo.h"
#include "pipeline/localize_stage.h"
#include "store/localize_table.h"
#include "store/roi_table.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;
using localize::testing::MakeSyntheticTraverse;
using localize::testing::SyntheticOptions;
using localize::testing::SyntheticTraverse;

constexpr double kPixelScale = 0.25;

std::int64_t Count(store::Store& store, const std::string& sql) {
  auto s = store.db().Cached(sql);
  EXPECT_TRUE(s->Step());
  return s->Int(0);
}

class LocalizeStageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::make_unique<store::Store>(":memory:");
    store::SiteRecord site;
    site.name = "jezero";
    site.body = "Mars";
    site.a_m = 3396190;
    site.inv_f = 0;
    site.origin_lat_deg = 18.4;
    site.origin_lon_deg = 77.5;
    site.origin_height_m = -2500;
    site_ = site;
    site_.id = store_->InsertSite(site);
    const store::RoverId rover = store_->InsertRover("simrover");
    SyntheticOptions o;
    o.path_length_m = 200;
    o.seed = 21;
    truth_ = MakeSyntheticTraverse(o);
    StereoRig rig;
    rig.name = "locam";
    rig.left = {640, 480, 500, 500, 320, 240, {}};
    rig.right = rig.left;
    rig.T_right_left.translation() = Eigen::Vector3d(-0.3, 0, 0);
    rig.T_body_left = truth_.input.camera.T_body_cam;
    rig_ = store_->InsertRig(rover, rig);
    store::TraverseRecord traverse;
    traverse.name = "sim-200m";
    traverse.site_id = site_.id;
    traverse.rover_id = rover;
    traverse.source_dir = "/nonexistent";
    traverse.manifest_sha256 = "00";
    traverse.frames_expected = static_cast<int>(truth_.input.keyframes.size());
    traverse_ = store_->InsertTraverse(traverse);
  }

  // Frames with truth and VO rows for every keyframe.
  void InsertFramesAndVo() {
    const auto& kfs = truth_.input.keyframes;
    for (std::size_t k = 0; k < kfs.size(); ++k) {
      store::FrameRecord f;
      f.traverse_id = traverse_;
      f.rig_id = rig_;
      f.sol = 1;
      f.timestamp_s = static_cast<double>(k);
      f.left_image = f.right_image = {0};
      f.left_sha256 = "l" + std::to_string(k);
      f.right_sha256 = "r" + std::to_string(k);
      f.left_path = f.right_path = "none.png";
      f.width = 640;
      f.height = 480;
      f.T_site_body_prior = kfs[k].T_site_body;
      f.T_site_body_truth = truth_.truth_T_map_body[k];
      frames_.push_back(store_->InsertFrame(f));
      store::VoFrameRecord vo;
      vo.frame_id = frames_.back();
      vo.motion_valid = k > 0;
      vo.is_keyframe = true;
      if (k > 0) vo.keyframe_frame_id = frames_[k - 1];
      vo.T_prev_curr = kfs[k].T_prev_curr;
      vo.covariance_prev_curr = kfs[k].covariance_prev_curr;
      vo.T_site_body = kfs[k].T_site_body;
      store::InsertVoFrame(*store_, vo);
    }
  }

  void InsertLandmarks() {
    const auto& cam = truth_.input.camera;
    for (const localize::RoverLandmark& l : truth_.input.landmarks) {
      store::LandmarkRecord r;
      r.traverse_id = traverse_;
      r.roi_class = localize::ClassName(l.cls);
      r.x_m = l.p_site.x();
      r.y_m = l.p_site.y();
      r.z_m = l.p_site.z();
      const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> covariance = l.covariance;
      r.covariance.assign(covariance.data(), covariance.data() + 9);
      r.pose_source = "vo";
      r.size_m = l.size_m;
      r.n_obs = static_cast<int>(l.observations.size());
      r.first_frame_id = frames_[static_cast<std::size_t>(l.observations.front().keyframe)];
      r.last_frame_id = frames_[static_cast<std::size_t>(l.observations.back().keyframe)];
      const std::int64_t id = store::InsertLandmark(*store_, r);
      for (const localize::Observation& o : l.observations) {
        store::RoverRoiRecord roi;
        roi.frame_id = frames_[static_cast<std::size_t>(o.keyframe)];
        roi.roi_class = r.roi_class;
        const double z = cam.fx_px * cam.baseline_m / o.disparity_px;
        roi.x_cam_m = (o.u_px - cam.cx_px) * z / cam.fx_px;
        roi.y_cam_m = (o.v_px - cam.cy_px) * z / cam.fy_px;
        roi.z_cam_m = z;
        roi.size_m = l.size_m;
        roi.landmark_id = id;
        store::InsertRoverRoi(*store_, roi);
      }
    }
  }

  // An orthoimage tile over the synthetic bounds (its file does not exist) and its ROIs.
  // centroid_east_m displaces the blob centroids east of the rocks, which stay at the ground
  // positions (as a shadow correction stores them) when it is non-zero.
  store::TileId InsertTile(const SyntheticTraverse& scene, const std::string& sha, double centroid_east_m = 0) {
    const SiteFrame frame = SiteFrameOf(site_);
    const CrsConverter crs(MarsEquirectangularWkt(77.5, 0));
    const Eigen::Vector4d& b = scene.input.tile_bounds_m;
    double e0 = INFINITY, e1 = -INFINITY, n0 = INFINITY, n1 = -INFINITY;
    for (double x : {b[0], b[2]}) {
      for (double y : {b[1], b[3]}) {
        const Geodetic g = frame.ToGeodetic({x, y, 0});
        const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
        e0 = std::min(e0, en.x());
        e1 = std::max(e1, en.x());
        n0 = std::min(n0, en.y());
        n1 = std::max(n1, en.y());
      }
    }
    store::TileRecord tile;
    tile.kind = "image";
    tile.path = "/nonexistent/ortho.tif";
    tile.sha256 = sha;
    tile.driver = "GTiff";
    tile.crs_wkt = crs.Wkt();
    tile.geotransform = {e0, kPixelScale, 0, n1, 0, -kPixelScale};
    tile.width = static_cast<int>((e1 - e0) / kPixelScale);
    tile.height = static_cast<int>((n1 - n0) / kPixelScale);
    tile.band_count = 1;
    tile.pixel_scale_m = kPixelScale;
    const store::TileId id = store_->InsertTile(tile);
    for (const localize::OrbitalRoi& r : scene.input.rois) {
      store::OrbitalRoiRecord roi;
      roi.tile_id = id;
      roi.roi_class = localize::ClassName(r.cls);
      const Geodetic g = frame.ToGeodetic({r.p_map.x() + centroid_east_m, r.p_map.y(), *r.elevation_m});
      roi.lat_deg = g.lat_deg;
      roi.lon_deg = g.lon_deg;
      roi.elevation_m = g.height_m;
      if (centroid_east_m != 0) {
        const Geodetic ground = frame.ToGeodetic({r.p_map.x(), r.p_map.y(), *r.elevation_m});
        roi.ground_lat_deg = ground.lat_deg;
        roi.ground_lon_deg = ground.lon_deg;
        roi.shadow_shift_m = std::abs(centroid_east_m);
      }
      const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
      roi.centroid_e_m = en.x();
      roi.centroid_n_m = en.y();
      roi.centroid_col_px = (en.x() - e0) / kPixelScale;
      roi.centroid_row_px = (n1 - en.y()) / kPixelScale;
      roi.size_m = r.size_m;
      roi.area_px = static_cast<int>(M_PI * std::pow(r.size_m / 2 / kPixelScale, 2)) + 1;
      store::InsertOrbitalRoi(*store_, roi);
    }
    // A ground ROI that localization must ignore.
    store::OrbitalRoiRecord ground;
    ground.tile_id = id;
    ground.roi_class = "ground";
    ground.size_m = 1;
    store::InsertOrbitalRoi(*store_, ground);
    return id;
  }

  void InsertAll() {
    InsertFramesAndVo();
    InsertLandmarks();
    tile_ = InsertTile(truth_, "tile-a");
  }

  LocalizeRunOptions Options() const {
    LocalizeRunOptions o;
    o.tile_id = tile_.value;
    o.observation_sigma_px = 0.3;  // the synthetic observations' noise
    o.vo_sigma_scale.fill(1.0);    // the synthetic VO steps are drawn from their covariances
    // The synthetic traverse's landmarks and ROIs were laid out for every landmark size and the
    // library's 1 m gate (the stage's defaults, 0.5 m and 0.7 m, suit the simulator's rocks).
    o.min_landmark_size_m = 0;
    o.localize.gate_m = 1.0;
    return o;
  }

  std::unique_ptr<store::Store> store_;
  store::SiteRecord site_;
  store::RigId rig_;
  store::TraverseId traverse_;
  store::TileId tile_;
  std::vector<store::FrameId> frames_;
  SyntheticTraverse truth_;
};

TEST_F(LocalizeStageTest, LocalizesAndStoresGeoreferencedPosesLandmarksAndTies) {
  InsertAll();
  const LocalizeRunSummary s = RunLocalization(*store_, Options());
  ASSERT_EQ(s.decision, "localized") << s.reason;
  EXPECT_EQ(s.keyframes, static_cast<int>(truth_.input.keyframes.size()));
  EXPECT_EQ(s.rois, static_cast<int>(truth_.input.rois.size()));  // the ground ROI is not used
  EXPECT_GT(s.ties, 15);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM poses_geo"), s.keyframes);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM landmarks_geo"), s.landmarks);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM landmarks_geo WHERE orbital_roi_id IS NOT NULL"), s.ties);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_ties"), s.ties);
  // The first keyframe's geodetic position against the truth's.
  const SiteFrame frame = SiteFrameOf(site_);
  const Geodetic truth = frame.ToGeodetic(truth_.truth_T_map_body.front().translation());
  auto q = store_->db().Cached("SELECT lat_deg, lon_deg, height_m, sigma_m, yaw_deg FROM poses_geo ORDER BY timestamp_s LIMIT 1");
  ASSERT_TRUE(q->Step());
  const double metres_per_deg = 3396190 * M_PI / 180;
  EXPECT_NEAR(q->Double(0), truth.lat_deg, 0.5 / metres_per_deg);
  EXPECT_NEAR(q->Double(1), truth.lon_deg, 0.5 / (metres_per_deg * std::cos(18.4 * M_PI / 180)));
  EXPECT_NEAR(q->Double(2), truth.height_m, 1.0);
  EXPECT_GT(q->Double(3), 0);
  const auto run = store::FindLocalizationRun(*store_, traverse_);
  ASSERT_TRUE(run);
  EXPECT_NE(run->inputs_json.find("\"mapping_outputs_used\":false"), std::string::npos);
  EXPECT_NE(run->evidence_json.find("\"windows\""), std::string::npos);
  EXPECT_FALSE(run->ceres_summary.empty());
  ASSERT_TRUE(run->alignment_covariance);

  const fs::path plot = rovernav::testing::MakeScratchDir("localize-eval") / "top.png";
  rovernav::eval::LocalizeEvalOptions eval;
  eval.plot_path = plot.string();
  const rovernav::eval::LocalizeEvaluation e = EvaluateLocalization(*store_, eval);
  EXPECT_EQ(e.decision, "localized");
  EXPECT_LT(e.rms_error_m, 0.25);
  EXPECT_LT(e.max_error_m, 0.5);
  EXPECT_GT(e.vo_only_final_error_m, e.final_error_m);
  EXPECT_EQ(e.ties, s.ties);
  EXPECT_TRUE(fs::exists(plot));
  EXPECT_NE(e.plot_note.find("no orthoimage"), std::string::npos) << e.plot_note;  // its file does not exist
  fs::remove_all(plot.parent_path());
}

// Rock ROIs with a ground position (schema 0011's shadow correction) are tied there, not at their
// centroids: with every centroid 2 m east of its rock, the ground positions still give the truth.
TEST_F(LocalizeStageTest, TiesRocksAtTheirShadowCorrectedGroundPositions) {
  InsertFramesAndVo();
  InsertLandmarks();
  tile_ = InsertTile(truth_, "tile-shadow", 2.0);
  const LocalizeRunSummary s = RunLocalization(*store_, Options());
  ASSERT_EQ(s.decision, "localized") << s.reason;
  const auto run = store::FindLocalizationRun(*store_, traverse_);
  ASSERT_TRUE(run);
  EXPECT_NE(run->inputs_json.find("\"orbital_rois_shadow_corrected\":" + std::to_string(s.rois)), std::string::npos)
      << run->inputs_json;
  const rovernav::eval::LocalizeEvaluation e = EvaluateLocalization(*store_, rovernav::eval::LocalizeEvalOptions{});
  EXPECT_LT(e.rms_error_m, 0.25);  // tied at the centroids it would be about 2 m
}

// prior_offset_east_m/_north_m/_deg on top of the synthetic prior's own 30 m / 10 deg: still found, as accurately.
TEST_F(LocalizeStageTest, APriorDisplacedFurtherIsStillRecovered) {
  InsertAll();
  LocalizeRunOptions o = Options();
  o.prior_offset_east_m = 25;
  o.prior_offset_north_m = -20;
  o.prior_offset_deg = -8;
  const LocalizeRunSummary s = RunLocalization(*store_, o);
  ASSERT_EQ(s.decision, "localized") << s.reason;
  const rovernav::eval::LocalizeEvaluation e = EvaluateLocalization(*store_, {});
  EXPECT_LT(e.rms_error_m, 0.25);
  EXPECT_LT(e.max_error_m, 0.5);
  const auto run = store::FindLocalizationRun(*store_, traverse_);
  ASSERT_TRUE(run);
  EXPECT_NE(run->options_json.find("\"prior_offset_deg\":-8"), std::string::npos) << run->options_json;
  // Displaced beyond the 2-sigma search (100 m): not found, and no confident wrong answer.
  o.prior_offset_east_m = 150;
  o.prior_offset_north_m = 0;
  o.prior_offset_deg = 0;
  EXPECT_EQ(RunLocalization(*store_, o).decision, "not_localized");
  o.prior_offset_deg = 200;  // outside [-180, 180]: an InputError, nothing stored
  EXPECT_THROW(RunLocalization(*store_, o), InputError);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_runs"), 2);
}

// A landmark merged with an observation from a camera that has it behind (a wrong merge upstream)
// loses that observation instead of failing the Ceres solve; too large a minimum size is an error.
TEST_F(LocalizeStageTest, ObservationsBehindTheirCameraAreDroppedAndSmallLandmarksFiltered) {
  InsertAll();
  const localize::RoverLandmark& first = truth_.input.landmarks.front();
  const auto& cam = truth_.input.camera;
  int behind = -1;
  for (std::size_t k = static_cast<std::size_t>(first.observations.front().keyframe) + 1;
       k < truth_.input.keyframes.size() && behind < 0; ++k) {
    const Rigid3d T_site_cam = truth_.input.keyframes[k].T_site_body * cam.T_body_cam;
    if ((T_site_cam.inverse() * first.p_site).z() < -1) behind = static_cast<int>(k);
  }
  ASSERT_GE(behind, 0);
  store::RoverRoiRecord roi;
  roi.frame_id = frames_[static_cast<std::size_t>(behind)];
  roi.roi_class = localize::ClassName(first.cls);
  roi.x_cam_m = 0;
  roi.y_cam_m = 0;
  roi.z_cam_m = 5;
  roi.size_m = first.size_m;
  roi.landmark_id = store::ListLandmarks(*store_, traverse_).front().landmark_id;
  store::InsertRoverRoi(*store_, roi);
  const LocalizeRunSummary s = RunLocalization(*store_, Options());
  EXPECT_EQ(s.decision, "localized") << s.reason;
  const auto run = store::FindLocalizationRun(*store_, traverse_);
  ASSERT_TRUE(run);
  EXPECT_NE(run->inputs_json.find("\"observations_behind_their_camera\":1"), std::string::npos) << run->inputs_json;
  EXPECT_NE(run->inputs_json.find("\"landmarks_below_min_size\":0"), std::string::npos);

  LocalizeRunOptions o = Options();
  o.min_landmark_size_m = 1e6;  // every landmark is smaller: a not_localized run naming the option
  const LocalizeRunSummary small = RunLocalization(*store_, o);
  EXPECT_EQ(small.decision, "not_localized");
  EXPECT_NE(small.reason.find("smaller than min_landmark_size_m 1e+06 m"), std::string::npos) << small.reason;
  const auto small_run = store::FindLocalizationRun(*store_, traverse_);
  ASSERT_TRUE(small_run);
  EXPECT_EQ(small_run->run_id, small.run_id);
  EXPECT_EQ(small_run->n_ties, 0);
  o.min_landmark_size_m = -1;
  EXPECT_THROW(RunLocalization(*store_, o), InputError);
  o.min_landmark_size_m = 0;
  for (double scale : {0.0, -2.0, std::nan("")}) {
    o.vo_sigma_scale.fill(1.0);
    o.vo_sigma_scale[3] = scale;
    try {
      RunLocalization(*store_, o);
      ADD_FAILURE() << "no InputError for vo_sigma_scale " << scale;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("vo_sigma_scale"), std::string::npos) << e.what();
    }
  }
  // The first run and the not_localized one of too small landmarks; the refused ones stored nothing.
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_runs"), 2);
}

// `rovernav roi --restart` replaces landmarks / orbital ROIs that localization rows reference:
// alone the delete fails on the foreign keys (and the transaction keeps everything); with the
// runs deleted first it goes through.
TEST_F(LocalizeStageTest, RoiRestartDropsTheLocalizationRunsThatUsedTheOldRois) {
  InsertAll();
  ASSERT_EQ(RunLocalization(*store_, Options()).decision, "localized");
  ASSERT_GT(Count(*store_, "SELECT COUNT(*) FROM localization_ties"), 0);
  {
    store::Transaction transaction(store_->db());
    EXPECT_ANY_THROW(store::DeleteRoverRois(*store_, traverse_));
  }
  EXPECT_GT(Count(*store_, "SELECT COUNT(*) FROM landmarks"), 0);
  {
    store::Transaction transaction(store_->db());
    EXPECT_EQ(store::DeleteLocalizationRunsOfTraverse(*store_, traverse_), 1);
    store::DeleteRoverRois(*store_, traverse_);
    transaction.Commit();
  }
  for (const char* table : {"localization_runs", "localized_poses", "landmark_positions", "localization_ties", "landmarks"})
    EXPECT_EQ(Count(*store_, std::string("SELECT COUNT(*) FROM ") + table), 0) << table;
  // The tile side: a second run, then the tile's ROIs replaced.
  InsertLandmarks();
  ASSERT_EQ(RunLocalization(*store_, Options()).decision, "localized");
  {
    store::Transaction transaction(store_->db());
    EXPECT_EQ(store::DeleteLocalizationRunsOfTile(*store_, tile_), 1);
    store::DeleteOrbitalRois(*store_, tile_);
    transaction.Commit();
  }
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_ties"), 0);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM orbital_rois"), 0);
}

TEST_F(LocalizeStageTest, TileWithoutTheTraverseIsNotLocalizedAndStoresOnlyTheRun) {
  InsertFramesAndVo();
  InsertLandmarks();
  SyntheticOptions o;
  o.path_length_m = 200;
  o.seed = 21;
  o.wrong_tile = true;
  tile_ = InsertTile(MakeSyntheticTraverse(o), "tile-wrong");
  const LocalizeRunSummary s = RunLocalization(*store_, Options());
  EXPECT_EQ(s.decision, "not_localized");
  EXPECT_FALSE(s.reason.empty());
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_runs WHERE decision = 'not_localized'"), 1);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localized_poses"), 0);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM poses_geo"), 0);
  const rovernav::eval::LocalizeEvaluation e = EvaluateLocalization(*store_, {});
  EXPECT_EQ(e.decision, "not_localized");
  EXPECT_TRUE(std::isnan(e.rms_error_m));
  EXPECT_GT(e.vo_only_final_error_m, 0);
}

TEST_F(LocalizeStageTest, BadInputIsAnInputErrorAndLeavesTheStoreUntouched) {
  // No VO, no landmarks, no tile yet.
  LocalizeRunOptions o;
  EXPECT_THROW(RunLocalization(*store_, o), InputError);  // --tile missing
  o.tile_id = 99;
  EXPECT_THROW(RunLocalization(*store_, o), InputError);  // no such tile
  tile_ = InsertTile(truth_, "tile-a");
  EXPECT_THROW(RunLocalization(*store_, Options()), InputError);  // no VO
  InsertFramesAndVo();
  EXPECT_THROW(RunLocalization(*store_, Options()), InputError);  // no landmarks
  InsertLandmarks();
  LocalizeRunOptions bad = Options();
  bad.localize.prior_sigma_deg = -3;
  EXPECT_THROW(RunLocalization(*store_, bad), InputError);
  bad = Options();
  bad.rig = "nocam";
  EXPECT_THROW(RunLocalization(*store_, bad), InputError);
  store::TileRecord dem;
  dem.kind = "dem";
  dem.path = "/nonexistent/dem.tif";
  dem.sha256 = "dem";
  dem.driver = "GTiff";
  dem.crs_wkt = MarsEquirectangularWkt(77.5, 0);
  dem.geotransform = {0, 1, 0, 0, 0, -1};
  dem.width = dem.height = dem.band_count = 1;
  dem.pixel_scale_m = 1;
  bad = Options();
  bad.tile_id = store_->InsertTile(dem).value;
  EXPECT_THROW(RunLocalization(*store_, bad), InputError);  // a DEM, not an orthoimage
  // A tile with only ground ROIs.
  store::TileRecord empty = store_->GetTile(tile_);
  empty.sha256 = "empty";
  bad = Options();
  bad.tile_id = store_->InsertTile(empty).value;
  EXPECT_THROW(RunLocalization(*store_, bad), InputError);
  EXPECT_EQ(Count(*store_, "SELECT COUNT(*) FROM localization_runs"), 0);
  EXPECT_THROW(EvaluateLocalization(*store_, {}), InputError);  // no run yet
}

}  // namespace
}  // namespace rovernav::pipeline
