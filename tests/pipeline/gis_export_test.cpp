// rovernav export gpkg / mmgis / kml over the simulator's tiny scene (seed 1): ingested, VO,
// hazard, mapping of one frame and orbital ROIs run as stages; rover landmarks and a localized run
// (the 2 m traverse does not localize) written through the store API from the VO keyframes and the
// stored ROIs, so that every layer has rows. The files are re-read with GDAL/OGR and
// the MMGIS reader; MMGIS's own test mission (../shared/data) checks the reader and the CRS.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/test_traverse.h"
#include "core/error.h"
#include "core/file_util.h"
#include "geometry/crs.h"
#include "pipeline/gis_export.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/ingest.h"
#include "pipeline/localize_geo.h"
#include "pipeline/localize_stage.h"
#include "pipeline/map_stage.h"
#include "pipeline/report.h"
#include "pipeline/roi_stage.h"
#include "pipeline/vo_stage.h"
#include "sim/sim_options.h"
#include "sim/simulator.h"
#include "store/localize_table.h"
#include "store/roi_table.h"
#include "tiny_scene_fixture.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;
constexpr double kMarsRadiusM = 3396190;

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(ds); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

DatasetPtr OpenVector(const fs::path& path) {
  GDALAllRegister();
  return DatasetPtr(static_cast<GDALDataset*>(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
}

std::int64_t Count(store::Store& store, const std::string& sql) {
  auto s = store.db().Cached(sql);
  EXPECT_TRUE(s->Step()) << sql;
  return s->Int(0);
}

// Files in a directory, by name.
std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class GisExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(rovernav::testing::MakeScratchDir("gis-export"));
    const fs::path scene = rovernav::testing::TinyScene(*dir_);
    scene_ = new fs::path(scene);
    store_path_ = new std::string((*dir_ / "store.sqlite").string());
    store::Store store(*store_path_);
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(store, scene / "traverse", ingest);
    tile_ = IngestOrbital(store, (scene / "orbital" / "ortho.tif").string(), (scene / "orbital" / "dem.tif").string())
                .image_tile_id.value;
    VoRunOptions vo;
    vo.show_progress = false;
    RunVisualOdometry(store, vo);
    HazardRunOptions hazard;
    hazard.show_progress = false;
    RunHazardDetection(store, hazard);
    MapRunOptions map;
    map.rig = "navcam";
    map.show_progress = false;
    map.frame_indices = {0};
    map.pyramid_level = 1;
    RunMapping(store, map);
    OrbitalRoiRunOptions orbital;
    orbital.tile_id = tile_;
    orbital.model.train_from = scene.string();
    RunOrbitalRoi(store, orbital);
    InsertLocalizedRun(store);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete scene_;
    delete store_path_;
  }

  // Rover landmarks (through the store API: training the rover ROI model on the scene takes most of
  // a minute) 0.1 m east of up to 8 of the tile's rock and outcrop ROIs; then a localized run on the
  // tile: the VO keyframes shifted 0.3 m east as T_map_body, the landmarks where they were, each
  // tied to its ROI with residual = landmark - ROI (its ground position when it has one); and a
  // later run that did not localize, which the exports must pass over.
  static void InsertLocalizedRun(store::Store& store) {
    const store::TraverseRecord traverse = store.ResolveTraverse("");
    const store::RigRecord rig = store.ResolveRig(traverse, "locam");
    const store::TileRecord tile = store.GetTile(store::TileId{tile_});
    const GeoContext geo(store.GetSite(traverse.site_id), tile);
    const std::vector<KeyframeRow> keyframes = LocalizationKeyframes(store, traverse, rig);
    std::vector<std::pair<std::int64_t, store::OrbitalRoiRecord>> landmarks;
    for (const store::OrbitalRoiRecord& r : store::ListOrbitalRois(store, tile.id)) {
      if (r.roi_class == "ground" || landmarks.size() == 8) continue;
      store::LandmarkRecord l;
      l.traverse_id = traverse.id;
      l.roi_class = r.roi_class;
      const Eigen::Vector3d p = geo.site.FromGeodetic({r.lat_deg, r.lon_deg, geo.site.origin().height_m});
      l.x_m = p.x() + 0.1;
      l.y_m = p.y();
      l.z_m = p.z();
      l.covariance = {0.04, 0, 0, 0, 0.04, 0, 0, 0, 0.04};
      l.size_m = r.size_m;
      l.n_obs = 2;
      l.first_frame_id = keyframes.front().frame.id;
      l.last_frame_id = keyframes.back().frame.id;
      l.pose_source = "vo";
      landmarks.emplace_back(store::InsertLandmark(store, l), r);
    }
    store::LocalizationRunRecord run;
    run.traverse_id = traverse.id;
    run.rig_id = rig.id;
    run.tile_id = tile.id;
    run.decision = "localized";
    run.reason = "test: written through the store API";
    run.options_json = run.inputs_json = run.evidence_json = "{}";
    run.yaw_deg = 0;
    run.tx_m = 0.3;
    run.ty_m = run.tz_m = 0;
    run_id_ = store::InsertLocalizationRun(store, run);
    for (const KeyframeRow& k : keyframes) {
      store::LocalizedPoseRecord p;
      p.frame_id = k.frame.id;
      p.T_map_body = k.vo.T_site_body;
      p.T_map_body.translation().x() += 0.3;
      p.position_covariance = Eigen::Vector3d(0.04, 0.09, 0.01).asDiagonal();
      p.sigma_m = 0.3;
      p.geo = geo.ToGeo(p.T_map_body.translation());
      store::InsertLocalizedPose(store, run_id_, p);
    }
    for (std::size_t i = 0; i < landmarks.size(); ++i) {
      const auto& [id, roi] = landmarks[i];
      const store::LandmarkRecord l = store::ListLandmarks(store, traverse.id)[i];
      store::LandmarkPositionRecord p;
      p.landmark_id = id;
      p.p_map = Eigen::Vector3d(l.x_m, l.y_m, l.z_m);
      p.covariance = Eigen::Vector3d(0.01, 0.04, 0.01).asDiagonal();
      p.sigma_m = 0.2;
      p.geo = geo.ToGeo(p.p_map);
      store::InsertLandmarkPosition(store, run_id_, p);
      if (i % 4 == 3) continue;  // some landmarks stay untied
      const Eigen::Vector2d roi_en =
          geo.crs.ProjectedFromGeodetic(roi.ground_lat_deg.value_or(roi.lat_deg), roi.ground_lon_deg.value_or(roi.lon_deg));
      store::LocalizationTieRecord t;
      t.landmark_id = id;
      t.roi_id = roi.roi_id;
      t.residual_e_m = p.geo.easting_m - roi_en.x();
      t.residual_n_m = p.geo.northing_m - roi_en.y();
      store::InsertLocalizationTie(store, run_id_, t);
    }
    run.decision = "not_localized";
    run.reason = "test: a later run that did not localize";
    store::InsertLocalizationRun(store, run);
  }

  void SetUp() override { store_ = std::make_unique<store::Store>(*store_path_, store::OpenMode::kReadOnly); }

  // Keyframe poses of a source the store holds (what the poses layer must have).
  std::int64_t KeyframesWith(const std::string& column) {
    return Count(*store_,
                 "SELECT COUNT(*) FROM vo_frames v JOIN frames f USING (frame_id) JOIN camera_rigs r USING (rig_id) "
                 "WHERE r.name = 'locam' AND v.is_keyframe AND " + column);
  }
  std::map<std::string, std::int64_t> ExpectedPoses() {
    return {{"vo", KeyframesWith("1")},
            {"localized", Count(*store_, "SELECT COUNT(*) FROM localized_poses WHERE run_id = " + std::to_string(run_id_))},
            {"prior", KeyframesWith("f.prior_x_m IS NOT NULL")},
            {"truth", KeyframesWith("f.truth_x_m IS NOT NULL")}};
  }

  static inline fs::path* dir_ = nullptr;
  static inline fs::path* scene_ = nullptr;  // ctest's tiny scene, read only
  static inline std::string* store_path_ = nullptr;
  static inline std::int64_t tile_ = 0, run_id_ = 0;
  std::unique_ptr<store::Store> store_;
};

