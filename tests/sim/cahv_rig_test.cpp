// CAHV-family rigs in the simulator: a CAHVORE front Hazcam and a CAHVOR NavCam rendered on the
// tiny scene, against the manifest ingest reads, their own truth and the terrain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "core/error.h"
#include "core/file_util.h"
#include "geometry/cahv.h"
#include "io/traverse_manifest.h"
#include "sim/cahv_eye.h"
#include "sim/simulator.h"
#include "sim/terrain.h"

namespace rovernav::sim {
namespace {

namespace fs = std::filesystem;

// Two frames of the tiny scene; `cahv`: the Hazcam on and the NavCam CAHVOR, the LocCam a pinhole.
SimOptions SceneOptions(bool cahv) {
  SimOptions o = Preset("tiny");
  o.seed = 11;
  o.path.length_m = 0.5;
  o.path.frame_spacing_m = 0.5;
  o.imaging.max_range_m = 12;
  o.orbital.enabled = false;
  if (cahv) {
    o.hazcam.enabled = true;
    o.navcam.camera_model = "cahvor";
  }
  return o;
}

std::string FileContents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class CahvRigTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("rovernav_sim_cahv_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    Simulate(SceneOptions(true), root_ / "cahv", 2);
    Simulate(SceneOptions(false), root_ / "pinhole", 2);
    manifest_ = std::make_unique<io::TraverseManifest>(io::ReadTraverseManifest(root_ / "cahv/traverse"));
    truth_ = nlohmann::json::parse(ReadFileText(root_ / "cahv/truth/truth.json"));
    // The terrain the checks below look at: the tiles around the first frame's cameras.
    terrain_ = std::make_unique<Terrain>(SceneOptions(true));
    std::vector<std::array<std::int64_t, 2>> tiles;
    for (std::int64_t iy = -1; iy <= 0; ++iy)
      for (std::int64_t ix = -1; ix <= 1; ++ix) tiles.push_back({ix, iy});
    terrain_->EnsureShaded(tiles, 2);
  }
  static void TearDownTestSuite() {
    manifest_.reset();
    terrain_.reset();
    fs::remove_all(root_);
  }

  // The rig's left eye in the site frame at frame 0, from the manifest and the frame's truth pose.
  static CahvModel LeftEyeInSite(const std::string& rig_name) {
    const StereoRig* rig = manifest_->FindRig(rig_name);
    EXPECT_NE(rig, nullptr);
    const auto frame = std::find_if(manifest_->frames.begin(), manifest_->frames.end(),
                                    [&](const io::ManifestFrame& f) { return f.rig == rig_name; });
    EXPECT_NE(frame, manifest_->frames.end());
    return TransformCahvModel(*rig->left_model, *frame->T_site_body_truth);
  }
  static cv::Mat Read(const std::string& relative) {
    return cv::imread((root_ / "cahv/truth" / relative).string(), cv::IMREAD_UNCHANGED);
  }

  // Every 3rd pixel with terrain nearer than 6 m: the point C + s ray at the truth depth along A lies on
  // the terrain. Returns the sorted |height - terrain height| (m).
  static std::vector<double> HeightErrors(const std::string& rig_name) {
    const CahvModel model = LeftEyeInSite(rig_name);
    const CahvCamera camera(model);
    const cv::Mat depth = Read("depth/" + rig_name + "/000000.tif");
    EXPECT_EQ(depth.type(), CV_32F);
    EXPECT_EQ(depth.cols, model.width);
    std::vector<double> errors;
    for (int v = 0; v < depth.rows; v += 3) {
      for (int u = 0; u < depth.cols; u += 3) {
        const double along_a = depth.at<float>(v, u);
        if (!(along_a > 0) || along_a > 6) continue;
        const PixelRay ray = camera.Ray(Eigen::Vector2d(u, v));
        const Eigen::Vector3d p = ray.origin + ray.direction * (along_a / ray.direction.dot(model.A));
        errors.push_back(std::abs(p.z() - terrain_->SurfaceHeight(p.x(), p.y())));
      }
    }
    std::sort(errors.begin(), errors.end());
    return errors;
  }

