#include "geometry/cahv_rectify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <nlohmann/json.hpp>
#include <random>

#include "cahv_test_models.h"
#include "core/error.h"
#include "geometry/site_frames.h"
#include "test_util.h"

namespace rovernav {
namespace {

using namespace test;  // the labelled models (cahv_test_models.h)

// No product in the data holds both eyes of one exposure, so the right eye is the labelled left
// model moved by the rig's baseline along H' and turned about its centre by a toe-in (about V')
// and a roll (about A), which the linearization has to remove.
CahvModel RightEyeOf(const CahvModel& left, double baseline_m, double toe_deg, double roll_deg) {
  const CahvInternals in = InternalsOf(left);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(toe_deg * M_PI / 180, in.V_prime) *
                             Eigen::AngleAxisd(roll_deg * M_PI / 180, left.A.normalized()))
                                .toRotationMatrix();
  Rigid3d T_new_old = Rigid3d::Identity();
  T_new_old.linear() = R;
  T_new_old.translation() = left.C + baseline_m * in.H_prime - R * left.C;
  return TransformCahvModel(left, T_new_old);
}

struct PairCase {
  std::string name;
  CahvModel left, right;
  CahvLinearizationOptions options;
};

std::vector<PairCase> Pairs() {
  std::vector<PairCase> pairs;
  {  // MSL Navcam, CAHVOR, 42.4 cm baseline; rectified at the inputs' focal length and size.
    const CahvModel left = ModelOf(kMslNavcamLeft);
    pairs.push_back({"MSL Navcam CAHVOR", left, RightEyeOf(left, 0.424, 0.8, 0.3), {}});
  }
  {  // MSL rear Hazcam, CAHVORE type 3, 10 cm baseline; the focal length is fitted to hold the
    // fisheye's central 80 % (field angles up to ~70 degrees), plus a pixel's margin, in 1024 x 1024.
    const CahvModel left = ModelOf(kMslHazcam);
    CahvLinearizationOptions options;
    options.keep_fraction = 0.82;
    pairs.push_back({"MSL Hazcam CAHVORE T=3", left, RightEyeOf(left, 0.100, 0.5, -0.2), options});
  }
  {  // Mars 2020 Navcam, CAHVORE type 2, on its full 5120 x 3840 frame (the model's principal
    // point is at (2595, 1943)), 42.4 cm baseline, rectified at a quarter of its resolution.
    CahvModel left = ModelOf(kM2020NavcamLeft);
    left.width = 5120;
    left.height = 3840;
    CahvLinearizationOptions options;
    options.width = 1280;
    options.height = 960;
    options.keep_fraction = 0.82;
    pairs.push_back({"M2020 Navcam CAHVORE T=2", left, RightEyeOf(left, 0.424, -0.6, 0.4), options});
  }
  return pairs;
}

// Bilinear interpolation of a CV_32FC1 map at a sub-pixel position (what a map sampled at
// integer rectified pixels says about the points between them).
double Bilinear(const cv::Mat& map, const Eigen::Vector2d& at) {
  const int x0 = static_cast<int>(std::floor(at.x())), y0 = static_cast<int>(std::floor(at.y()));
  const double fx = at.x() - x0, fy = at.y() - y0;
  auto v = [&](int x, int y) { return static_cast<double>(map.at<float>(y, x)); };
  return (1 - fy) * ((1 - fx) * v(x0, y0) + fx * v(x0 + 1, y0)) + fy * ((1 - fx) * v(x0, y0 + 1) + fx * v(x0 + 1, y0 + 1));
}

bool Inside(const CahvModel& m, const Eigen::Vector2d& pixel, double margin_px) {
  return pixel.x() >= margin_px && pixel.y() >= margin_px && pixel.x() <= m.width - 1 - margin_px &&
         pixel.y() <= m.height - 1 - margin_px;
}

TEST(LinearizeStereoPair, SharesAHVWithAAndVPerpendicularToTheBaseline) {
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    EXPECT_EQ(rect.left.type, CahvModelType::kCahv);
    EXPECT_EQ(rect.left.A, rect.right.A) << c.name;
    EXPECT_EQ(rect.left.H, rect.right.H) << c.name;
    EXPECT_EQ(rect.left.V, rect.right.V) << c.name;
    EXPECT_EQ(rect.left.C, c.left.C);
    EXPECT_EQ(rect.right.C, c.right.C);
    const Eigen::Vector3d baseline = (c.right.C - c.left.C).normalized();
    const CahvInternals in = InternalsOf(rect.left);
    EXPECT_LT(std::abs(rect.left.A.dot(baseline)), 1e-12) << c.name;
    EXPECT_LT(std::abs(in.V_prime.dot(baseline)), 1e-12) << c.name;
    EXPECT_NEAR(in.hs, in.vs, 1e-9);  // square pixels
    // The mean axis stays in the middle: the new A is within the toe-in of both inputs' axes.
    EXPECT_LT(std::acos(rect.left.A.dot(c.left.A.normalized())) * 180 / M_PI, 1.0) << c.name;
  }
}