// The report of a localized run (issue 30 item 4): the summary says localized with the run's tie
// count, the trajectory draws the localized track with its ellipses, the error figure has the
// localized series, the tie residuals are drawn and the landmark table names each tie. On a copy
// of the store without the later not_localized run, so that the localized run is the latest.
TEST_F(GisExportTest, ReportOfALocalizedRunDrawsItsTrackEllipsesAndTies) {
  const fs::path copy = *dir_ / "report-localized.sqlite";
  fs::copy_file(*store_path_, copy, fs::copy_options::overwrite_existing);
  std::int64_t ties = 0;
  {
    store::Store store(copy.string());
    store.db().Exec("DELETE FROM localization_runs WHERE decision = 'not_localized'");
    ties = Count(store, "SELECT COUNT(*) FROM localization_ties WHERE run_id = " + std::to_string(run_id_));
    store.db().Exec("UPDATE localization_runs SET n_ties = " + std::to_string(ties) + " WHERE run_id = " + std::to_string(run_id_));
  }
  ASSERT_GT(ties, 0);
  store::Store store(copy.string(), store::OpenMode::kReadOnly);
  ReportOptions o;
  o.out_dir = (*dir_ / "report-localized").string();
  const Report report = WriteReport(store, o);
  EXPECT_EQ(report.decision, "localized");
  const std::string html = rovernav::ReadFileText(report.index_path);
  EXPECT_NE(html.find("Localized on tile " + std::to_string(tile_) + " (run " + std::to_string(run_id_) + ", " +
                      std::to_string(ties) + " ties)"),
            std::string::npos);
  EXPECT_EQ(html.find("Not localized"), std::string::npos);
  std::map<std::string, std::string> figure_of;
  for (const ReportSection& section : report.sections) figure_of[section.title] = section.figure;
  EXPECT_EQ(figure_of["Trajectory over the orbital tile"], "trajectory.svg");
  EXPECT_EQ(figure_of["Position error against distance"], "position_error.svg");
  EXPECT_EQ(figure_of["Tie residuals"], "tie_residuals.svg");
  for (const char* file : {"trajectory.svg", "position_error.svg", "tie_residuals.svg"})
    EXPECT_GT(fs::file_size(fs::path(o.out_dir) / file), 1000u) << file;
  // The alt texts list the legends: the localized track with its 3-sigma ellipses over the tile,
  // the localized error series, and the tie residuals' RMS circle.
  const auto alt_of = [&](const std::string& file) {
    const std::size_t img = html.find("<img src=\"" + file + "\"");
    if (img == std::string::npos) return std::string();
    const std::size_t from = html.find("alt=\"", img) + 5;
    return html.substr(from, html.find('"', from) - from);
  };
  const std::string trajectory = alt_of("trajectory.svg");
  EXPECT_NE(trajectory.find("localized"), std::string::npos) << trajectory;
  EXPECT_NE(trajectory.find("3-sigma ellipses"), std::string::npos) << trajectory;
  EXPECT_NE(trajectory.find("truth"), std::string::npos) << trajectory;
  EXPECT_NE(alt_of("position_error.svg").find("localized"), std::string::npos) << alt_of("position_error.svg");
  EXPECT_NE(alt_of("tie_residuals.svg").find("RMS radius"), std::string::npos) << alt_of("tie_residuals.svg");
  // Provenance: the fixture's stage runs with their configuration hashes, and what the mapping run
  // set apart from the defaults (pyramid level 1); the VO run used the defaults.
  EXPECT_NE(html.find("Stage runs and their configurations"), std::string::npos);
  for (const char* sql : {"SELECT config_sha256 FROM stage_runs WHERE stage = 'map'",
                          "SELECT config_sha256 FROM stage_runs WHERE stage = 'vo'"}) {
    auto q = store.db().Cached(sql);
    ASSERT_TRUE(q->Step()) << sql;
    EXPECT_NE(html.find("<td>" + q->Text(0).substr(0, 12) + "</td>"), std::string::npos) << sql;
  }
  EXPECT_NE(html.find("<td><code>pyramid_level: 1<br></code></td>"), std::string::npos);
  EXPECT_NE(html.find("<td>vo</td>"), std::string::npos);
  // The landmark table: a row per landmark, and the untied ones end with "-" for ROI and residual.
  const std::int64_t landmarks = Count(store, "SELECT COUNT(*) FROM landmarks");
  ASSERT_LE(landmarks, o.max_landmarks);
  int untied_rows = 0;
  for (std::size_t p = 0; (p = html.find("<td>-</td><td>-</td></tr>", p)) != std::string::npos; ++p) ++untied_rows;
  EXPECT_EQ(untied_rows, landmarks - ties);
}