  struct ProjectionCheck {
    int tried = 0, label_ok = 0, smooth = 0, depth_ok = 0;
  };
  // Terrain points on a 10 cm grid within 5 m, projected with the eye's model: where they land, the
  // label is theirs and, where the ground is smooth, the truth depth along A (bilinear between the
  // four pixel centres) their own.
  static ProjectionCheck ProjectTerrainPoints(const std::string& rig_name) {
    const CahvModel model = LeftEyeInSite(rig_name);
    const CahvCamera camera(model);
    const cv::Mat depth = Read("depth/" + rig_name + "/000000.tif");
    const cv::Mat label = Read("labels/" + rig_name + "/000000_L.png");
    ProjectionCheck check;
    for (double y = model.C.y() - 5; y <= model.C.y() + 5; y += 0.1) {
      for (double x = model.C.x() - 5; x <= model.C.x() + 5; x += 0.1) {
        const double z = terrain_->SurfaceHeight(x, y);
        if (!std::isfinite(z)) continue;
        const Eigen::Vector3d p(x, y, z);
        const double expected = (p - model.C).dot(model.A);
        if (expected < 0.3 || (p - model.C).norm() > 5) continue;
        const auto px = camera.Project(p);
        if (!px || px->x() < 1 || px->y() < 1 || px->x() > model.width - 2 || px->y() > model.height - 2) continue;
        const int u0 = static_cast<int>(std::floor(px->x())), v0 = static_cast<int>(std::floor(px->y()));
        const double a = px->x() - u0, b = px->y() - v0;
        const float d00 = depth.at<float>(v0, u0), d10 = depth.at<float>(v0, u0 + 1);
        const float d01 = depth.at<float>(v0 + 1, u0), d11 = depth.at<float>(v0 + 1, u0 + 1);
        const double tolerance_m = 0.01 * expected + 0.005;
        // A nearer surface (rock, ridge) in front of every neighbour hides the point: nothing to check.
        if (std::max({d00, d10, d01, d11}) < expected - tolerance_m) continue;
        ++check.tried;
        const TerrainTile* tile = terrain_->FindTile(terrain_->TileIndex(x), terrain_->TileIndex(y));
        const std::uint8_t truth_label = terrain_->SampleSurface(*tile, x, y, 0).label;
        bool found = false;
        for (int dv = 0; dv <= 1; ++dv)
          for (int du = 0; du <= 1; ++du) found = found || label.at<std::uint8_t>(v0 + dv, u0 + du) == truth_label;
        check.label_ok += found;
        // Depth between pixel centres is only meaningful where the surface is smooth at the pixel's
        // scale (the tiny Hazcam's pixel spans 5 cm at 3 m, more than a post): within 5 %.
        const float d_min = std::min({d00, d10, d01, d11}), d_max = std::max({d00, d10, d01, d11});
        if (!(d_min > 0) || d_max > 1.05f * d_min) continue;
        ++check.smooth;
        const double interpolated = (1 - b) * ((1 - a) * d00 + a * d10) + b * ((1 - a) * d01 + a * d11);
        check.depth_ok += std::abs(interpolated - expected) < tolerance_m;
      }
    }
    return check;
  }

