// rovernav hazard / eval hazard over a simulated tiny traverse: per-frame candidates, grid cells
// and counters stored; resume and --restart; error paths leave the store untouched.
#include "pipeline/hazard_stage.h"

#include <gdal_priv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "common/test_traverse.h"
#include "tiny_scene_fixture.h"
#include "core/error.h"
#include "core/file_util.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "pipeline/exports.h"
#include "pipeline/evaluate.h"
#include "pipeline/ingest.h"
#include "pipeline/replay_stage.h"
#include "eval/truth_depth.h"
#include "store/hazard_table.h"
#include "store/map_table.h"
#include "store/query.h"
#include "store/vo_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

class HazardStageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("hazard-stage"));
    scene_ = new fs::path(rovernav::testing::TinyScene(*dir_));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
  }
  void SetUp() override {
    store_path_ = (rovernav::testing::MakeScratchDir(std::string("hazard-store-") +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name()) /
                   "store.sqlite")
                      .string();
    store_ = std::make_unique<store::Store>(store_path_);
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(*store_, *scene_ / "traverse", ingest);
    options_.show_progress = false;
    options_.pose_source = PoseSource::kTruth;
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(fs::path(store_path_).parent_path());
  }
  std::vector<store::FrameInfo> Frames(const std::string& rig = "locam") {
    const auto traverse = store_->ResolveTraverse("");
    return store_->ListFrames(traverse.id, store_->FindRig(traverse.rover_id, rig)->id);
  }
  // The run throws InputError and changes no row.
  void ExpectRejected(const HazardRunOptions& options, const std::string& fragment) {
    store_->db().Exec("PRAGMA wal_checkpoint(FULL)");
    const std::string before = rovernav::testing::StoreFingerprint(store_path_);
    try {
      RunHazardDetection(*store_, options);
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
    store_->db().Exec("PRAGMA wal_checkpoint(FULL)");
    EXPECT_EQ(rovernav::testing::StoreFingerprint(store_path_), before) << "store changed";
  }
  static fs::path* dir_;    // this suite's scratch space
  static fs::path* scene_;  // read only: shared by test processes
  std::string store_path_;
  std::unique_ptr<store::Store> store_;
  HazardRunOptions options_;
};
fs::path* HazardStageTest::dir_ = nullptr;
fs::path* HazardStageTest::scene_ = nullptr;

TEST_F(HazardStageTest, StoresCandidatesGridCellsAndCounters) {
  const HazardRunSummary summary = RunHazardDetection(*store_, options_);
  const auto frames = Frames();
  ASSERT_GE(frames.size(), 3u);
  EXPECT_EQ(summary.frames_processed, static_cast<int>(frames.size()));
  int candidates = 0;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto h = store::FindHazardFrame(*store_, frames[k].id);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->pose_source, "truth");
    EXPECT_EQ(h->sequence, static_cast<int>(k));
    EXPECT_TRUE(h->T_site_body.isApprox(*frames[k].T_site_body_truth, 1e-9));
    EXPECT_GT(h->cells_in_fov, 100);
    EXPECT_EQ(h->log_odds.size(), static_cast<std::size_t>(h->crop_rows * h->crop_cols));
    // The crop holds every updated cell: at least cells_in_fov observed values.
    int observed = 0;
    for (float l : h->log_odds) observed += !std::isnan(l);
    EXPECT_GE(observed, h->cells_in_fov);
    candidates += static_cast<int>(h->candidates.size());
    for (const auto& c : h->candidates) {
      EXPECT_GE(c.c_h, 0.0);
      EXPECT_LE(c.c_h, 1.0);
      EXPECT_GT(c.box_width_px, 0);
      EXPECT_GE(c.n_points, options_.detector.candidates.min_points);
    }
    const auto counters = store::GetWorkloadCounters(*store_, frames[k].id, "hazard");
    EXPECT_GT(counters.at("pixels_filtered"), 0);
    EXPECT_EQ(counters.at("image_width"), 160);
    for (const char* name : {"boxes", "template_match_area_px", "fast_corners", "descriptors", "pairs_compared"}) {
      EXPECT_TRUE(counters.count(name)) << name;
    }
  }
  EXPECT_EQ(candidates, summary.candidates);
  EXPECT_GT(summary.candidates, 0) << "the tiny scene has rocks in front of the LocCam";
  EXPECT_FALSE(store::FindHazardFrame(*store_, Frames("navcam")[0].id)) << "only the chosen rig";

  // The final grid rebuilt from the stored cells equals a fresh in-memory run's obstacle map.
  const auto traverse = store_->ResolveTraverse("");
  const auto rig = *store_->FindRig(traverse.rover_id, "locam");
  const hazard::OccupancyGrid grid = LoadFinalGrid(*store_, traverse, rig);
  EXPECT_EQ(static_cast<int>(grid.ObstacleCells().size()), summary.obstacle_cells);
}