TEST_F(GisExportTest, GeoPackageHoldsEveryLayerWithTheStoresRowsInTheTilesMarsCrs) {
  const fs::path out_dir = *dir_ / "gpkg";
  fs::create_directories(out_dir);
  GpkgExportOptions o;
  o.out_path = (out_dir / "tiny.gpkg").string();
  o.tile_id = tile_;
  const GpkgExport e = ExportGeoPackage(*store_, o);
  ASSERT_TRUE(e.localization_run_id);
  EXPECT_EQ(*e.localization_run_id, run_id_);
  EXPECT_EQ(Listing(out_dir), (std::vector<std::string>{"tiny.gpkg", "tiny_costmap.tif", "tiny_elevation.tif"}));

  const DatasetPtr ds = OpenVector(o.out_path);
  ASSERT_TRUE(ds) << o.out_path;
  EXPECT_STREQ(ds->GetDriver()->GetDescription(), "GPKG");
  const std::vector<std::string> names = {"poses", "trajectory", "landmarks", "orbital_rois", "ties", "obstacles"};
  ASSERT_EQ(ds->GetLayerCount(), static_cast<int>(names.size()));
  const std::string tile_crs = CrsConverter(store_->GetTile(store::TileId{tile_}).crs_wkt).Name();
  for (int i = 0; i < ds->GetLayerCount(); ++i) {
    OGRLayer* layer = ds->GetLayer(i);
    EXPECT_EQ(layer->GetName(), names[static_cast<std::size_t>(i)]);
    const OGRSpatialReference* srs = layer->GetSpatialRef();
    ASSERT_NE(srs, nullptr) << layer->GetName();
    EXPECT_TRUE(srs->IsProjected());
    EXPECT_DOUBLE_EQ(srs->GetSemiMajor(), kMarsRadiusM) << layer->GetName();
    EXPECT_DOUBLE_EQ(srs->GetSemiMinor(), kMarsRadiusM) << layer->GetName();
    EXPECT_EQ(std::string(srs->GetName()), tile_crs);
  }

  // poses: one point per keyframe and source.
  std::map<std::string, std::int64_t> poses;
  OGRLayer* layer = ds->GetLayerByName("poses");
  for (auto& f : *layer) ++poses[f->GetFieldAsString("source")];
  const auto expected = ExpectedPoses();
  for (const auto& [source, n] : expected) {
    EXPECT_GT(n, 1) << source;
    EXPECT_EQ(poses[source], n) << source;
  }
  EXPECT_EQ(layer->GetFeatureCount(), expected.at("vo") + expected.at("localized") + expected.at("prior") + expected.at("truth"));
  // Localized points are where the store put them in the tile's CRS; their sigmas are the covariance's.
  std::map<std::int64_t, std::pair<double, double>> stored;
  for (const auto& p : store::ListLocalizedPoses(*store_, run_id_)) stored[p.frame_id.value] = {p.geo.easting_m, p.geo.northing_m};
  layer->SetAttributeFilter("source = 'localized'");
  for (auto& f : *layer) {
    const OGRPoint* point = f->GetGeometryRef()->toPoint();
    const auto& en = stored.at(f->GetFieldAsInteger64("frame_id"));
    EXPECT_NEAR(point->getX(), en.first, 1e-3);
    EXPECT_NEAR(point->getY(), en.second, 1e-3);
    EXPECT_NEAR(f->GetFieldAsDouble("sigma_east_m"), 0.2, 1e-9);
    EXPECT_NEAR(f->GetFieldAsDouble("sigma_north_m"), 0.3, 1e-9);
  }
  layer->SetAttributeFilter("source = 'truth'");
  for (auto& f : *layer) EXPECT_TRUE(f->IsFieldNull(f->GetFieldIndex("sigma_east_m"))) << "truth has no covariance";
  layer->SetAttributeFilter(nullptr);

  EXPECT_EQ(ds->GetLayerByName("trajectory")->GetFeatureCount(), 4) << "vo, localized, prior and truth";
  for (auto& f : *ds->GetLayerByName("trajectory")) {
    EXPECT_EQ(f->GetGeometryRef()->toLineString()->getNumPoints(), expected.at(f->GetFieldAsString("source")));
    EXPECT_GT(f->GetFieldAsDouble("length_m"), 0.5);
  }

  const std::int64_t landmarks = Count(*store_, "SELECT COUNT(*) FROM landmarks");
  const std::int64_t ties = Count(*store_, "SELECT COUNT(*) FROM localization_ties WHERE run_id = " + std::to_string(run_id_));
  EXPECT_GT(landmarks, 0);
  EXPECT_GT(ties, 0);
  EXPECT_EQ(ds->GetLayerByName("landmarks")->GetFeatureCount(), landmarks);
  int tied = 0;
  for (auto& f : *ds->GetLayerByName("landmarks")) {
    tied += !f->IsFieldNull(f->GetFieldIndex("orbital_roi_id"));
    EXPECT_STREQ(f->GetFieldAsString("position_source"), "localized");
    EXPECT_NEAR(f->GetFieldAsDouble("sigma_m"), 0.2, 1e-9) << "semi-major of diag(0.01, 0.04)";
  }
  EXPECT_EQ(tied, ties);
  EXPECT_EQ(ds->GetLayerByName("ties")->GetFeatureCount(), ties);
  for (auto& f : *ds->GetLayerByName("ties")) {
    // The line runs from the landmark to its ROI: its vector is the residual.
    const OGRLineString* line = f->GetGeometryRef()->toLineString();
    ASSERT_EQ(line->getNumPoints(), 2);
    EXPECT_NEAR(line->getX(0) - line->getX(1), f->GetFieldAsDouble("residual_e_m"), 1e-3);
    EXPECT_NEAR(line->getY(0) - line->getY(1), f->GetFieldAsDouble("residual_n_m"), 1e-3);
  }

  // orbital_rois: every stored ROI of the tile, its outline around its centroid.
  const auto rois = store::ListOrbitalRois(*store_, store::TileId{tile_});
  EXPECT_GT(rois.size(), 0u);
  EXPECT_EQ(ds->GetLayerByName("orbital_rois")->GetFeatureCount(), static_cast<GIntBig>(rois.size()));
  std::map<std::int64_t, const store::OrbitalRoiRecord*> by_id;
  for (const auto& r : rois) by_id[r.roi_id] = &r;
  const double pixel_m = store_->GetTile(store::TileId{tile_}).pixel_scale_m;
  for (auto& f : *ds->GetLayerByName("orbital_rois")) {
    const store::OrbitalRoiRecord& r = *by_id.at(f->GetFieldAsInteger64("roi_id"));
    OGREnvelope box;
    f->GetGeometryRef()->getEnvelope(&box);
    EXPECT_GE(r.centroid_e_m, box.MinX - pixel_m);
    EXPECT_LE(r.centroid_e_m, box.MaxX + pixel_m);
    EXPECT_GE(r.centroid_n_m, box.MinY - pixel_m);
    EXPECT_LE(r.centroid_n_m, box.MaxY + pixel_m);
    EXPECT_EQ(f->GetFieldAsString("class"), r.roi_class);
  }

  // obstacles: the obstacle map's 8-connected groups, their cells adding up to the map's.
  const store::TraverseRecord traverse = store_->ResolveTraverse("");
  const cv::Mat mask = LoadFinalGrid(*store_, traverse, store_->ResolveRig(traverse, "locam")).ObstacleMask();
  cv::Mat labels;
  const int groups = cv::connectedComponents(mask, labels, 8) - 1;
  EXPECT_EQ(ds->GetLayerByName("obstacles")->GetFeatureCount(), groups);
  int cells = 0;
  for (auto& f : *ds->GetLayerByName("obstacles")) cells += f->GetFieldAsInteger("cells");
  EXPECT_EQ(cells, cv::countNonZero(mask));

  // The rasters beside it are GeoTIFFs GDAL reads.
  for (const std::string& tif : {e.costmap_path, e.elevation_path}) {
    const DatasetPtr raster(static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly)));
    ASSERT_TRUE(raster) << tif;
    EXPECT_STREQ(raster->GetDriver()->GetDescription(), "GTiff");
    EXPECT_GT(raster->GetRasterXSize(), 0);
  }
}

