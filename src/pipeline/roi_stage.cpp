#include "pipeline/roi_stage.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/robust_stats.h"
#include "eval/sim_truth.h"
#include "geometry/crs.h"
#include "geometry/geo_transform.h"
#include "io/orbital_image.h"
#include "io/raster.h"
#include "pipeline/provenance.h"
#include "pipeline/roi_model.h"
#include "pipeline/stage_config.h"
#include "plot/figure.h"
#include "store/localize_table.h"
#include "store/roi_table.h"

namespace rovernav::pipeline {

namespace {

// The rock vote share a model records when its training is given none: 0.6, chosen on the atacama
// and rocky tuning tiles (docs/experiments.md, "One matching rule for recall and precision").
constexpr double kTrainedRockVoteShare = 0.6;

}  // namespace
namespace fs = std::filesystem;

void WriteRoiOverlay(const cv::Mat& image8, const std::vector<std::vector<cv::Point>>& outlines,
                     const std::vector<cv::Rect>& boxes, const std::vector<int>& classes, const std::string& png_path,
                     const std::string& title, double metres_per_px) {
  cv::Mat rgb;
  cv::cvtColor(image8, rgb, image8.channels() == 1 ? cv::COLOR_GRAY2RGB : cv::COLOR_BGR2RGB);
  // An orbital tile (its pixel scale known) is drawn in metres from its north-west corner, so that a
  // reader sizes a rock from the axes; a rover image keeps pixel axes.
  const bool metric = metres_per_px > 0;
  const double unit_per_px = metric ? metres_per_px : 1.0;
  const double width = rgb.cols * unit_per_px, height = rgb.rows * unit_per_px;
  plot::Raster raster{.width = rgb.cols, .height = rgb.rows, .x_min = 0, .x_max = width, .y_min = 0, .y_max = height};
  raster.rgb.assign(rgb.datastart, rgb.dataend);
  raster.smooth = false;  // a 64 px tile enlarged shows its pixels, not a blur
  // At least 900 px across whatever the image's size, the legend and labels outside it.
  const double aspect = static_cast<double>(rgb.rows) / std::max(1, rgb.cols);
  plot::Figure figure(1000, static_cast<int>(std::clamp(900 * aspect + 190, 420.0, 1400.0)));
  plot::Axes& ax = figure.AddAxes();
  ax.SetTitle(title).SetImageAxes();
  if (metric) {
    ax.SetXLabel("east of the tile's west edge (m)").SetYLabel("south of the tile's north edge (m)").SetScaleBar(1.0);
  } else {
    ax.SetXLabel("column (px)").SetYLabel("row (px)");
  }
  ax.Image(raster).SetXLimits(0, width).SetYLimits(0, height);
  const struct {
    int roi_class;
    plot::Colour colour;
    const char* label;
  } kinds[] = {{roi::kGroundClass, plot::kSkyBlue, "ground"}, {1, plot::kVermillion, "rock"}, {2, plot::kGreen, "outcrop"}};
  int counts[3] = {0, 0, 0};
  for (int c : classes) ++counts[std::clamp(c, 0, 2)];
  for (const auto& kind : kinds) {
    std::vector<double> x, y;
    for (std::size_t i = 0; i < classes.size(); ++i) {
      if (std::clamp(classes[i], 0, 2) != kind.roi_class) continue;
      std::vector<cv::Point2d> ring;  // pixel units
      if (i < outlines.size() && !outlines[i].empty()) {
        for (const cv::Point& p : outlines[i]) ring.emplace_back(p.x + 0.5, p.y + 0.5);
      } else if (i < boxes.size()) {
        const cv::Rect& b = boxes[i];
        ring = {{double(b.x), double(b.y)}, {double(b.x + b.width), double(b.y)}, {double(b.x + b.width), double(b.y + b.height)},
                {double(b.x), double(b.y + b.height)}};
      }
      if (ring.empty()) continue;
      ring.push_back(ring.front());
      for (const auto& p : ring) {
        x.push_back(p.x * unit_per_px);
        y.push_back(p.y * unit_per_px);
      }
      x.push_back(NAN);
      y.push_back(NAN);
    }
    const std::string label = std::string(kind.label) + " (" + std::to_string(counts[kind.roi_class]) + ")";
    ax.Line(x, y, {.colour = kind.colour, .width_px = 2, .halo = true}, label);
  }
  if (metric) {
    char note[96];
    std::snprintf(note, sizeof note, "%.3g m per pixel, %d x %d px", metres_per_px, rgb.cols, rgb.rows);
    ax.SetNote(note);
  }
  figure.Save(png_path);
}

namespace {

std::string ShortNumber(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// The feature image of a tile with its blobs; the sun azimuth (clockwise from north, NaN when
// unknown) orients the kBlob shading descriptors, which are zero without it.
roi::FeatureImage OrbitalFeatureImage(const cv::Mat& image, const roi::BlobDetection& detection, double sun_azimuth_deg) {
  roi::FeatureImage fi = roi::MakeFeatureImage(image, detection.entropy, detection.labels);
  if (std::isfinite(sun_azimuth_deg)) fi.shading_dir = roi::SunDirectionPx(sun_azimuth_deg);
  return fi;
}

double AzimuthDeg(const cv::Point2d& dir_px) {
  if (dir_px.x == 0 && dir_px.y == 0) return std::nan("");
  const double a = std::atan2(dir_px.x, -dir_px.y) * 180.0 / CV_PI;
  return a < 0 ? a + 360.0 : a;
}

// {"ground": n[0], "rock": n[1], "outcrop": n[2]} (the class order of roi::kGroundClass ...).
template <typename Counts>
nlohmann::json PerClassJson(const Counts& n) {
  return {{"ground", n[0]}, {"rock", n[1]}, {"outcrop", n[2]}};
}

// The labelled blobs of one simulator folder (its orthoimage, labels and truth), as training samples.
struct SimulatorSamples {
  std::vector<roi::TrainingSample> samples;
  int detected[3] = {0, 0, 0};  // ground, rock, outcrop blobs
  int skipped_small_rocks = 0;
  std::string preset, image, labels;
  int seed = 0;
  double sun_azimuth_deg = std::nan(""), sun_elevation_deg = std::nan("");
  bool dem_relief = false;
  roi::ShadowShift shadow;
};

SimulatorSamples SamplesFromSimulator(const fs::path& dir, const OrbitalRoiRunOptions& options) {
  const fs::path ortho = dir / "orbital" / "ortho.tif", labels_path = dir / "truth" / "ortho_labels.tif";
  const fs::path truth_json = dir / "truth" / "truth.json";
  for (const fs::path& p : {ortho, labels_path, truth_json})
    if (!fs::exists(p)) throw InputError(p.string() + ": missing (--train-from needs a rovernav simulate output folder)");
  nlohmann::json truth;
  try {
    truth = nlohmann::json::parse(ReadFileText(truth_json));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(truth_json.string() + ": not valid JSON (" + e.what() + ")");
  }
  SimulatorSamples out;
  out.preset = truth.value("preset", "");
  out.seed = truth.value("seed", 0);
  out.image = ortho.string();
  out.labels = labels_path.string();
  const io::RasterInfo info = io::ReadRasterInfo(ortho.string());
  const cv::Mat image = io::OrbitalImage8(io::ReadRasterPixels(ortho.string(), info.band_count >= 3));
  const cv::Mat labels = io::ReadRasterPixels(labels_path.string());
  if (labels.size() != image.size() || labels.type() != CV_8U)
    throw InputError(labels_path.string() + ": not an 8-bit label raster of the orthoimage's size");
  roi::BlobDetectorOptions detector = options.detector;
  detector.pixel_scale_m = info.pixel_scale_m;
  const roi::BlobDetection detection = roi::DetectBlobs(image, detector);
  // The training tile's sun: given, else the simulator's (its image metadata).
  out.sun_azimuth_deg = options.sun_azimuth_deg;
  if (!std::isfinite(out.sun_azimuth_deg) && truth.contains("sun") && truth["sun"].contains("azimuth_deg"))
    out.sun_azimuth_deg = truth["sun"]["azimuth_deg"].get<double>();
  roi::FeatureImage feature_image = OrbitalFeatureImage(image, detection, out.sun_azimuth_deg);
  const fs::path dem_path = dir / "orbital" / "dem.tif";
  if (options.use_dem && fs::exists(dem_path)) {
    const io::RasterInfo dem_info = io::ReadRasterInfo(dem_path.string());
    cv::Mat dem;
    io::ReadRasterPixels(dem_path.string()).convertTo(dem, CV_32F);
    feature_image.relief_m = roi::DemReliefOnImage(dem, dem_info.geotransform, info.geotransform, image.size());
  }
  out.dem_relief = !feature_image.relief_m.empty();
  // The detector's shadow displacement of rock centroids on this sunlit tile, for localization.
  if (std::isfinite(out.sun_azimuth_deg))
    out.shadow = roi::MeasureShadowShift(labels, detection, roi::SunDirectionPx(out.sun_azimuth_deg));
  if (truth.contains("sun") && truth["sun"].contains("elevation_deg") && truth["sun"]["elevation_deg"].is_number())
    out.sun_elevation_deg = truth["sun"]["elevation_deg"].get<double>();
  // Optionally, ground blobs over a rock between a pixel and the size limit are left out of
  // training, as `eval roi` leaves them out (a don't-care): neither a rock to find nor ground to reject.
  cv::Mat small_rock_centres;
  if (options.train_skip_small_rocks_below_m > 0)
    small_rock_centres = eval::RockCentres(eval::ReadTruthRocks(dir / "truth" / "rocks.csv"), info.pixel_scale_m,
                                     options.train_skip_small_rocks_below_m, eval::GeodeticToPixel(info.crs_wkt, info.geotransform),
                                     image.size());
  for (const roi::Blob& blob : detection.blobs) {
    roi::TrainingSample s;
    s.label = roi::TruthClassOfBlob(labels, detection.labels, blob);
    if (s.label == 0 && !small_rock_centres.empty() && eval::BoxHoldsMarkedPixel(small_rock_centres, blob.box)) {
      ++out.skipped_small_rocks;
      continue;
    }
    s.features = roi::ExtractFeatures(feature_image, blob.box, options.features, blob.label);
    ++out.detected[s.label];
    out.samples.push_back(std::move(s));
  }
  return out;
}

// Trains on the --train-from folder and every --train-also-from folder pooled; the sun and the
// shadow shift recorded with the model are the first folder's.
TrainedModel TrainOrbitalFromSimulator(const OrbitalRoiRunOptions& options) {
  const fs::path dir = options.model.train_from;
  SimulatorSamples first = SamplesFromSimulator(dir, options);
  std::vector<roi::TrainingSample> samples = std::move(first.samples);
  nlohmann::json also = nlohmann::json::array();
  for (const std::string& extra : options.train_also_from) {
    SimulatorSamples more = SamplesFromSimulator(extra, options);
    also.push_back({{"dir", fs::absolute(extra).lexically_normal().string()},
                    {"preset", more.preset},
                    {"seed", more.seed},
                    {"detected_per_class", PerClassJson(more.detected)},
                    {"skipped_small_rock_blobs", more.skipped_small_rocks}});
    for (roi::TrainingSample& s : more.samples) samples.push_back(std::move(s));
  }
  TrainedModel trained;
  trained.result = roi::TrainKnn(samples, options.train);
  nlohmann::json selection = nlohmann::json::array();
  for (const roi::SelectionRow& row : trained.result.table)
    selection.push_back({{"feature_set", roi::FeatureSetName(row.feature_set)}, {"k", row.k}, {"distance_weighted", row.distance_weighted}, {"dims", row.dims},
                         {"loo_accuracy", row.loo_accuracy}});
  const roi::ShadowShift& shadow = first.shadow;
  trained.provenance_json =
      nlohmann::json{{"source", "simulator"},
                     {"dir", fs::absolute(dir).lexically_normal().string()},
                     {"preset", first.preset},
                     {"seed", first.seed},
                     {"image", first.image},
                     {"labels", first.labels},
                     {"also_from", also},
                     {"label_rule", "rock if >= 30 % of the blob's pixels are rock, else outcrop if >= 50 %, else ground"},
                     {"detected_per_class", PerClassJson(first.detected)},
                     {"samples_per_class", PerClassJson(trained.result.samples_per_class)},
                     {"skipped_small_rock_blobs", first.skipped_small_rocks},
                     {"skip_small_rocks_below_m", options.train_skip_small_rocks_below_m},
                     {"dem_relief", first.dem_relief},
                     {"sun_azimuth_deg", std::isfinite(first.sun_azimuth_deg) ? nlohmann::json(first.sun_azimuth_deg)
                                                                              : nlohmann::json(nullptr)},
                     {"sun_elevation_deg", std::isfinite(first.sun_elevation_deg) ? nlohmann::json(first.sun_elevation_deg)
                                                                                  : nlohmann::json(nullptr)},
                     {"shadow_shift", shadow.rocks > 0 ? nlohmann::json{{"along_per_diameter", shadow.along_per_diameter},
                                                                       {"across_per_diameter", shadow.across_per_diameter},
                                                                       {"rocks", shadow.rocks}}
                                                       : nlohmann::json(nullptr)},
                     {"max_per_class", options.train.max_per_class},
                     {"split_blobs_m", options.detector.split_blob_side_m},
                     {"split_core_sigma_px", options.detector.split_core_max_sigma_px},
                     {"hessian_n_sigma", options.detector.hessian_n_sigma},
                     {"min_blob_side_m", options.detector.min_blob_side_m},
                     {"rock_vote_share", std::isnan(options.min_rock_vote_share) ? kTrainedRockVoteShare : options.min_rock_vote_share},
                     {"selection", selection}}
          .dump();
  return trained;
}


}  // namespace

OrbitalRoiRunSummary RunOrbitalRoi(store::Store& store, const OrbitalRoiRunOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string p = options.detector.Validate(); !p.empty()) throw InputError("roi detector options: " + p);
  if (const std::string p = options.features.Validate(); !p.empty()) throw InputError("roi feature options: " + p);
  if (!(options.train_skip_small_rocks_below_m >= 0) || !std::isfinite(options.train_skip_small_rocks_below_m))
    throw InputError("train_skip_small_rocks_below_m must be a diameter >= 0 (metres)");
  if (!std::isnan(options.min_rock_vote_share) && !(options.min_rock_vote_share >= 0 && options.min_rock_vote_share <= 1))
    throw InputError("min_rock_vote_share must be a share in [0, 1] (0: the majority vote)");
  if (!options.train_also_from.empty() && options.model.train_from.empty())
    throw InputError("train_also_from adds folders to the training set of --train-from: give --train-from too");
  store::TileRecord tile;
  try {
    tile = store.GetTile(store::TileId{options.tile_id});
  } catch (const NotFoundError&) {
    throw InputError(store.db().path() + ": no orbital tile " + std::to_string(options.tile_id) + " (see rovernav info)");
  }
  if (tile.kind != "image") throw InputError(store.db().path() + ": tile " + std::to_string(options.tile_id) + " is a " + tile.kind + ", not an image");
  if (!(tile.pixel_scale_m > 0) || tile.geotransform.size() != 6) throw InputError(tile.path + ": tile has no pixel scale");