  static fs::path root_;
  static std::unique_ptr<io::TraverseManifest> manifest_;
  static std::unique_ptr<Terrain> terrain_;
  static nlohmann::json truth_;
};
fs::path CahvRigTest::root_;
std::unique_ptr<io::TraverseManifest> CahvRigTest::manifest_;
std::unique_ptr<Terrain> CahvRigTest::terrain_;
nlohmann::json CahvRigTest::truth_;

TEST_F(CahvRigTest, ManifestGivesTheEyesModelsInTheBodyFrame) {
  const StereoRig* hazcam = manifest_->FindRig("hazcam");
  const StereoRig* navcam = manifest_->FindRig("navcam");
  ASSERT_NE(hazcam, nullptr);
  ASSERT_NE(navcam, nullptr);
  ASSERT_TRUE(hazcam->left_model && hazcam->right_model);
  ASSERT_TRUE(navcam->left_model && navcam->right_model);
  EXPECT_FALSE(manifest_->FindRig("locam")->left_model.has_value());
  EXPECT_EQ(hazcam->left_model->type, CahvModelType::kCahvore);
  EXPECT_EQ(navcam->left_model->type, CahvModelType::kCahvor);
  EXPECT_EQ(hazcam->left_model->E, Eigen::Vector3d::Zero());
  // The rectified pair's baseline is the eyes' distance; the right eye sits to the left eye's right.
  EXPECT_NEAR(hazcam->BaselineM(), 0.167, 1e-9);
  EXPECT_NEAR(navcam->BaselineM(), 0.42, 1e-9);
  const Rigid3d T_body_left = CameraFrameOf(*hazcam->left_model);
  EXPECT_NEAR((T_body_left.inverse() * hazcam->right_model->C - Eigen::Vector3d(0.167, 0, 0)).norm(), 0, 1e-12);
  // Mounted as the options say: 0.8 m up, the axis 45 degrees below the body's x-y plane.
  EXPECT_NEAR(hazcam->left_model->C.z(), 0.8, 1e-12);
  EXPECT_NEAR(std::asin(-hazcam->left_model->A.z()) * 180 / M_PI, 45, 1e-9);
  // The models are the options' to the last bit (the manifest carries them losslessly).
  const CahvEyeModels eyes = EyeModelsInBody(SceneOptions(true).hazcam);
  EXPECT_EQ(CahvModelToJson(*hazcam->left_model), CahvModelToJson(eyes.left_body));
  EXPECT_EQ(CahvModelToJson(*hazcam->right_model), CahvModelToJson(eyes.right_body));
  // truth.json says what the depth maps of each rig mean.
  std::set<std::string> described;
  for (const auto& rig : truth_.at("rigs")) {
    described.insert(rig.at("name").get<std::string>());
    const bool cahv = rig.at("name") != "locam";
    EXPECT_EQ(rig.at("depth"), cahv ? "along_A" : "along_optical_axis");
    EXPECT_EQ(rig.contains("left_model_body"), cahv);
  }
  EXPECT_EQ(described, (std::set<std::string>{"locam", "navcam", "hazcam"}));
}

TEST_F(CahvRigTest, HazcamFieldIsTheOptionsFisheye) {
  const RigOptions o = SceneOptions(true).hazcam;
  const CahvCamera camera(EyeModelInCameraFrame(o));
  // Edge to edge across the width: hfov_deg; the corners, beyond 60 degrees, inside 89.
  const double cy = 0.5 * (o.height - 1);
  const double edge = std::acos(camera.Ray(Eigen::Vector2d(-0.5, cy)).direction.z()) * 180 / M_PI;
  EXPECT_NEAR(edge, 0.5 * o.hfov_deg, 1e-9);
  const double corner = std::acos(camera.Ray(Eigen::Vector2d(-0.5, -0.5)).direction.z()) * 180 / M_PI;
  EXPECT_GT(corner, 75);
  EXPECT_LT(corner, 89);
  // The full-size preset rig: 512 x 512, rendered through several faces at >= 2 face pixels per pixel.
  const RigOptions full = Preset("rocky").hazcam;
  EXPECT_FALSE(full.enabled);
  EXPECT_EQ(full.width, 512);
  const CahvEyeRenderer renderer(EyeModelInCameraFrame(full), full.render_oversample);
  EXPECT_EQ(renderer.face_count(), 5);
  const CahvCamera full_camera(EyeModelInCameraFrame(full));
  const double centre_px_per_rad = 1 / std::acos(full_camera.Ray(Eigen::Vector2d(255.5, 255.5)).direction.dot(
                                           full_camera.Ray(Eigen::Vector2d(256.5, 255.5)).direction));
  EXPECT_GE(renderer.face_focal_px(), 2 * centre_px_per_rad);
}

// (b) The truth depth along A, on each pixel's ray, lies on the terrain.
TEST_F(CahvRigTest, HazcamDepthPutsEveryPixelOnTheTerrain) {
  const std::vector<double> errors = HeightErrors("hazcam");
  ASSERT_GT(errors.size(), 800u);
  EXPECT_LT(errors[errors.size() / 2], 0.002) << "median |dz| (m)";
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.005) << "90th percentile |dz| (m)";
}

TEST_F(CahvRigTest, CahvorNavcamDepthPutsEveryPixelOnTheTerrain) {
  const std::vector<double> errors = HeightErrors("navcam");
  ASSERT_GT(errors.size(), 500u);
  EXPECT_LT(errors[errors.size() / 2], 0.002) << "median |dz| (m)";
  EXPECT_LT(errors[errors.size() * 9 / 10], 0.005) << "90th percentile |dz| (m)";
}

// (c) A terrain point projected with the eye's model lands where the depth and label maps show it.
TEST_F(CahvRigTest, HazcamTerrainPointsProjectWhereTheTruthShowsThem) {
  const ProjectionCheck c = ProjectTerrainPoints("hazcam");
  ASSERT_GT(c.smooth, 500);
  EXPECT_GT(c.label_ok, 0.97 * c.tried) << c.label_ok << " of " << c.tried;
  EXPECT_GT(c.depth_ok, 0.97 * c.smooth) << c.depth_ok << " of " << c.smooth;
}

TEST_F(CahvRigTest, CahvorNavcamTerrainPointsProjectWhereTheTruthShowsThem) {
  const ProjectionCheck c = ProjectTerrainPoints("navcam");
  ASSERT_GT(c.smooth, 300);
  EXPECT_GT(c.label_ok, 0.97 * c.tried) << c.label_ok << " of " << c.tried;
  EXPECT_GT(c.depth_ok, 0.97 * c.smooth) << c.depth_ok << " of " << c.smooth;
}