TEST_F(GisExportTest, GeoPackageWithoutATileIsInTheSitesCrsWithEmptyTileLayers) {
  // A store with the traverse only: no VO, no tile, no localization.
  const fs::path path = *dir_ / "site.sqlite";
  {
    store::Store bare(path.string());
    IngestOptions ingest;
    ingest.show_progress = false;
    IngestTraverse(bare, *scene_ / "traverse", ingest);
  }
  store::Store bare(path.string(), store::OpenMode::kReadOnly);
  GpkgExportOptions o;
  o.out_path = (*dir_ / "site.gpkg").string();
  const GpkgExport e = ExportGeoPackage(bare, o);
  EXPECT_FALSE(e.tile_id);
  EXPECT_TRUE(e.costmap_path.empty());
  EXPECT_TRUE(e.elevation_path.empty());
  EXPECT_FALSE(fs::exists(*dir_ / "site_costmap.tif"));
  const DatasetPtr ds = OpenVector(o.out_path);
  ASSERT_TRUE(ds);
  ASSERT_EQ(ds->GetLayerCount(), 6) << "empty layers are created too";
  const store::SiteRecord site = bare.GetSite(bare.ResolveTraverse("").site_id);
  EXPECT_EQ(std::string(ds->GetLayer(0)->GetSpatialRef()->GetName()),
            CrsConverter(SiteCrsWkt(site.body, site.origin_lat_deg, site.origin_lon_deg)).Name());
  const std::int64_t frames = Count(bare, "SELECT COUNT(*) FROM frames f JOIN camera_rigs r USING (rig_id) WHERE r.name = 'locam'");
  EXPECT_EQ(ds->GetLayerByName("poses")->GetFeatureCount(), 2 * frames) << "prior and truth of every locam frame";
  EXPECT_EQ(ds->GetLayerByName("trajectory")->GetFeatureCount(), 2);
  for (const char* empty : {"landmarks", "orbital_rois", "ties", "obstacles"}) {
    EXPECT_EQ(ds->GetLayerByName(empty)->GetFeatureCount(), 0) << empty;
  }
}