TEST(LinearizeStereoPair, KeepFractionFitsTheLargestFocalLengthThatHoldsTheCentre) {
  for (const PairCase& c : Pairs()) {
    if (c.options.keep_fraction == 0) continue;
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    double closest_to_edge_px = std::numeric_limits<double>::infinity();
    for (const auto& [original, rectified] : {std::pair{&c.left, &rect.left}, std::pair{&c.right, &rect.right}}) {
      const CahvCamera from(*original), to(*rectified);
      const double f = c.options.keep_fraction;
      for (int k = 0; k <= 200; ++k) {
        const double t = k / 200.0;
        const double x0 = (original->width - 1) * (1 - f) / 2, y0 = (original->height - 1) * (1 - f) / 2;
        const double x1 = original->width - 1 - x0, y1 = original->height - 1 - y0;
        for (const Eigen::Vector2d& u : {Eigen::Vector2d(x0 + t * (x1 - x0), y0), Eigen::Vector2d(x0, y0 + t * (y1 - y0)),
                                         Eigen::Vector2d(x0 + t * (x1 - x0), y1), Eigen::Vector2d(x1, y0 + t * (y1 - y0))}) {
          const auto r = to.Project(rectified->C + from.Unproject(u));
          ASSERT_TRUE(r.has_value());
          EXPECT_TRUE(Inside(*rectified, *r, -1e-6)) << c.name << " " << r->transpose();
          closest_to_edge_px = std::min({closest_to_edge_px, r->x(), r->y(), rectified->width - 1 - r->x(),
                                         rectified->height - 1 - r->y()});
        }
      }
    }
    EXPECT_LT(closest_to_edge_px, 0.5) << c.name;  // the largest such focal length: one border point is at the edge
    std::printf("keep %.2f %-26s focal length %.1f px\n", c.options.keep_fraction, c.name.c_str(),
                InternalsOf(rect.left).hs);
  }
  // The whole Hazcam image reaches 90 degrees off the axis in its corners: no pinhole holds it.
  CahvLinearizationOptions too_wide;
  too_wide.keep_fraction = 1.0;
  EXPECT_THROW(LinearizeStereoPair(ModelOf(kMslHazcam), Pairs()[1].right, too_wide), InputError);
  too_wide.keep_fraction = 1.5;
  EXPECT_THROW(LinearizeStereoPair(ModelOf(kMslHazcam), Pairs()[1].right, too_wide), InputError);
}

TEST(LinearizeStereoPair, RowsOfA3dPointAgreeWithin005Px) {
  // For 3-D points seen by both rectified cameras (1-40 m away), the rectified row in the left
  // image equals the row in the right image: |y_left - y_right| < 0.05 px.
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    const CahvCamera left(rect.left), right(rect.right);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1), distance(1, 40);
    double worst_row_px = 0;
    int seen = 0;
    for (int trial = 0; trial < 5000; ++trial) {
      const Eigen::Vector2d pixel(u(rng) * (rect.left.width - 1), u(rng) * (rect.left.height - 1));
      const Eigen::Vector3d p = rect.left.C + distance(rng) * left.Unproject(pixel);
      const auto in_right = right.Project(p);
      if (!in_right || !Inside(rect.right, *in_right, 0)) continue;
      worst_row_px = std::max(worst_row_px, std::abs(left.Project(p)->y() - in_right->y()));
      ++seen;
    }
    EXPECT_GT(seen, 3000) << c.name;
    EXPECT_LT(worst_row_px, 0.05) << c.name;
    std::printf("rows %-26s worst |y_left - y_right| %s px over %d points\n", c.name.c_str(),
                test::Sci(worst_row_px).c_str(), seen);
    RecordProperty("row_residual_px " + c.name, test::Sci(worst_row_px));
  }
}

