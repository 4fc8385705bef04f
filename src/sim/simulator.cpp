#include "sim/simulator.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "core/file_util.h"
#include "core/progress.h"
#include "core/units.h"
#include "geometry/cahv_rectify.h"
#include "geometry/crs.h"
#include "geometry/geodesy.h"
#include "sim/cahv_eye.h"
#include "sim/noise.h"
#include "sim/orbital.h"
#include "sim/path.h"
#include "sim/renderer.h"
#include "sim/sensor.h"
#include "sim/terrain.h"
#include "sim/truth_layout.h"

namespace rovernav::sim {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

namespace {

constexpr int kVisiblePixels = 4;  // a rock is "visible" with at least this many pixels in one image

ordered_json PoseJson(const Rigid3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  const Eigen::Vector3d p = T.translation();
  return {{"position", {p.x(), p.y(), p.z()}}, {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

ordered_json IntrinsicsJson(const PinholeIntrinsics& in) {
  return {{"width", in.width}, {"height", in.height}, {"fx", in.fx}, {"fy", in.fy}, {"cx", in.cx}, {"cy", in.cy},
          {"distortion", {0, 0, 0, 0, 0}}};
}

void WriteImage(const fs::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image)) throw InputError(path.string() + ": cannot write image");
}

char RigLetter(int side) { return side == 0 ? 'L' : 'R'; }

std::string FrameStem(int index) {
  char buffer[16];
  std::snprintf(buffer, sizeof(buffer), "%06d", index);
  return buffer;
}

}  // namespace

std::string SimulationSummary::Brief() const {
  std::ostringstream s;
  s << frames << " frames per rig (" << images << " images) over " << length_m << " m, " << rocks << " rocks ("
    << rocks_visible << " seen), " << outcrops << " outcrops, ortho " << ortho_width << "x" << ortho_height
    << " px, " << seconds << " s";
  return s.str();
}

StereoRig MakeRig(const RigOptions& o) {
  if (IsCahvFamily(o)) {
    const CahvEyeModels eyes = EyeModelsInBody(o);
    return CahvStereoRig(o.name, eyes.left_body, eyes.right_body);
  }
  StereoRig rig;
  rig.name = o.name;
  PinholeIntrinsics in;
  in.width = o.width;
  in.height = o.height;
  in.fx = in.fy = 0.5 * o.width / std::tan(0.5 * o.hfov_deg * kDegToRad);
  in.cx = 0.5 * (o.width - 1);
  in.cy = 0.5 * (o.height - 1);
  rig.left = rig.right = in;
  rig.T_right_left = Rigid3d::Identity();
  rig.T_right_left.translation() = Eigen::Vector3d(-o.baseline_m, 0, 0);
  rig.T_body_left = LeftCameraInBody(o);
  return rig;
}

namespace {

struct RigState {
  RigOptions options;
  StereoRig rig;  // a CAHV rig's: the linearized pinhole pair, the eyes' models in left/right_model
  fs::path image_dir, depth_dir, label_dir;
  std::shared_ptr<const CahvEyeRenderer> cahv;  // a CAHV-family rig's eyes (the same in their frames)
};

// Where a rig's two eyes are in one frame: the pinhole views, or a CAHV rig's eye frames.
struct RigViews {
  std::array<CameraView, 2> pinhole;
  std::array<Rigid3d, 2> T_site_eye;
};

ordered_json CahvModelJson(const CahvModel& model) { return ordered_json(CahvModelToJson(model)); }

Ellipsoid SiteEllipsoid(const SiteOptions& site) {
  return site.body == "Earth" ? Ellipsoid::Wgs84() : Ellipsoid::MarsSphere();
}

}  // namespace

SimulationSummary Simulate(const SimOptions& options, const fs::path& out_dir, int threads, bool show_progress) {
  const auto start = std::chrono::steady_clock::now();
  if (std::string error = options.Validate(); !error.empty()) throw InputError("simulator options: " + error);
  threads = std::clamp(threads, 1, 16);
  const fs::path traverse_dir = out_dir / kTraverseDir, truth_dir = out_dir / kTruthDir, orbital_dir = out_dir / kOrbitalDir;
  std::error_code ec;
  for (const fs::path& d : {traverse_dir, truth_dir, orbital_dir}) {
    fs::create_directories(d, ec);
    if (ec) throw InputError(d.string() + ": cannot create directory: " + ec.message());
  }

  Terrain terrain(options);
  const SiteFrame site(SiteEllipsoid(options.site),
                       Geodetic{options.site.lat_deg, options.site.lon_deg, options.site.height_m});
  std::vector<RigState> rigs;
  for (const RigOptions* r : {&options.locam, &options.navcam, &options.hazcam}) {
    if (!r->enabled) continue;
    RigState s{*r, MakeRig(*r), traverse_dir / r->name, truth_dir / "depth" / r->name, truth_dir / "labels" / r->name,
               nullptr};
    if (IsCahvFamily(*r)) s.cahv = std::make_shared<const CahvEyeRenderer>(EyeModelInCameraFrame(*r), r->render_oversample);
    for (const fs::path& d : {s.image_dir, s.depth_dir, s.label_dir}) fs::create_directories(d, ec);
    if (ec) throw InputError(s.image_dir.string() + ": cannot create directory: " + ec.message());
    rigs.push_back(std::move(s));
  }

  const std::vector<Eigen::Vector2d> waypoints = MakeWaypoints(options);
  const std::vector<PathSample> samples = SamplePath(waypoints, options.path.length_m, options.path.frame_spacing_m);
  const FineTexture texture(options, terrain.SunDirection());
  const std::array<double, 3> sun = terrain.SunDirection();
  const double reference = options.terrain.soil_albedo * ((1 - options.sun.ambient) * sun[2] + options.sun.ambient);
  RenderSettings settings;
  settings.max_range_m = options.imaging.max_range_m;
  settings.sky_radiance = options.imaging.sky_brightness * reference;
  settings.sun_direction = sun;
  OdometrySimulator odometry(options.path, options.seed);

  ordered_json frames_json = ordered_json::array(), truth_frames = ordered_json::array();
  std::unordered_map<std::int64_t, int> rock_pixels;  // most pixels of a rock in one image
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  SimulationSummary summary;
  std::optional<Progress> progress;
  if (show_progress) progress.emplace("simulate", samples.size());
  auto height_at = [&](double x, double y) { return terrain.SurfaceHeight(x, y); };

  for (std::size_t f = 0; f < samples.size(); ++f) {
    const PathSample& sample = samples[f];
    min_x = std::min(min_x, sample.position_m.x());
    max_x = std::max(max_x, sample.position_m.x());
    min_y = std::min(min_y, sample.position_m.y());
    max_y = std::max(max_y, sample.position_m.y());
    // The body on the terrain: its own tiles first.
    std::vector<std::array<std::int64_t, 2>> near;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        near.push_back({terrain.TileIndex(sample.position_m.x() + dx * 1.0), terrain.TileIndex(sample.position_m.y() + dy * 1.0)});
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    terrain.EnsureShaded(near, threads);
    const Rigid3d T_site_body = PoseOnTerrain(sample, options.path, height_at);
    const Rigid3d T_site_body_prior = odometry.Next(T_site_body);
    std::mt19937_64 frame_rng(HashCombine(options.seed, 61, static_cast<std::int64_t>(f)));
    std::normal_distribution<double> normal(0, 1);
    const double exposure_left = std::max(0.3, 1 + options.imaging.exposure_jitter * normal(frame_rng));

    std::vector<RigViews> views;
    std::vector<std::array<std::int64_t, 2>> tiles = near;
    auto add_tiles = [&](const CameraView& cam) {
      for (const auto& key : TilesForView(terrain, cam, settings.max_range_m))
        if (std::find(tiles.begin(), tiles.end(), key) == tiles.end()) tiles.push_back(key);
    };
    for (const RigState& r : rigs) {
      RigViews rv;
      if (r.cahv) {
        Rigid3d T_left_right = Rigid3d::Identity();
        T_left_right.translation() = Eigen::Vector3d(r.options.baseline_m, 0, 0);
        rv.T_site_eye[0] = T_site_body * LeftCameraInBody(r.options);
        rv.T_site_eye[1] = rv.T_site_eye[0] * T_left_right;
        for (const Rigid3d& T_site_eye : rv.T_site_eye)
          for (const CameraView& face : r.cahv->Faces(T_site_eye)) add_tiles(face);
      } else {
        std::array<CameraView, 2>& v = rv.pinhole;
        v[0].intrinsics = r.rig.left;
        v[0].T_site_camera = T_site_body * r.rig.T_body_left;
        v[1].intrinsics = r.rig.right;
        v[1].T_site_camera = v[0].T_site_camera * r.rig.T_right_left.inverse();
        for (const CameraView& cam : v) add_tiles(cam);
        rv.T_site_eye = {v[0].T_site_camera, v[1].T_site_camera};
      }
      views.push_back(rv);
    }
    terrain.EnsureShaded(tiles, threads);

    const std::string stem = FrameStem(static_cast<int>(f));
    const double timestamp = sample.distance_m / options.path.speed_m_s;
    for (std::size_t r = 0; r < rigs.size(); ++r) {
      const RigState& rig = rigs[r];
      const Eigen::Vector3d lod_reference = views[r].T_site_eye[0].translation();
      std::array<RenderedView, 2> rendered;
      std::array<cv::Mat, 2> images;
      auto render_side = [&](int side) {
        const std::size_t s = static_cast<std::size_t>(side);
        const Rigid3d& T_site_eye = views[r].T_site_eye[s];
        if (rig.cahv) {
          rendered[s] = rig.cahv->Render(terrain, texture, T_site_eye, lod_reference, settings);
        } else {
          rendered[s] = RenderView(terrain, texture, views[r].pinhole[s], lod_reference, settings);
        }
        ExposureSettings ex;
        ex.reference_radiance = reference;
        ex.exposure = exposure_left * (side == 0 ? 1.0 : options.imaging.exposure_ratio_right);
        const Eigen::Vector3d sun_site(sun[0], sun[1], sun[2]);
        ex.sun_camera = T_site_eye.linear().transpose() * sun_site;
        ex.noise_seed = HashCombine(options.seed, 71, static_cast<std::int64_t>(f), static_cast<std::int64_t>(r * 2 + side));
        images[s] = rig.cahv ? FormImage(rendered[s].radiance, rig.cahv->field(), options.imaging, ex)
                             : FormImage(rendered[s].radiance, views[r].pinhole[s].intrinsics, options.imaging, ex);
      };
      if (threads > 1) {
        auto right = std::async(std::launch::async, render_side, 1);
        render_side(0);
        right.get();
      } else {
        render_side(0);
        render_side(1);
      }
      ordered_json truth_frame = {{"rig", rig.options.name}, {"index", f}, {"timestamp_s", timestamp},
                                  {"distance_m", sample.distance_m}};
      for (int side = 0; side < 2; ++side) {
        const std::string name = rig.options.name + "/" + stem + "_" + RigLetter(side) + ".png";
        WriteImage(traverse_dir / name, images[static_cast<std::size_t>(side)]);
        const std::string label_name = "labels/" + rig.options.name + "/" + stem + "_" + RigLetter(side) + ".png";
        WriteImage(truth_dir / label_name, rendered[static_cast<std::size_t>(side)].label);
        truth_frame[side == 0 ? "labels_left" : "labels_right"] = label_name;
        for (const auto& [id, pixels] : rendered[static_cast<std::size_t>(side)].rock_pixels)
          rock_pixels[id] = std::max(rock_pixels[id], pixels);
        ++summary.images;
      }
      if (options.write_depth) {
        const std::string depth_name = "depth/" + rig.options.name + "/" + stem + ".tif";
        WriteImage(truth_dir / depth_name, rendered[0].depth_m);
        truth_frame["depth_left"] = depth_name;
        // The right view's depth too: which left pixels both cameras see (eval map's
        // completeness_visible). Truth only; the images do not depend on it.
        const std::string depth_right_name = "depth/" + rig.options.name + "/" + stem + "_R.tif";
        WriteImage(truth_dir / depth_right_name, rendered[1].depth_m);
        truth_frame["depth_right"] = depth_right_name;
      }
      truth_frame["truth_pose"] = PoseJson(T_site_body);
      truth_frames.push_back(truth_frame);
      frames_json.push_back({{"rig", rig.options.name},
                             {"sol", options.path.frames_per_sol > 0 ? 1 + static_cast<int>(f) / options.path.frames_per_sol : 1},
                             {"timestamp_s", timestamp},
                             {"left", rig.options.name + "/" + stem + "_L.png"},
                             {"right", rig.options.name + "/" + stem + "_R.png"},
                             {"prior_pose", PoseJson(T_site_body_prior)},
                             {"truth_pose", PoseJson(T_site_body)}});
    }
    terrain.Trim();
    if (progress) progress->Advance();
  }
  if (progress) progress->Finish();
  summary.frames = static_cast<int>(samples.size());
  summary.length_m = samples.empty() ? 0 : samples.back().distance_m;

  // traverse.json (docs/formats.md).
  ordered_json traverse = {
      {"format", "rovernav-traverse/1"},
      {"name", options.preset + "-s" + std::to_string(options.seed)},
      {"site",
       {{"name", options.site.name},
        {"body", options.site.body},
        {"a_m", site.ellipsoid().a_m},
        {"inv_f", site.ellipsoid().flattening > 0 ? 1.0 / site.ellipsoid().flattening : 0.0},
        {"origin", {{"lat_deg", options.site.lat_deg}, {"lon_deg", options.site.lon_deg}, {"height_m", options.site.height_m}}}}},
      {"rover", {{"name", "sim-rover"}}}};
  ordered_json rigs_json = ordered_json::array(), truth_rigs = ordered_json::array();
  for (const RigState& r : rigs) {
    if (r.cahv) {
      // The eyes' models in the body frame; ingest derives the rectified pinhole pair.
      rigs_json.push_back({{"name", r.options.name},
                           {"left", CahvModelJson(*r.rig.left_model)},
                           {"right", CahvModelJson(*r.rig.right_model)}});
      if (!r.options.profile.empty()) rigs_json.back()["profile"] = r.options.profile;
      truth_rigs.push_back({{"name", r.options.name},
                            {"camera_model", ToString(r.rig.left_model->type)},
                            {"depth", "along_A"},
                            {"pixels", "original"},
                            {"left_model_body", CahvModelJson(*r.rig.left_model)},
                            {"right_model_body", CahvModelJson(*r.rig.right_model)}});
      continue;
    }
    rigs_json.push_back({{"name", r.options.name},
                         {"left", IntrinsicsJson(r.rig.left)},
                         {"right", IntrinsicsJson(r.rig.right)},
                         {"T_right_left", PoseJson(r.rig.T_right_left)},
                         {"T_body_left", PoseJson(r.rig.T_body_left)}});
    if (!r.options.profile.empty()) rigs_json.back()["profile"] = r.options.profile;
    truth_rigs.push_back({{"name", r.options.name}, {"camera_model", "pinhole"}, {"depth", "along_optical_axis"},
                          {"pixels", "original"}});
  }
  traverse["rigs"] = rigs_json;
  traverse["frames"] = frames_json;
  WriteFileAtomic(traverse_dir / "traverse.json", traverse.dump(1) + "\n");

  // Rocks and outcrops over the mapped box.
  const double margin = options.orbital.margin_m;
  const std::array<double, 4> box{min_x - margin, min_y - margin, max_x + margin, max_y + margin};
  {
    std::ofstream csv(truth_dir / kRocksCsv);
    csv << "id,x_m,y_m,z_top_m,z_centre_m,lat_deg,lon_deg,diameter_m,height_m,axis_ratio,yaw_deg,visible,max_pixels\n";
    csv.precision(10);
    for (std::int64_t iy = terrain.TileIndex(box[1]); iy <= terrain.TileIndex(box[3]); ++iy)
      for (std::int64_t ix = terrain.TileIndex(box[0]); ix <= terrain.TileIndex(box[2]); ++ix)
        for (const Rock& rock : terrain.RocksInCell(ix, iy)) {
          if (rock.x_m < box[0] || rock.x_m > box[2] || rock.y_m < box[1] || rock.y_m > box[3]) continue;
          const double z_top = rock.base_z_m + rock.height_m;
          const Geodetic g = site.ToGeodetic(Eigen::Vector3d(rock.x_m, rock.y_m, z_top));
          const auto it = rock_pixels.find(rock.id);
          const int pixels = it == rock_pixels.end() ? 0 : it->second;
          const double z_centre = rock.base_z_m + std::max(0.0, rock.SurfaceAbove(rock.x_m, rock.y_m));
          csv << rock.id << "," << rock.x_m << "," << rock.y_m << "," << z_top << "," << z_centre << "," << g.lat_deg << "," << g.lon_deg
              << "," << rock.diameter_m << "," << rock.height_m << "," << rock.axis_ratio << ","
              << rock.yaw_rad / kDegToRad << "," << (pixels >= kVisiblePixels ? 1 : 0) << "," << pixels << "\n";
          ++summary.rocks;
          if (pixels >= kVisiblePixels) ++summary.rocks_visible;
        }
    if (!csv) throw InputError((truth_dir / kRocksCsv).string() + ": cannot write");
  }
  ordered_json outcrops = ordered_json::array();
  for (const Outcrop& o : terrain.OutcropsNear(box[0], box[1], box[2], box[3])) {
    ordered_json site_polygon = ordered_json::array(), lonlat = ordered_json::array();
    for (const auto& v : o.polygon_m) {
      site_polygon.push_back({v[0], v[1]});
      const Geodetic g = site.ToGeodetic(Eigen::Vector3d(v[0], v[1], 0));
      lonlat.push_back({g.lon_deg, g.lat_deg});
    }
    outcrops.push_back({{"id", o.id}, {"kind", o.salar ? "salar" : "outcrop"}, {"thickness_m", o.thickness_m},
                        {"albedo", o.albedo}, {"polygon_site_m", site_polygon}, {"polygon_lonlat_deg", lonlat}});
  }
  summary.outcrops = static_cast<int>(outcrops.size());
  WriteFileAtomic(truth_dir / kOutcropsJson, outcrops.dump(1) + "\n");

  ordered_json orbital_json = nullptr;
  if (options.orbital.enabled) {
    const CrsConverter crs(SiteCrsWkt(options.site));
    const OrbitalSummary orbital = WriteOrbitalProducts(terrain, site, crs, box, orbital_dir, truth_dir, threads);
    summary.ortho_width = orbital.ortho_width;
    summary.ortho_height = orbital.ortho_height;
    orbital_json = {{"ortho", "../orbital/ortho.tif"},
                    {"dem", "../orbital/dem.tif"},
                    {"labels", kOrthoLabelsTif},
                    {"crs_name", crs.Name()},
                    {"ortho_size", {orbital.ortho_width, orbital.ortho_height}},
                    {"ortho_geotransform", orbital.ortho_geotransform},
                    {"dem_size", {orbital.dem_width, orbital.dem_height}},
                    {"dem_geotransform", orbital.dem_geotransform},
                    {"misregistration_m", options.orbital.misregistration_m},
                    {"speckle_sigma", options.orbital.speckle_sigma}};
  }

  const ordered_json truth = {
      {"format", "rovernav-sim-truth/1"},
      {"preset", options.preset},
      {"seed", options.seed},
      {"sun", {{"azimuth_deg", options.sun.azimuth_deg}, {"elevation_deg", options.sun.elevation_deg},
               {"direction_enu", sun}}},
      {"labels", {{"0", "ground"}, {"1", "rock"}, {"2", "outcrop"}, {"255", "sky"}}},
      {"traverse", "../traverse/traverse.json"},
      {"rocks", kRocksCsv},
      {"rock_visible_min_pixels", kVisiblePixels},
      {"outcrops", kOutcropsJson},
      {"rock_model", {{"name", "Golombek & Rapp 1997"}, {"k", options.rocks.k}, {"q", terrain.rock_model().q()},
                      {"min_diameter_m", options.rocks.min_diameter_m}, {"max_diameter_m", options.rocks.max_diameter_m}}},
      {"mapped_box_site_m", box},
      {"orbital", orbital_json},
      {"rigs", truth_rigs},
      {"frames", truth_frames},
      {"options", ordered_json::parse(OptionsToJson(options))}};
  WriteFileAtomic(truth_dir / kTruthIndex, truth.dump(1) + "\n");
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace rovernav::sim