TEST_F(GisExportTest, BadOutputsTraversesAndTilesAreInputErrorsAndWriteNothing) {
  const fs::path out_dir = *dir_ / "bad";
  fs::create_directories(out_dir);
  auto expect_error = [&](const std::function<void()>& run, const std::string& names) {
    try {
      run();
      ADD_FAILURE() << "no error; expected one naming " << names;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  GpkgExportOptions g;
  g.out_path = (out_dir / "missing" / "x.gpkg").string();
  expect_error([&] { ExportGeoPackage(*store_, g); }, "missing does not exist");
  g.out_path = (out_dir / "x.sqlite").string();
  expect_error([&] { ExportGeoPackage(*store_, g); }, "must end in .gpkg");
  g.out_path = (out_dir / "x.gpkg").string();
  g.traverse = "nowhere";
  expect_error([&] { ExportGeoPackage(*store_, g); }, "nowhere");
  g.traverse.clear();
  g.tile_id = 99;
  expect_error([&] { ExportGeoPackage(*store_, g); }, "no orbital tile with id 99");
  g.tile_id = store_->GetTile(store::TileId{tile_}).dem_tile_id->value;
  expect_error([&] { ExportGeoPackage(*store_, g); }, "not an orthoimage");
  KmlExportOptions k;
  k.out_path = (out_dir / "x.kmz").string();
  expect_error([&] { ExportKml(*store_, k); }, "must end in .kml");
  k.out_path = (out_dir / "missing" / "x.kml").string();
  expect_error([&] { ExportKml(*store_, k); }, "does not exist");
  k.out_path = (out_dir / "x.kml").string();
  k.traverse = "nowhere";
  expect_error([&] { ExportKml(*store_, k); }, "nowhere");
  MmgisExportOptions m;
  m.out_dir = (out_dir / "missing" / "deeper").string();
  expect_error([&] { ExportMmgis(*store_, m); }, "missing does not exist");
  m.out_dir = (out_dir / "x.gpkg.txt").string();
  WriteFileAtomic(m.out_dir, "a file");
  expect_error([&] { ExportMmgis(*store_, m); }, "is not a directory");
  m.out_dir = (out_dir / "mmgis").string();
  m.traverse = "nowhere";
  expect_error([&] { ExportMmgis(*store_, m); }, "nowhere");
  fs::create_directories(out_dir / "d.gpkg");
  g.tile_id.reset();
  g.out_path = (out_dir / "d.gpkg").string();
  expect_error([&] { ExportGeoPackage(*store_, g); }, "d.gpkg: is a directory");
  fs::remove(out_dir / "d.gpkg");
  EXPECT_EQ(Listing(out_dir), std::vector<std::string>{"x.gpkg.txt"}) << "nothing else written";

  // A traverse without a single pose (no frames): MMGIS has no waypoints to show.
  store::Store empty(":memory:");
  store::SiteRecord site = store_->GetSite(store_->ResolveTraverse("").site_id);
  store::TraverseRecord traverse;
  traverse.name = "no-frames";
  traverse.site_id = empty.InsertSite(site);
  traverse.rover_id = empty.InsertRover("rover");
  traverse.source_dir = "/nonexistent";
  traverse.manifest_sha256 = "00";
  empty.InsertTraverse(traverse);
  m.traverse.clear();
  expect_error([&] { ExportMmgis(empty, m); }, "traverse 'no-frames' has no poses");
  EXPECT_FALSE(fs::exists(m.out_dir));
}

TEST(ReadMmgisLayer, RejectsWhatIsNotAPointOrLineFeatureCollection) {
  const fs::path dir = rovernav::testing::MakeScratchDir("mmgis-reader");
  auto expect_error = [&](const std::string& text, const std::string& names) {
    const fs::path file = dir / "layer.json";
    WriteFileAtomic(file, text);
    try {
      ReadMmgisLayer(file.string());
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ": " + names), std::string::npos) << e.what();
    }
  };
  const std::string head = R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": )";
  expect_error("{not json", "not JSON");
  expect_error(R"({"type": "Feature"})", "not a GeoJSON FeatureCollection");
  expect_error(R"({"type": "FeatureCollection", "features": [{"type": "Feature"}]})", "a feature is not a GeoJSON Feature");
  expect_error(head + R"({"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]}}]})", "geometry type 'Polygon'");
  expect_error(head + R"({"type": "Point", "coordinates": [137.4]}}]})", "a coordinate is not [lon, lat]");
  expect_error(head + R"({"type": "Point", "coordinates": ["137.4", -4.6]}}]})", "a longitude is not a finite number");
  expect_error(head + R"({"type": "Point", "coordinates": [137.4, -94.6]}}]})", "a coordinate is outside [-180, 360] x [-90, 90]");
  expect_error(head + R"({"type": "LineString", "coordinates": [[137.4, -4.6]]}}]})", "a LineString has fewer than 2 positions");
  WriteFileAtomic(dir / "layer.json", head + R"({"type": "Point", "coordinates": [137.4, -4.6, -4400]}}]})");
  const auto ok = ReadMmgisLayer((dir / "layer.json").string());
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].coordinates[0], Eigen::Vector3d(137.4, -4.6, -4400));
  fs::remove_all(dir);
}