  // The tile's ROIs come from one configuration: keeping them under another is refused.
  const nlohmann::json config = {{"orbital", config::ToJson(options)}};
  const StageTarget target{"roi_orbital", "roi of tile " + std::to_string(tile.id.value), std::nullopt, std::nullopt,
                           tile.id.value};
  if (!options.restart) RefuseOtherConfiguration(store, target, config, !store::ListOrbitalRois(store, tile.id).empty());

  OrbitalRoiRunSummary summary;
  const ResolvedModel resolved = ResolveRoiModel(store, "orbital", options.model,
                                                 [&] { return TrainOrbitalFromSimulator(options); });
  summary.model = resolved.summary;
  auto read_tile_image = [&] {
    if (!fs::exists(tile.path)) throw InputError(tile.path + ": the tile's image is missing (moved since ingest-orbital?)");
    return io::OrbitalImage8(io::ReadRasterPixels(tile.path, tile.band_count >= 3));
  };
  const std::vector<store::OrbitalRoiRecord> existing = store::ListOrbitalRois(store, tile.id);
  if (!existing.empty() && !options.restart) {
    summary.already_done = true;
    summary.rois = static_cast<int>(existing.size());
    for (const auto& r : existing) ++summary.per_class[roi::ClassFromName(r.roi_class)];
    if (!options.overlay_png.empty()) {
      // The overlay of the ROIs already stored: the same picture the run that stored them drew.
      std::vector<std::vector<cv::Point>> outlines;
      std::vector<cv::Rect> boxes;
      std::vector<int> classes;
      for (const store::OrbitalRoiRecord& r : existing) {
        std::vector<cv::Point> outline;
        for (std::size_t i = 0; i + 1 < r.polygon_px.size(); i += 2)
          outline.emplace_back(static_cast<int>(r.polygon_px[i]), static_cast<int>(r.polygon_px[i + 1]));
        outlines.push_back(std::move(outline));
        boxes.emplace_back(r.box_x_px, r.box_y_px, r.box_w_px, r.box_h_px);
        classes.push_back(roi::ClassFromName(r.roi_class));
      }
      WriteRoiOverlay(read_tile_image(), outlines, boxes, classes, options.overlay_png,
                      "Orbital ROIs on tile " + std::to_string(tile.id.value), tile.pixel_scale_m);
      summary.overlay_written = true;
    }
    if (resolved.pending) {  // a newly trained or copied model is still stored
      store::Transaction transaction(store.db());
      summary.model.model_id = store::InsertRoiModel(store, *resolved.pending);
      transaction.Commit();
    }
    summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
  }