TEST(LinearizeStereoPair, RemapReproducesTheOriginalRaysWithin005PxInTheCentral80Percent) {
  // For each original pixel u of a grid over the central 80 % of each eye's image: the point at
  // range_m along its ray (the original model's, from its own origin) images in the rectified
  // image at r; the remap maps, sampled at integer rectified pixels and interpolated bilinearly
  // at r, must give back u within 0.05 px. Every such point must land inside the rectified image.
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    for (const bool is_left : {true, false}) {
      const CahvModel& original = is_left ? c.left : c.right;
      const CahvModel& rectified = is_left ? rect.left : rect.right;
      const RemapMaps maps = BuildRemapMaps(original, rectified, rect.range_m);
      ASSERT_EQ(maps.map_x.rows, rectified.height);
      ASSERT_EQ(maps.map_x.cols, rectified.width);
      const CahvCamera original_camera(original), rectified_camera(rectified);
      double worst_map_px = 0, worst_exact_px = 0;
      int outside = 0, checked = 0;
      for (int i = 0; i <= 40; ++i) {
        for (int j = 0; j <= 40; ++j) {
          const Eigen::Vector2d u(original.width * (0.1 + 0.8 * j / 40.0) - 0.5,
                                  original.height * (0.1 + 0.8 * i / 40.0) - 0.5);
          const PixelRay ray = original_camera.Ray(u);
          const auto r = rectified_camera.Project(ray.origin + rect.range_m * ray.direction);
          if (!r || !Inside(rectified, *r, 1)) {
            ++outside;
            continue;
          }
          const Eigen::Vector2d from_maps(Bilinear(maps.map_x, *r), Bilinear(maps.map_y, *r));
          worst_map_px = std::max(worst_map_px, (from_maps - u).norm());
          worst_exact_px =
              std::max(worst_exact_px, (*OriginalPixelOf(original_camera, rectified, *r, rect.range_m) - u).norm());
          ++checked;
        }
      }
      EXPECT_EQ(outside, 0) << c.name;
      EXPECT_LT(worst_map_px, 0.05) << c.name << (is_left ? " left" : " right");
      EXPECT_LT(worst_exact_px, 0.05) << c.name << (is_left ? " left" : " right");
      std::printf("remap %-26s %-5s worst %s px (maps, bilinear), %s px (exact), %d pixels\n", c.name.c_str(),
                  is_left ? "left" : "right", test::Sci(worst_map_px).c_str(), test::Sci(worst_exact_px).c_str(),
                  checked);
      RecordProperty(std::string("remap_residual_px ") + c.name + (is_left ? " left" : " right"),
                     test::Sci(worst_map_px));
    }
  }
}

TEST(LinearizeStereoPair, PointsOffTheSamplingRangeShowCahvoreParallaxOnly) {
  // A 2-D warp cannot follow CAHVORE's moving pupil for every depth: a point at distance d images
  // at map(rectified pixel) only up to the parallax of the pupil shift delta(theta) between d and
  // range_m, which scales as |1/d - 1/range_m|. CAHVOR and CAHV have a fixed centre: there the
  // warp is exact at every distance.
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    const CahvCamera original(c.left), rectified(rect.left);
    auto worst_at = [&](double distance_m) {
      double worst_px = 0;
      for (int i = 0; i <= 20; ++i) {
        for (int j = 0; j <= 20; ++j) {
          const Eigen::Vector2d u(c.left.width * (0.1 + 0.8 * j / 20.0) - 0.5,
                                  c.left.height * (0.1 + 0.8 * i / 20.0) - 0.5);
          const PixelRay ray = original.Ray(u);
          const auto r = rectified.Project(ray.origin + distance_m * ray.direction);
          EXPECT_TRUE(r.has_value());
          if (r) worst_px = std::max(worst_px, (*OriginalPixelOf(original, rect.left, *r, rect.range_m) - u).norm());
        }
      }
      return worst_px;
    };
    constexpr double kNearM = 0.5;
    const double near_px = worst_at(kNearM);
    auto parallax_scale = [&](double d) { return std::abs(1 / d - 1 / rect.range_m) / std::abs(1 / kNearM - 1 / rect.range_m); };
    std::printf("parallax %-26s range %.1f m: 0.5 m: %s px", c.name.c_str(), rect.range_m, test::Sci(near_px).c_str());
    for (double distance_m : {1.0, 2.0, 5.0, 30.0, 1000.0}) {
      const double worst_px = worst_at(distance_m);
      std::printf("  %.0f m: %s px", distance_m, test::Sci(worst_px).c_str());
      if (c.left.type == CahvModelType::kCahvor) {
        EXPECT_LT(worst_px, 1e-6) << c.name << " at " << distance_m;
      } else {
        EXPECT_NEAR(worst_px, near_px * parallax_scale(distance_m), 0.05 * near_px + 1e-6) << c.name << " at " << distance_m;
      }
    }
    std::printf("\n");
  }
}