// `rovernav replay --sol` costs the stored hazard counters as hazard steps.
TEST_F(HazardStageTest, ReplayCostsTheHazardSteps) {
  RunHazardDetection(*store_, options_);
  const auto frames = Frames();
  SolReplayOptions replay;
  replay.sol = frames.front().sol;
  const SolReplay result = ReplaySol(*store_, replay);
  int hazard_steps = 0;
  for (const auto& step : result.steps) {
    if (step.prediction.mode != fpga::Mode::kHazard) continue;
    ++hazard_steps;
    EXPECT_GT(step.prediction.step_s, 0.0);
  }
  int frames_of_sol = 0;
  for (const auto& f : frames) frames_of_sol += f.sol == replay.sol;
  EXPECT_EQ(hazard_steps, frames_of_sol);
}

TEST_F(HazardStageTest, ResumesAndRestarts) {
  options_.frame_indices = {0, 1};
  EXPECT_EQ(RunHazardDetection(*store_, options_).frames_processed, 2);
  options_.frame_indices = {};
  const HazardRunSummary resumed = RunHazardDetection(*store_, options_);
  EXPECT_EQ(resumed.frames_already_done, 2);
  EXPECT_EQ(resumed.frames_processed, static_cast<int>(Frames().size()) - 2);
  const int obstacle_cells = resumed.obstacle_cells;
  options_.restart = true;
  const HazardRunSummary again = RunHazardDetection(*store_, options_);
  EXPECT_EQ(again.frames_processed, static_cast<int>(Frames().size()));
  EXPECT_EQ(again.frames_already_done, 0);
  EXPECT_EQ(again.obstacle_cells, obstacle_cells) << "resume gives the same grid as one run";
  const auto rows = store::RunReadOnlyQuery(
      store_->db(), "SELECT count(*) FROM workload_counters WHERE stage = 'hazard' AND counter = 'boxes'");
  EXPECT_EQ(rows.rows[0][0].text, std::to_string(Frames().size()));
}

// A run interrupted after some frames and resumed stores the same log-odds, bit for bit, as one
// uninterrupted run: the resumed grid is rebuilt from the stored float32 cells, so the live grid
// must hold no more precision than those (it differed by up to 1.9e-6).
TEST_F(HazardStageTest, ResumedRunStoresTheCleanRunsLogOddsByteForByte) {
  const auto frames = Frames();
  ASSERT_GE(frames.size(), 4u);
  for (int k = 0; k < static_cast<int>(frames.size()) / 2; ++k) options_.frame_indices.push_back(k);
  ASSERT_EQ(RunHazardDetection(*store_, options_).frames_processed, static_cast<int>(frames.size()) / 2);
  options_.frame_indices.clear();
  const HazardRunSummary resumed = RunHazardDetection(*store_, options_);
  EXPECT_EQ(resumed.frames_already_done, static_cast<int>(frames.size()) / 2);

  store::Store clean(":memory:");
  IngestOptions ingest;
  ingest.show_progress = false;
  IngestTraverse(clean, *scene_ / "traverse", ingest);
  const HazardRunSummary one_run = RunHazardDetection(clean, options_);
  EXPECT_EQ(one_run.frames_processed, static_cast<int>(frames.size()));
  EXPECT_EQ(resumed.obstacle_cells, one_run.obstacle_cells);
  int frames_with_observed_cells = 0;
  for (const store::FrameInfo& f : frames) {
    const auto a = store::FindHazardFrame(*store_, f.id), b = store::FindHazardFrame(clean, f.id);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->crop_ix, b->crop_ix);
    EXPECT_EQ(a->crop_iy, b->crop_iy);
    ASSERT_EQ(a->log_odds.size(), b->log_odds.size()) << "frame " << f.id.value;
    EXPECT_EQ(std::memcmp(a->log_odds.data(), b->log_odds.data(), a->log_odds.size() * sizeof(float)), 0)
        << "log_odds of frame " << f.id.value << " differ";
    EXPECT_EQ(a->candidates.size(), b->candidates.size());
    frames_with_observed_cells +=
        std::any_of(a->log_odds.begin(), a->log_odds.end(), [](float l) { return !std::isnan(l) && l != 0; });
  }
  EXPECT_EQ(frames_with_observed_cells, static_cast<int>(frames.size())) << "every frame updated some cells";
}