TEST_F(GisExportTest, MmgisLayersAreTheLocalizedWaypointsOnTheMarsSphere) {
  MmgisExportOptions o;
  o.out_dir = (*dir_ / "mmgis").string();
  const MmgisExport e = ExportMmgis(*store_, o);
  EXPECT_EQ(e.source, "localized");
  const std::vector<MmgisFeature> waypoints = ReadMmgisLayer(e.waypoints_path);
  const auto stored = store::ListLocalizedPoses(*store_, run_id_);
  ASSERT_EQ(waypoints.size(), stored.size());
  EXPECT_EQ(e.waypoints, static_cast<int>(stored.size()));
  // The site is on the Mars sphere: longitude/latitude are the store's; easting/northing are the
  // mission's equidistant cylindrical projection of them (round trip within 1 cm).
  const CrsConverter mission(MarsEquirectangularWkt(0, 0));
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const MmgisFeature& w = waypoints[i];
    ASSERT_EQ(w.geometry_type, "Point");
    EXPECT_NEAR(w.coordinates[0].x(), stored[i].geo.lon_deg, 1e-9);
    EXPECT_NEAR(w.coordinates[0].y(), stored[i].geo.lat_deg, 1e-9);
    EXPECT_NEAR(w.coordinates[0].z(), stored[i].geo.height_m, 1e-6);
    EXPECT_EQ(w.numbers.at("frame_id"), static_cast<double>(stored[i].frame_id.value));
    EXPECT_EQ(w.strings.at("source"), "localized");
    const Geodetic back = mission.GeodeticFromProjected(w.numbers.at("easting_m"), w.numbers.at("northing_m"));
    const double m_per_deg = kMarsRadiusM * M_PI / 180.0;
    EXPECT_NEAR((back.lon_deg - w.numbers.at("lon_dd")) * m_per_deg * std::cos(back.lat_deg * M_PI / 180), 0, 0.01);
    EXPECT_NEAR((back.lat_deg - w.numbers.at("lat_dd")) * m_per_deg, 0, 0.01);
    EXPECT_GE(w.numbers.at("yaw_deg"), 0);
    EXPECT_LT(w.numbers.at("yaw_deg"), 360);
  }
  // Lines: one per sol, chained; their lengths add up to the localized track's.
  const std::vector<MmgisFeature> lines = ReadMmgisLayer(e.line_path);
  EXPECT_EQ(static_cast<int>(lines.size()), e.lines);
  const std::int64_t sols = Count(*store_,
                                  "SELECT COUNT(DISTINCT f.sol) FROM localized_poses p JOIN frames f USING (frame_id) WHERE run_id = " +
                                      std::to_string(run_id_));
  EXPECT_EQ(static_cast<std::int64_t>(lines.size()), sols);
  double length_m = 0, expected_m = 0;
  for (const MmgisFeature& l : lines) length_m += l.numbers.at("Length_m");
  for (std::size_t i = 1; i < stored.size(); ++i) {
    expected_m += (stored[i].T_map_body.translation() - stored[i - 1].T_map_body.translation()).head<2>().norm();
  }
  EXPECT_NEAR(length_m, expected_m, 1e-6);
  // The layer entry points at the files written, relative to the mission folder.
  const nlohmann::json entry = nlohmann::json::parse(ReadFileText(e.layer_entry_path));
  ASSERT_EQ(entry["sublayers"].size(), 2u);
  for (const auto& layer : entry["sublayers"]) {
    EXPECT_EQ(layer["type"], "vector");
    EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / layer["url"].get<std::string>())) << layer["url"];
  }
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / entry["sublayers"][0]["legend"].get<std::string>()));
}