  const cv::Mat image = read_tile_image();
  roi::BlobDetectorOptions detector = options.detector;
  detector.pixel_scale_m = tile.pixel_scale_m;
  const auto detect_start = std::chrono::steady_clock::now();
  const roi::BlobDetection detection = roi::DetectBlobs(image, detector);
  summary.detect_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - detect_start).count();

  nlohmann::json provenance;
  try {
    provenance = nlohmann::json::parse(resolved.summary.provenance);
  } catch (const nlohmann::json::exception&) {
  }
  if (provenance.is_object() && provenance.contains("original") && provenance["original"].is_object())
    provenance = provenance["original"];  // a model copied from another store
  auto provenance_number = [&](const char* key) {
    return provenance.is_object() && provenance.contains(key) && provenance[key].is_number() ? provenance[key].get<double>()
                                                                                             : std::nan("");
  };
  // A stored model meets blobs from the detector settings it was trained with only if this run
  // uses them too: each setting that differs from the provenance is reported.
  const std::pair<const char*, double> detector_settings[] = {
      {"split_blobs_m", options.detector.split_blob_side_m},
      {"split_core_sigma_px", options.detector.split_core_max_sigma_px},
      {"hessian_n_sigma", options.detector.hessian_n_sigma},
      {"min_blob_side_m", options.detector.min_blob_side_m}};
  for (const auto& [key, value] : detector_settings) {
    const double trained_with = provenance_number(key);
    if (std::isfinite(trained_with) && trained_with != value)
      summary.detector_mismatches.push_back(std::string(key) + " " + ShortNumber(value) + " (the model was trained with " +
                                            ShortNumber(trained_with) + ")");
  }
  // The vote share: given, else the one the model was trained with (a model's operating point).
  summary.rock_vote_share = options.min_rock_vote_share;
  summary.rock_vote_share_source = "given";
  if (std::isnan(summary.rock_vote_share)) {
    const double recorded = provenance_number("rock_vote_share");
    const bool usable = recorded > 0 && recorded <= 1;  // 0: the model was trained with the majority
    summary.rock_vote_share = usable ? recorded : 0.0;
    summary.rock_vote_share_source = usable ? "model" : "majority";
  }
  double sun_azimuth_deg = options.sun_azimuth_deg;
  summary.sun_source = std::isfinite(sun_azimuth_deg) ? "given" : "";
  if (!std::isfinite(sun_azimuth_deg) && tile.sun_azimuth_deg) {
    sun_azimuth_deg = *tile.sun_azimuth_deg;  // the image's metadata, read at ingest-orbital
    summary.sun_source = "tile metadata";
  }
  if (!std::isfinite(sun_azimuth_deg) && std::isfinite(provenance_number("sun_azimuth_deg"))) {
    // Neither given nor in the image's metadata: assume the sun of the model's training tile.
    sun_azimuth_deg = provenance_number("sun_azimuth_deg");
    summary.sun_source = "model's training tile";
  }
  const double sun_elevation_deg = std::isfinite(options.sun_elevation_deg) ? options.sun_elevation_deg
                                   : tile.sun_elevation_deg                 ? *tile.sun_elevation_deg
                                                                            : std::nan("");
  if ((resolved.model.feature_set & roi::kBlob) && !std::isfinite(sun_azimuth_deg)) {
    throw InputError("model '" + resolved.summary.name + "' uses the blob shading features (" +
                     roi::FeatureSetName(resolved.model.feature_set) +
                     "): give the tile's sun azimuth (orbital.sun_azimuth_deg, from the image's metadata)");
  }
  // Shadow correction of rock centroids: the shift measured on the model's training tile, scaled by
  // shadow length (cot of the sun elevation) when this tile's elevation is given.
  if (options.shadow_correction && std::isfinite(sun_azimuth_deg) && provenance.is_object() &&
      provenance.contains("shadow_shift") && provenance["shadow_shift"].is_object()) {
    summary.shadow_shift_per_diameter = provenance["shadow_shift"].value("along_per_diameter", 0.0);
    const double training_elevation_deg = provenance_number("sun_elevation_deg");
    if (std::isfinite(sun_elevation_deg) && std::isfinite(training_elevation_deg)) {
      summary.shadow_shift_per_diameter *= std::tan(training_elevation_deg * CV_PI / 180.0) /
                                           std::tan(sun_elevation_deg * CV_PI / 180.0);
    }
  }
  const CrsConverter crs(tile.crs_wkt);
  cv::Mat dem;
  std::vector<double> dem_gt;
  std::optional<GeoTransform> dem_geo;
  if (tile.dem_tile_id) {
    const store::TileRecord dem_tile = store.GetTile(*tile.dem_tile_id);
    if (!fs::exists(dem_tile.path)) throw InputError(dem_tile.path + ": the tile's DEM is missing");
    io::ReadRasterPixels(dem_tile.path).convertTo(dem, CV_32F);
    dem_gt = dem_tile.geotransform;
    dem_geo = GeoTransform::FromValues(dem_gt);
  }
  roi::FeatureImage feature_image = OrbitalFeatureImage(image, detection, sun_azimuth_deg);
  if (options.use_dem && !dem.empty() && dem_gt.size() == 6) {
    std::array<double, 6> dem_gt6{}, tile_gt6{};
    std::copy(dem_gt.begin(), dem_gt.end(), dem_gt6.begin());
    std::copy(tile.geotransform.begin(), tile.geotransform.end(), tile_gt6.begin());
    feature_image.relief_m = roi::DemReliefOnImage(dem, dem_gt6, tile_gt6, image.size());
  }
  summary.dem_relief = !feature_image.relief_m.empty();
  summary.shading_azimuth_deg = AzimuthDeg(feature_image.shading_dir);
  const GeoTransform geo = GeoTransform::FromValues(tile.geotransform);
  auto projected_of_pixel = [&](const cv::Point2d& px) {
    const Eigen::Vector2d p = geo.ProjectedOfPixel(px.x, px.y);
    return cv::Point2d(p.x(), p.y());
  };
  std::vector<store::OrbitalRoiRecord> records;
  std::vector<std::vector<cv::Point>> outlines;
  std::vector<cv::Rect> boxes;
  std::vector<int> classes;
  for (const roi::Blob& blob : detection.blobs) {
    const roi::Prediction p = resolved.model.Predict(
        roi::ExtractFeatures(feature_image, blob.box, options.features, blob.label), summary.rock_vote_share);
    store::OrbitalRoiRecord r;
    r.tile_id = tile.id;
    r.roi_class = roi::ClassName(p.label);
    r.class_score = p.score;
    r.box_x_px = blob.box.x;
    r.box_y_px = blob.box.y;
    r.box_w_px = blob.box.width;
    r.box_h_px = blob.box.height;
    std::vector<cv::Point> outline;
    for (const cv::Point2d& q : blob.polygon_px) {
      r.polygon_px.push_back(q.x);
      r.polygon_px.push_back(q.y);
      outline.emplace_back(static_cast<int>(q.x), static_cast<int>(q.y));
    }
    r.area_px = blob.area_px;
    r.centroid_col_px = blob.centroid_px.x;
    r.centroid_row_px = blob.centroid_px.y;
    const cv::Point2d centroid_en = projected_of_pixel(blob.centroid_px);
    r.centroid_e_m = centroid_en.x;
    r.centroid_n_m = centroid_en.y;
    const Geodetic g = crs.GeodeticFromProjected(r.centroid_e_m, r.centroid_n_m);
    r.lat_deg = g.lat_deg;
    r.lon_deg = g.lon_deg;
    r.size_m = roi::EquivalentDiameterPx(blob) * tile.pixel_scale_m;
    cv::Point2d ground_en = centroid_en;
    if (p.label == roi::kRockClass && std::isfinite(summary.shadow_shift_per_diameter)) {
      ground_en = projected_of_pixel(
          roi::ShadowCorrectedCentroid(blob, roi::SunDirectionPx(sun_azimuth_deg), summary.shadow_shift_per_diameter));
      const Geodetic ground = crs.GeodeticFromProjected(ground_en.x, ground_en.y);
      r.ground_lat_deg = ground.lat_deg;
      r.ground_lon_deg = ground.lon_deg;
      r.shadow_shift_m = cv::norm(ground_en - centroid_en);
    }
    if (dem_geo && !dem.empty()) r.elevation_m = io::SampleDem(dem, *dem_geo, ground_en.x, ground_en.y);
    ++summary.per_class[p.label];
    records.push_back(std::move(r));
    outlines.push_back(std::move(outline));
    boxes.push_back(blob.box);
    classes.push_back(p.label);
  }
  if (!options.overlay_png.empty()) {
    WriteRoiOverlay(image, outlines, boxes, classes, options.overlay_png,
                    "Orbital ROIs on tile " + std::to_string(tile.id.value), tile.pixel_scale_m);
    summary.overlay_written = true;
  }

  store::Transaction transaction(store.db());
  std::optional<std::int64_t> model_id = resolved.summary.model_id;
  if (resolved.pending) model_id = summary.model.model_id = store::InsertRoiModel(store, *resolved.pending);
  summary.localization_runs_dropped = store::DeleteLocalizationRunsOfTile(store, tile.id);
  store::DeleteOrbitalRois(store, tile.id);
  RecordStageRun(store, target, config, options.restart);
  for (store::OrbitalRoiRecord& r : records) {
    r.model_id = model_id;
    store::InsertOrbitalRoi(store, r);
  }
  transaction.Commit();
  summary.rois = static_cast<int>(records.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace rovernav::pipeline