// The rectified pixel whose remap shows original pixel u: the point of u's original ray at
// range_m from C, imaged by the rectified model (OriginalPixelOf's inverse).
std::optional<Eigen::Vector2d> RectifiedPixelShowing(const CahvCamera& original, const CahvCamera& rectified,
                                                     const Eigen::Vector2d& u, double range_m) {
  const PixelRay ray = original.Ray(u);
  const Eigen::Vector3d w = ray.origin - original.model().C;  // |w + s dir| = range_m, s > 0
  const double b = w.dot(ray.direction), c = w.squaredNorm() - range_m * range_m;
  const double s = -b + std::sqrt(b * b - c);
  return rectified.Project(ray.origin + s * ray.direction);
}

TEST(LinearizeStereoPair, RowsOfRealScenePointsInTheRemappedImages) {
  // What a stage sees: a 3-D point at distance d images at u_left, u_right in the original images
  // and, after cv::remap, at the rectified pixels that show u_left and u_right. Their rows agree
  // within 0.05 px at every distance: CAHVOR warps exactly, and the two eyes' CAHVORE pupil
  // parallax mostly cancels (same E, similar field angles; 0.03 px left for the MSL Hazcam).
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    const CahvCamera left(c.left), right(c.right), rect_left(rect.left), rect_right(rect.right);
    std::printf("remapped rows %-26s", c.name.c_str());
    for (double distance_m : {1.0, rect.range_m, 5.0, 30.0}) {
      std::mt19937_64 rng(3);
      std::uniform_real_distribution<double> u(0.1, 0.9);
      double worst_px = 0;
      for (int trial = 0; trial < 2000; ++trial) {
        const Eigen::Vector3d p = rect.left.C + distance_m * rect_left.Unproject({u(rng) * rect.left.width,
                                                                                 u(rng) * rect.left.height});
        const auto u_left = left.Project(p), u_right = right.Project(p);
        if (!u_left || !u_right || !Inside(c.right, *u_right, 0)) continue;
        const auto r_left = RectifiedPixelShowing(left, rect_left, *u_left, rect.range_m);
        const auto r_right = RectifiedPixelShowing(right, rect_right, *u_right, rect.range_m);
        ASSERT_TRUE(r_left && r_right);
        worst_px = std::max(worst_px, std::abs(r_left->y() - r_right->y()));
      }
      std::printf("  %.0f m: %s px", distance_m, test::Sci(worst_px).c_str());
      EXPECT_LT(worst_px, 0.05) << c.name << " at " << distance_m;
    }
    std::printf("\n");
  }
}

TEST(ToPinholeStereoRig, TriangulatesRectifiedCorrespondencesToThePoint) {
  for (const PairCase& c : Pairs()) {
    const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
    const StereoRig rig = ToPinholeStereoRig(rect, "hazcam", T_body_rover());
    EXPECT_EQ(rig.Validate(), "") << c.name;
    EXPECT_NEAR(rig.BaselineM(), (c.right.C - c.left.C).norm(), 1e-12);
    EXPECT_EQ(rig.left.distortion, (std::array<double, 5>{}));
    EXPECT_LT((rig.T_body_left.translation() - R_flu_frd() * c.left.C).norm(), 1e-12);
    const CahvCamera left(rect.left), right(rect.right);
    const Rigid3d T_reference_left = CameraFrameOf(rect.left);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.2, 0.8), distance(1, 20);
    double worst_m = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector3d p = rect.left.C + distance(rng) * left.Unproject({u(rng) * rect.left.width,
                                                                            u(rng) * rect.left.height});
      const auto pl = left.Project(p), pr = right.Project(p);
      ASSERT_TRUE(pl && pr);
      const auto point = Triangulate(rig, *pl, *pr);
      ASSERT_TRUE(point.has_value()) << c.name;
      worst_m = std::max(worst_m, (point->p_left - T_reference_left.inverse() * p).norm());
      // The pinhole model of the rig images the point where the rectified CAHV model does.
      EXPECT_LT((*PinholeCamera(rig.left).Project(T_reference_left.inverse() * p) - *pl).norm(), 1e-6);
    }
    EXPECT_LT(worst_m, 1e-6) << c.name;
  }
}