// MMGIS's test mission (Gale crater): the reader takes its layers, and its waypoint's and ChemCam
// targets' easting/northing are rovernav's CRS code's projection of their longitude/latitude in the
// mission DEM's CRS, and in the CRS the export writes, within 1 cm.
TEST(MmgisTestMission, ReaderAndCrsAgreeWithMmgisWithinACentimetre) {
  const fs::path mission = fs::path(ROVERNAV_SHARED_DATA) / "mars-traverse" / "mmgis-gale-test";
  if (!fs::exists(mission / "Layers" / "Waypoints" / "waypoints.json")) {
    GTEST_SKIP() << mission << " is absent (../shared/data): MMGIS test mission not checked";
  }
  const std::vector<MmgisFeature> lines = ReadMmgisLayer((mission / "Layers" / "Line" / "line.json").string());
  ASSERT_FALSE(lines.empty());
  for (const MmgisFeature& l : lines) {
    EXPECT_EQ(l.geometry_type, "LineString");
    EXPECT_GT(l.numbers.at("Length_m"), 0);
  }
  GDALAllRegister();
  const DatasetPtr dem(static_cast<GDALDataset*>(GDALOpen((mission / "Data" / "missionDEM.tif").c_str(), GA_ReadOnly)));
  ASSERT_TRUE(dem);
  const CrsConverter dem_crs(dem->GetProjectionRef());
  EXPECT_DOUBLE_EQ(dem_crs.GeographicEllipsoid().a_m, kMarsRadiusM);
  const CrsConverter export_crs(MarsEquirectangularWkt(0, 0));
  int checked = 0;
  for (const char* layer : {"Waypoints/waypoints.json", "ChemCam/chemcam.json"}) {
    for (const MmgisFeature& w : ReadMmgisLayer((mission / "Layers" / layer).string())) {
      ASSERT_EQ(w.geometry_type, "Point");
      const Eigen::Vector3d& lon_lat = w.coordinates[0];
      for (const CrsConverter* crs : {&dem_crs, &export_crs}) {
        const Eigen::Vector2d en = crs->ProjectedFromGeodetic(lon_lat.y(), lon_lat.x());
        EXPECT_NEAR(en.x(), w.numbers.at("easting_m"), 0.01) << layer;
        EXPECT_NEAR(en.y(), w.numbers.at("northing_m"), 0.01) << layer;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 4) << "one waypoint, three ChemCam targets";
}

TEST_F(GisExportTest, KmlHasTheTrajectoriesAndLandmarksForGoogleEarthsMarsMode) {
  KmlExportOptions o;
  o.out_path = (*dir_ / "tiny.kml").string();
  const KmlExport e = ExportKml(*store_, o);
  EXPECT_NE(ReadFileText(o.out_path).find("hint=\"target=mars\""), std::string::npos);
  const DatasetPtr ds = OpenVector(o.out_path);
  ASSERT_TRUE(ds) << "OGR parses it";
  OGRLayer* trajectories = ds->GetLayerByName("trajectories");
  OGRLayer* landmarks = ds->GetLayerByName("landmarks");
  ASSERT_NE(trajectories, nullptr);
  ASSERT_NE(landmarks, nullptr);
  EXPECT_EQ(trajectories->GetFeatureCount(), 4);
  EXPECT_EQ(e.trajectories, 4);
  const std::int64_t n_landmarks = Count(*store_, "SELECT COUNT(*) FROM landmarks");
  EXPECT_EQ(landmarks->GetFeatureCount(), n_landmarks);
  EXPECT_EQ(e.landmarks, n_landmarks);
  std::map<std::int64_t, store::LandmarkPositionRecord> stored;
  for (const auto& p : store::ListLandmarkPositions(*store_, run_id_)) stored[p.landmark_id] = p;
  for (auto& f : *landmarks) {
    const std::string name = f->GetFieldAsString("name");
    const std::int64_t id = std::stoll(name.substr(name.rfind(' ') + 1));
    const OGRPoint* p = f->GetGeometryRef()->toPoint();
    EXPECT_NEAR(p->getX(), stored.at(id).geo.lon_deg, 1e-7) << name;
    EXPECT_NEAR(p->getY(), stored.at(id).geo.lat_deg, 1e-7) << name;
  }
}

TEST(OnReferenceSphere, IsPlanetocentricOnTheEllipsoidAndTheIdentityOnTheSphere) {
  const Ellipsoid iau = Ellipsoid::MarsIau2000();
  const Geodetic g{45.0, 137.4, 0.0};
  const Geodetic s = OnReferenceSphere(g, iau);
  const double e2 = iau.flattening * (2 - iau.flattening);
  // On the surface, tan(planetocentric) = (1 - e^2) tan(planetodetic).
  EXPECT_NEAR(std::tan(s.lat_deg * M_PI / 180), (1 - e2) * std::tan(M_PI / 4), 1e-12);
  EXPECT_DOUBLE_EQ(s.lon_deg, 137.4);
  EXPECT_LT(s.height_m, 0) << "the ellipsoid lies inside the sphere of its equatorial radius at 45 deg";
  const Geodetic equator = OnReferenceSphere({0, 10, 5}, iau);
  EXPECT_NEAR(equator.lat_deg, 0, 1e-12);
  EXPECT_NEAR(equator.height_m, 5, 1e-6);
  const Geodetic same = OnReferenceSphere(g, Ellipsoid::MarsSphere());
  EXPECT_EQ(same.lat_deg, g.lat_deg);
  EXPECT_EQ(same.height_m, g.height_m);
}

}  // namespace
}  // namespace rovernav::pipeline