TEST_F(HazardStageTest, UsesVoPosesWhenStored) {
  store::VoFrameRecord vo;
  vo.frame_id = Frames()[0].id;
  vo.T_site_body = Rigid3d::Identity();
  vo.T_site_body.translation() = Eigen::Vector3d(0.25, -0.5, 0);
  store::InsertVoFrame(*store_, vo);
  options_.pose_source = PoseSource::kAuto;
  options_.frame_indices = {0};
  RunHazardDetection(*store_, options_);
  const auto h = store::FindHazardFrame(*store_, Frames()[0].id);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->pose_source, "vo");
  EXPECT_NEAR(h->T_site_body.translation().y(), -0.5, 1e-12);
}

TEST_F(HazardStageTest, ErrorsLeaveTheStoreUntouched) {
  HazardRunOptions o = options_;
  o.traverse = "no-such-traverse";
  ExpectRejected(o, "no-such-traverse");
  o = options_;
  o.rig = "hazcam";
  ExpectRejected(o, "hazcam");
  o = options_;
  o.frame_indices = {99};
  ExpectRejected(o, "outside");
  o = options_;
  o.frame_indices = {2, 1};
  ExpectRejected(o, "increasing");
  o = options_;
  o.grid.c_nd = 0.9;
  ExpectRejected(o, "c_nd");
  o = options_;
  o.detector.matching.min_ncc = 2;
  ExpectRejected(o, "detector");
  o = options_;
  o.pose_source = PoseSource::kVo;
  ExpectRejected(o, "run rovernav vo first");
  // A traverse without frames of the rig.
  const std::string locam_frames =
      "(SELECT frame_id FROM frames WHERE rig_id = (SELECT rig_id FROM camera_rigs WHERE name = 'locam'))";
  store_->db().Exec("DELETE FROM frame_images WHERE frame_id IN " + locam_frames);
  store_->db().Exec("DELETE FROM frames WHERE frame_id IN " + locam_frames);
  ExpectRejected(options_, "has no frames");
  EXPECT_THROW(ParsePoseSource("gps"), InputError);
}

// --truth-depth: the simulator's depth maps replace stereo, and the run says so (schema 0013); a
// folder without truth.json, or one of whose maps is missing, is rejected before anything is
// written, and so is a run that would mix stereo and truth depths in one grid.
TEST_F(HazardStageTest, TruthDepthRunsAndBadFoldersAreRejected) {
  const fs::path truth = *scene_ / "truth";
  HazardRunOptions o = options_;
  o.truth_depth_dir = (*dir_ / "no-such-truth").string();
  ExpectRejected(o, "truth.json");
  // A copy of the truth folder missing the second frame's map.
  const fs::path partial = fs::path(store_path_).parent_path() / "partial-truth";
  fs::copy(truth, partial, fs::copy_options::recursive);
  const rovernav::eval::TruthDepthMaps maps(partial, "locam");
  const fs::path second = maps.PathAt(Frames()[1].timestamp_s);
  ASSERT_TRUE(fs::remove(second));
  o.truth_depth_dir = partial.string();
  ExpectRejected(o, second.filename().string());
  o.detector.dense.enabled = false;  // the corner path cannot take depth maps
  o.truth_depth_dir = truth.string();
  ExpectRejected(o, "dense path");

  o = options_;
  o.truth_depth_dir = truth.string();
  const HazardRunSummary summary = RunHazardDetection(*store_, o);
  EXPECT_EQ(summary.frames_processed, static_cast<int>(Frames().size()));
  // No block matching was done: the stored workload counters say so.
  const auto rows = store::RunReadOnlyQuery(store_->db(),
                                            "SELECT count(*), sum(value) FROM workload_counters "
                                            "WHERE stage = 'hazard' AND counter = 'disparity_ops'");
  EXPECT_EQ(rows.rows[0][0].text, std::to_string(Frames().size()));
  EXPECT_EQ(rows.rows[0][1].text, "0");
  const auto traverse = store_->ResolveTraverse("");
  const auto rig = store_->ResolveRig(traverse, "locam");
  EXPECT_EQ(ListHazardRun(*store_, traverse, rig).depth_source, "truth");
  // The costmap export says so too.
  CostmapExportOptions exported;
  exported.out_dir = (fs::path(store_path_).parent_path() / "costmap").string();
  const CostmapExport costmap = ExportCostmap(*store_, exported);
  EXPECT_EQ(costmap.depth_source, "truth");
  EXPECT_NE(ReadFileText(costmap.yaml_path).find("# depths: truth (hazard --truth-depth"), std::string::npos);
  // A stereo run cannot resume the truth-depth grid, nor restart only some of its frames.
  ExpectRejected(options_, "--restart");
  o = options_;
  o.restart = true;
  o.frame_indices = {0};
  ExpectRejected(o, "took its depths from truth");
  o.frame_indices.clear();
  RunHazardDetection(*store_, o);
  EXPECT_EQ(ListHazardRun(*store_, traverse, rig).depth_source, "stereo");
}