TEST(ToPinholeStereoRig, RemapsImagesWithCvRemap) {
  // An original image whose value is its own column: the remapped image shows map_x.
  const PairCase c = Pairs().front();
  const RectifiedCahvPair rect = LinearizeStereoPair(c.left, c.right, c.options);
  const RemapMaps maps = BuildRemapMaps(c.left, rect.left, rect.range_m);
  cv::Mat original(c.left.height, c.left.width, CV_32FC1);
  for (int y = 0; y < original.rows; ++y) {
    for (int x = 0; x < original.cols; ++x) original.at<float>(y, x) = static_cast<float>(x);
  }
  cv::Mat rectified;
  cv::remap(original, rectified, maps.map_x, maps.map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, -1);
  const int cx = rect.left.width / 2, cy = rect.left.height / 2;
  // cv::remap's INTER_LINEAR weighs the source pixels in steps of 1/32 px (INTER_BITS = 5).
  EXPECT_NEAR(rectified.at<float>(cy, cx), maps.map_x.at<float>(cy, cx), 1.0 / 32);
  EXPECT_GT(maps.map_x.at<float>(cy, cx), 0);
}

TEST(LinearizeStereoPair, BadInputIsAnInputError) {
  const CahvModel left = ModelOf(kMslNavcamLeft);
  const CahvModel right = RightEyeOf(left, 0.424, 0, 0);
  EXPECT_NO_THROW(LinearizeStereoPair(left, right));
  EXPECT_THROW(LinearizeStereoPair(right, left), InputError);  // swapped eyes
  EXPECT_THROW(LinearizeStereoPair(left, left), InputError);   // one centre
  CahvLinearizationOptions options;
  options.range_m = 0;
  EXPECT_THROW(LinearizeStereoPair(left, right, options), InputError);
  CahvModel broken = right;
  broken.A = Eigen::Vector3d::Zero();
  EXPECT_THROW(LinearizeStereoPair(left, broken), InputError);
}

TEST(CahvModelJson, RoundTripsEveryModelType) {
  for (const LabelledModel* labelled : {&kMerNavcam, &kMslNavcamLeft, &kMslHazcam}) {
    const CahvModel model = ModelOf(*labelled);
    const nlohmann::json j = CahvModelToJson(model);
    EXPECT_EQ(j.at("model"), labelled->type);
    EXPECT_EQ(j.at("width"), labelled->width);
    // Through text, as the manifest and camera_rigs hold it: every component exactly.
    const CahvModel back = CahvModelFromJson(nlohmann::json::parse(j.dump()));
    EXPECT_EQ(CahvModelToJson(back), j) << labelled->product_id;
    EXPECT_EQ(back.C, model.C);
    EXPECT_EQ(back.E, model.E);
    EXPECT_EQ(back.linearity, model.linearity);
    EXPECT_EQ(back.cahvore_type, model.cahvore_type);
  }
}