// (e) The pinhole LocCam's files are byte for byte those of the default scene, with the CAHV rigs
// rendered beside it; so is its manifest entry.
TEST_F(CahvRigTest, PinholeRigIsUnchangedByTheCahvRigs) {
  int files = 0;
  for (const char* dir : {"traverse/locam", "truth/depth/locam", "truth/labels/locam"}) {
    for (const auto& entry : fs::directory_iterator(root_ / "pinhole" / dir)) {
      const fs::path other = root_ / "cahv" / dir / entry.path().filename();
      ASSERT_TRUE(fs::exists(other)) << other;
      EXPECT_EQ(FileContents(entry.path()), FileContents(other)) << other;
      ++files;
    }
  }
  EXPECT_EQ(files, 2 * 2 + 2 * 2 + 2 * 2);  // 2 frames: images, depth maps (left and right), labels
  const nlohmann::json a = nlohmann::json::parse(ReadFileText(root_ / "pinhole/traverse/traverse.json"));
  const nlohmann::json b = nlohmann::json::parse(ReadFileText(root_ / "cahv/traverse/traverse.json"));
  EXPECT_EQ(a.at("rigs").at(0), b.at("rigs").at(0));
  EXPECT_EQ(b.at("rigs").at(0).at("name"), "locam");
  EXPECT_EQ(b.at("rigs").size(), 3u);
}

// The CAHVOR NavCam (MSL's radial terms, under 0.6 px at the corners) shows the pinhole NavCam's
// scene as sharply: resampling the faces must not blur what the stereo matches.
TEST_F(CahvRigTest, CahvorNavcamIsAsSharpAsThePinholeNavcam) {
  auto sharpness = [](const fs::path& path) {
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE), gx, gy;
    image = image(cv::Rect(0, image.rows / 2, image.cols, image.rows / 2));  // the ground
    cv::Sobel(image, gx, CV_32F, 1, 0);
    cv::Sobel(image, gy, CV_32F, 0, 1);
    return cv::mean(cv::abs(gx) + cv::abs(gy))[0];
  };
  const double pinhole = sharpness(root_ / "pinhole/traverse/navcam/000000_L.png");
  const double cahvor = sharpness(root_ / "cahv/traverse/navcam/000000_L.png");
  EXPECT_GT(pinhole, 5);
  EXPECT_NEAR(cahvor / pinhole, 1, 0.08) << "mean gradient, CAHVOR " << cahvor << " vs pinhole " << pinhole;
}

TEST(CahvRigOptions, CameraModelsRoundTripAndAreValidated) {
  SimOptions o = Preset("rocky");
  EXPECT_EQ(o.locam.camera_model, "pinhole");
  EXPECT_EQ(o.navcam.camera_model, "pinhole");
  EXPECT_EQ(o.hazcam.camera_model, "cahvore");
  o.hazcam.enabled = true;
  o.navcam.camera_model = "cahvor";
  EXPECT_EQ(o.Validate(), "");
  const SimOptions back = OptionsFromJson(OptionsToJson(o), SimOptions{});
  EXPECT_EQ(OptionsToJson(back), OptionsToJson(o));
  // A patch without the new fields keeps the preset's (pinhole) rigs.
  const SimOptions patched = OptionsFromJson(R"({"navcam": {"width": 256}})", Preset("rocky"));
  EXPECT_EQ(patched.navcam.camera_model, "pinhole");
  EXPECT_EQ(OptionsFromJson(R"({"hazcam": {"enabled": true}})", Preset("tiny")).Validate(), "");

  auto refused = [](const std::function<void(SimOptions&)>& change) {
    SimOptions bad = Preset("rocky");
    bad.hazcam.enabled = true;
    change(bad);
    return bad.Validate();
  };
  EXPECT_NE(refused([](SimOptions& s) { s.navcam.camera_model = "fisheye"; }), "");
  EXPECT_NE(refused([](SimOptions& s) {
              s.navcam.enabled = false;  // refused even on a disabled rig
              s.navcam.camera_model = "CAHVOR";
            }),
            "");
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.cahvore_type = 4; }), "");
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.cahvore_linearity = 1.5; }), "");
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.render_oversample = 0.5; }), "");
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.cahv_r = {0, -0.3, 0}; }), "");      // folds the image
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.hfov_deg = 149; }), "");             // corners past 89 deg
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.name = "navcam"; }), "");
  EXPECT_NE(refused([](SimOptions& s) { s.hazcam.cahv_r[1] = std::nan(""); }), "");
  EXPECT_EQ(refused([](SimOptions& s) {
              s.hazcam.cahvore_type = 2;  // a fisheye (P unused): at 120 deg its corners look past 89 deg
              s.hazcam.hfov_deg = 100;
            }),
            "");
}

}  // namespace
}  // namespace rovernav::sim