// A hand-made rocks.csv against the stored map: one tall rock on an obstacle, one tall rock 2 m in
// front of the first frame's camera away from every obstacle (a miss within 5 m), one short rock on
// the same obstacle (which stays correct), one tall rock outside every field of view.
TEST_F(HazardStageTest, EvaluationFollowsTheDocumentedMatchingRule) {
  RunHazardDetection(*store_, options_);
  const auto traverse = store_->ResolveTraverse("");
  const auto rig = *store_->FindRig(traverse.rover_id, "locam");
  const hazard::OccupancyGrid grid = LoadFinalGrid(*store_, traverse, rig);
  cv::Mat obstacle(grid.height(), grid.width(), CV_8U, cv::Scalar(0));
  for (const auto& c : grid.ObstacleCells()) obstacle.at<std::uint8_t>(c.iy, c.ix) = 1;
  cv::Mat labels;
  const int components = cv::connectedComponents(obstacle, labels, 8, CV_32S) - 1;
  ASSERT_GE(components, 1) << "the tiny scene needs an obstacle for this test";
  std::vector<Eigen::Vector2d> first_cell(static_cast<std::size_t>(components + 1), Eigen::Vector2d::Constant(NAN));
  for (int iy = 0; iy < labels.rows; ++iy)
    for (int ix = 0; ix < labels.cols; ++ix) {
      const int l = labels.at<int>(iy, ix);
      if (l > 0 && std::isnan(first_cell[l].x())) first_cell[l] = grid.CellCenter(ix, iy);
    }
  const Rigid3d T = *Frames()[0].T_site_body_truth;
  const auto fov = hazard::OccupancyGrid::FieldOfView(T, store_->GetRig(rig.id).rig, grid.options().fov_depth_m);
  const Eigen::Vector2d forward = ((fov[1] + fov[2]) / 2 - fov[0]).normalized();
  const Eigen::Vector2d lateral(-forward.y(), forward.x());
  // The missed rock: in frame 0's field of view within 5 m, at least 0.5 m from every obstacle.
  auto clear_of_obstacles = [&](const Eigen::Vector2d& p) {
    for (const auto& c : grid.ObstacleCells())
      if ((grid.CellCenter(c.ix, c.iy) - p).norm() < 0.5) return false;
    return true;
  };
  std::optional<Eigen::Vector2d> free_spot;
  for (double ahead_m : {2.0, 1.5, 2.5, 3.0, 3.5})
    for (double side_m : {0.0, 0.4, -0.4, 0.8, -0.8})
      if (!free_spot && clear_of_obstacles(fov[0] + ahead_m * forward + side_m * lateral))
        free_spot = fov[0] + ahead_m * forward + side_m * lateral;
  ASSERT_TRUE(free_spot) << "no obstacle-free spot 1.5-3.5 m ahead of frame 0";
  const Eigen::Vector2d miss = *free_spot;
  const Eigen::Vector2d outside = fov[0] - 30.0 * forward;
  const fs::path truth = fs::path(store_path_).parent_path() / "truth";
  fs::create_directories(truth);
  fs::copy_file(*scene_ / "truth" / "truth.json", truth / "truth.json");  // this scene's frames
  {
    std::ofstream csv(truth / "rocks.csv");
    csv << "id,x_m,y_m,z_top_m,diameter_m,height_m\n";
    csv << "1," << first_cell[1].x() << "," << first_cell[1].y() << ",0,0.2,0.4\n";
    csv << "2," << miss.x() << "," << miss.y() << ",0,0.2,0.4\n";
    csv << "3," << first_cell[1].x() << "," << first_cell[1].y() << ",0,0.2,0.05\n";
    csv << "4," << outside.x() << "," << outside.y() << ",0,0.2,0.4\n";
  }
  rovernav::eval::HazardEvalOptions eval;
  eval.truth_dir = truth.string();
  eval.match_tolerance_m = 0;
  const rovernav::eval::HazardEvaluation e = EvaluateHazard(*store_, eval);
  EXPECT_EQ(e.truth_rocks, 2) << "rock 3 is short, rock 4 outside the propagated field of view";
  EXPECT_EQ(e.detected_rocks, 1);
  EXPECT_EQ(e.obstacles, components);
  EXPECT_EQ(e.correct_obstacles, 1);
  EXPECT_EQ(e.false_positives, components - 1);
  EXPECT_EQ(e.false_positives_on_small_rocks, 0);
  // Each false positive listed: a group of the obstacle map (at least min_obstacle_cells), away
  // from the one truth rock it would otherwise have hit.
  ASSERT_EQ(static_cast<int>(e.false_positive_obstacles.size()), e.false_positives);
  for (const auto& f : e.false_positive_obstacles) {
    EXPECT_GE(f.cells, grid.options().min_obstacle_cells);
    EXPECT_TRUE(std::isfinite(f.nearest_rock_m));
    EXPECT_GT((Eigen::Vector2d(f.x_m, f.y_m) - first_cell[1]).norm(), 0.1);
  }
  EXPECT_EQ(e.missed_within_5m, 1);
  ASSERT_EQ(e.recall_by_height.size(), 3u);
  EXPECT_EQ(e.recall_by_height[0].truth + e.recall_by_height[1].truth, 0);
  EXPECT_EQ(e.recall_by_height[2].truth, 2) << "both 0.4 m rocks are in the top bin (>= H + 15 cm)";
  EXPECT_EQ(e.recall_by_height[2].found, 1);
  EXPECT_DOUBLE_EQ(e.recall_by_height[2].min, e.height_threshold_m + 0.15);
  ASSERT_EQ(e.misses.size(), 1u);
  EXPECT_EQ(e.misses[0].rock_id, 2);
  EXPECT_LE(e.misses[0].closest_m, (miss - fov[0]).norm() + 1e-6)
      << "the nearest in-FOV range over all frames (the rover drives on)";
  EXPECT_DOUBLE_EQ(e.precision, 1.0 / components);
  EXPECT_DOUBLE_EQ(e.recall, 0.5);
  const double b2 = 1.5 * 1.5;
  EXPECT_NEAR(e.f_beta, (1 + b2) * e.precision * e.recall / (b2 * e.precision + e.recall), 1e-12);
  eval.truth_dir = (truth / "missing").string();
  EXPECT_THROW(EvaluateHazard(*store_, eval), InputError);
  std::ofstream(truth / "rocks.csv") << "id,x_m\n1,2\n";
  eval.truth_dir = truth.string();
  EXPECT_THROW(EvaluateHazard(*store_, eval), InputError) << "columns missing";
}