TEST(CahvModelJson, RefusesMalformedModelsNamingTheKey) {
  const nlohmann::json good = CahvModelToJson(ModelOf(kMslNavcamLeft));
  auto message_of = [](const nlohmann::json& j) -> std::string {
    try {
      CahvModelFromJson(j);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  };
  nlohmann::json missing = good;
  missing.erase("A");
  EXPECT_NE(message_of(missing).find("vector A is missing"), std::string::npos) << message_of(missing);
  nlohmann::json short_r = good;
  short_r["R"] = {0.0, 0.1};
  EXPECT_NE(message_of(short_r).find("R has 2 components"), std::string::npos) << message_of(short_r);
  nlohmann::json unknown = good;
  unknown["Q"] = {1, 2, 3};
  EXPECT_NE(message_of(unknown).find("unexpected vector Q"), std::string::npos) << message_of(unknown);
  nlohmann::json text = good;
  text["H"] = {"a", 0, 0};
  EXPECT_NE(message_of(text).find("H must hold finite numbers"), std::string::npos) << message_of(text);
  nlohmann::json no_size = good;
  no_size.erase("width");
  EXPECT_NE(message_of(no_size).find("'width'"), std::string::npos) << message_of(no_size);
  nlohmann::json type = good;
  type["model"] = "CAHVX";
  EXPECT_NE(message_of(type).find("unknown camera model type"), std::string::npos) << message_of(type);
}

// A body-frame CAHVOR pair (MSL's Navcam left model, its right eye 42.4 cm along H' with a toe-in):
// the rig the stages run on is the rectified pinhole pair, and a bright dot at a point's pixel in
// each original image lands, after StereoRectifier, where that pinhole pair images the point.
TEST(CahvStereoRig, RectifierWarpsAPointToWhereThePinholePairImagesIt) {
  const CahvModel left = ModelOf(kMslNavcamLeft);
  const CahvModel right = RightEyeOf(left, 0.424, 0.8, 0.3);
  const StereoRig rig = CahvStereoRig("navcam", left, right);
  ASSERT_TRUE(rig.Validate().empty()) << rig.Validate();
  ASSERT_TRUE(rig.left_model && rig.right_model);
  EXPECT_NEAR(rig.BaselineM(), 0.424, 1e-5);  // the labelled H' is unit to about 1e-5
  const StereoRectifier rectifier(rig);
  ASSERT_TRUE(rectifier.warps());
  // A point 3 m along the left axis, off centre.
  const CahvInternals in = InternalsOf(left);
  const Eigen::Vector3d p_body = left.C + 3.0 * left.A + 0.4 * in.H_prime - 0.3 * in.V_prime;
  const PinholeCamera pinhole_left(rig.left), pinhole_right(rig.right);
  const Eigen::Vector3d p_left = rig.T_body_left.inverse() * p_body;
  const Eigen::Vector2d expected_left = *pinhole_left.Project(p_left);
  const Eigen::Vector2d expected_right = *pinhole_right.Project(rig.T_right_left * p_left);
  EXPECT_NEAR(expected_left.y(), expected_right.y(), 1e-6) << "rectified rows";
  auto dot_at = [](const CahvModel& model, const Eigen::Vector3d& p) {
    const Eigen::Vector2d pixel = *CahvCamera(model).Project(p);
    cv::Mat image(model.height, model.width, CV_8UC1, cv::Scalar(0));
    cv::circle(image, cv::Point(cvRound(pixel.x() * 16), cvRound(pixel.y() * 16)), 3 * 16, cv::Scalar(255), cv::FILLED,
               cv::LINE_AA, 4);
    cv::GaussianBlur(image, image, cv::Size(0, 0), 1.5);
    return image;
  };
  auto centroid = [](const cv::Mat& image) {
    const cv::Moments m = cv::moments(image);
    return Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  };
  const Eigen::Vector2d got_left = centroid(rectifier.Left(dot_at(left, p_body)));
  const Eigen::Vector2d got_right = centroid(rectifier.Right(dot_at(right, p_body)));
  // The dot is a few pixels wide and the warp bends it slightly: 0.1 px holds its centroid.
  EXPECT_LT((got_left - expected_left).norm(), 0.1) << got_left.transpose() << " vs " << expected_left.transpose();
  EXPECT_LT((got_right - expected_right).norm(), 0.1) << got_right.transpose() << " vs " << expected_right.transpose();
}

TEST(CahvStereoRig, PinholeRigsPassThroughAndMismatchedSizesAreRefused) {
  StereoRig pinhole;
  pinhole.left = pinhole.right = PinholeIntrinsics{64, 48, 50, 50, 31.5, 23.5, {}};
  pinhole.T_right_left.translation() = Eigen::Vector3d(-0.1, 0, 0);
  const StereoRectifier rectifier(pinhole);
  EXPECT_FALSE(rectifier.warps());
  const cv::Mat image(48, 64, CV_8UC1, cv::Scalar(7));
  EXPECT_EQ(rectifier.Left(image).data, image.data) << "a pinhole rig's images are not copied";

  const CahvModel left = ModelOf(kMslNavcamLeft);
  CahvModel right = RightEyeOf(left, 0.424, 0, 0);
  right.width = 512;
  EXPECT_THROW(CahvStereoRig("navcam", left, right), InputError);
}

}  // namespace
}  // namespace rovernav