// eval hazard scores only against the truth of the stored traverse: a truth.json whose frames are
// elsewhere, or lack one of the stored frames, is refused naming it, before any rock is read.
TEST_F(HazardStageTest, EvaluationRefusesTheTruthOfAnotherScene) {
  options_.frame_indices = {0, 1};
  RunHazardDetection(*store_, options_);
  const fs::path truth = fs::path(store_path_).parent_path() / "other-truth";
  fs::create_directories(truth);
  fs::copy_file(*scene_ / "truth" / "rocks.csv", truth / "rocks.csv");
  nlohmann::json index = nlohmann::json::parse(ReadFileText(*scene_ / "truth" / "truth.json"));
  rovernav::eval::HazardEvalOptions eval;
  eval.truth_dir = truth.string();
  auto expect_refused = [&](const nlohmann::json& json, const std::string& fragment) {
    std::ofstream(truth / "truth.json") << json.dump();
    try {
      EvaluateHazard(*store_, eval);
      ADD_FAILURE() << "no InputError for " << fragment;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((truth / "truth.json").string() + ": not the truth of traverse"),
                std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  nlohmann::json moved = index;
  moved["frames"].back()["truth_pose"]["position"][0] =
      moved["frames"].back()["truth_pose"]["position"][0].get<double>() + 0.5;
  expect_refused(moved, "0.500 m from the stored truth pose");
  nlohmann::json fewer = index;
  fewer["frames"].erase(fewer["frames"].begin());
  expect_refused(fewer, "no frame of rig");
  std::ofstream(truth / "truth.json") << index.dump();
  EXPECT_NO_THROW(EvaluateHazard(*store_, eval)) << "the scene's own truth";
  fs::remove(truth / "truth.json");
  EXPECT_THROW(EvaluateHazard(*store_, eval), InputError) << "no truth.json";
}

// export elevation: two hand-made elevation maps overlapping in one cell; the mosaic holds the
// point-count weighted mean there, each map's own value elsewhere, nodata outside, in the site CRS.
TEST_F(HazardStageTest, ElevationMosaicIsTheWeightedMeanInTheSiteCrs) {
  const auto frames = Frames("navcam");
  auto make = [](store::FrameId id, double min_x, float h, int n) {
    store::ElevationMapRecord m;
    m.frame_id = id;
    m.cell_size_m = 0.5;
    m.min_x_m = min_x;
    m.max_y_m = 1.0;
    m.rows = 2;
    m.cols = 2;
    m.mean_height_m.assign(4, h);
    m.min_height_m = m.max_height_m = m.mean_height_m;
    m.point_count.assign(4, n);
    m.filled_cells = 4;
    return m;
  };
  store::InsertElevationMap(*store_, make(frames[0].id, 0.0, 1.0f, 1));   // x 0..1, y 0..1
  store::InsertElevationMap(*store_, make(frames[1].id, 0.5, 2.0f, 3));   // x 0.5..1.5: overlaps column 1
  ElevationExportOptions o;
  o.out_path = (fs::path(store_path_).parent_path() / "dem.tif").string();
  const ElevationExport e = ExportElevation(*store_, o);
  EXPECT_EQ(e.maps, 2);
  EXPECT_EQ(e.cols, 3);
  EXPECT_EQ(e.rows, 2);
  EXPECT_EQ(e.filled_cells, 6);
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(o.out_path.c_str(), GA_ReadOnly));
  ASSERT_NE(ds, nullptr);
  double gt[6];
  ds->GetGeoTransform(gt);
  const CrsConverter crs(ds->GetProjectionRef());
  const store::SiteRecord site = store_->ListSites().at(0);
  const SiteFrame frame(Ellipsoid{site.body, site.a_m, site.inv_f > 0 ? 1 / site.inv_f : 0},
                        Geodetic{site.origin_lat_deg, site.origin_lon_deg, site.origin_height_m});
  auto sample = [&](double x, double y) {
    const Geodetic g = frame.ToGeodetic(Eigen::Vector3d(x, y, 0));
    const Eigen::Vector2d en = crs.ProjectedFromGeodetic(g.lat_deg, g.lon_deg);
    const int col = static_cast<int>(std::floor((en.x() - gt[0]) / gt[1]));
    const int row = static_cast<int>(std::floor((en.y() - gt[3]) / gt[5]));
    float v = NAN;
    if (col < 0 || row < 0 || col >= ds->GetRasterXSize() || row >= ds->GetRasterYSize()) return v;
    EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Read, col, row, 1, 1, &v, 1, 1, GDT_Float32, 0, 0), CE_None);
    return v;
  };
  const double h0 = site.origin_height_m;
  EXPECT_NEAR(sample(0.25, 0.5), h0 + 1.0, 1e-3);
  EXPECT_NEAR(sample(0.75, 0.5), h0 + (1.0 * 1 + 2.0 * 3) / 4, 1e-3);
  EXPECT_NEAR(sample(1.25, 0.75), h0 + 2.0, 1e-3);
  int has_nodata = 0;
  EXPECT_EQ(ds->GetRasterBand(1)->GetNoDataValue(&has_nodata), -32768);
  EXPECT_EQ(has_nodata, 1);
  GDALClose(ds);
}

}  // namespace
}  // namespace rovernav::pipeline
