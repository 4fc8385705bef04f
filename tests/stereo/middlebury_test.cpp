// PFM reading, Middlebury scene loading and scoring, and `rovernav eval stereo` end to end.
#include "stereo/middlebury.h"

#include <gtest/gtest.h>

#include <tuple>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sys/wait.h>
#include <unistd.h>

#include "core/error.h"
#include "core/file_util.h"

namespace rovernav::stereo {
namespace {

namespace fs = std::filesystem;

fs::path ScratchDir(const std::string& name) {
  // The pid keeps concurrent test processes (ctest -j) apart.
  const fs::path dir = fs::temp_directory_path() / ("rovernav_stereo_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

const fs::path kScenes = fs::path(ROVERNAV_SHARED_DATA) / "middlebury-eval3-q";

TEST(Pfm, RoundTripKeepsValuesRowOrderAndInfinity) {
  cv::Mat image(3, 4, CV_32F);
  for (int i = 0; i < 12; ++i) image.at<float>(i / 4, i % 4) = 0.5f * i - 1.f;
  image.at<float>(2, 3) = std::numeric_limits<float>::infinity();
  const fs::path path = ScratchDir("pfm") / "a.pfm";
  WritePfm(path, image);
  const cv::Mat back = ReadPfm(path);
  ASSERT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back(cv::Rect(0, 0, 3, 3)), image(cv::Rect(0, 0, 3, 3)), cv::NORM_INF), 0.0);
  EXPECT_TRUE(std::isinf(back.at<float>(2, 3)));
  // The first stored row is the bottom one.
  const std::vector<std::uint8_t> bytes = ReadFileBytes(path);
  float first;
  std::memcpy(&first, bytes.data() + std::string("Pf\n4 3\n-1\n").size(), 4);
  EXPECT_EQ(first, image.at<float>(2, 0));
}

TEST(Pfm, ReadsBigEndianFiles) {
  std::string bytes = "Pf\n2 1\n1.0\n";
  for (const float v : {1.5f, -2.25f}) {
    std::uint8_t b[4];
    std::memcpy(b, &v, 4);
    for (int i = 3; i >= 0; --i) bytes += static_cast<char>(b[i]);
  }
  const fs::path path = ScratchDir("pfm_be") / "be.pfm";
  WriteBytes(path, bytes);
  const cv::Mat image = ReadPfm(path);
  EXPECT_EQ(image.at<float>(0, 0), 1.5f);
  EXPECT_EQ(image.at<float>(0, 1), -2.25f);
}

TEST(Pfm, ErrorsNameTheFile) {
  const fs::path dir = ScratchDir("pfm_bad");
  const auto expect_error = [](const fs::path& path, const std::string& what) {
    try {
      ReadPfm(path);
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path.filename().string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error(dir / "missing.pfm", "missing.pfm");
  WriteBytes(dir / "colour.pfm", "PF\n1 1\n-1\n" + std::string(12, '\0'));
  expect_error(dir / "colour.pfm", "not a grey PFM");
  WriteBytes(dir / "short.pfm", "Pf\n4 4\n-1\n" + std::string(20, '\0'));
  expect_error(dir / "short.pfm", "truncated");
  WriteBytes(dir / "garbled.pfm", "Pf\nfour 4\n-1\n");
  expect_error(dir / "garbled.pfm", "garbled");
  WriteBytes(dir / "zero.pfm", "Pf\n0 4\n-1\n");
  expect_error(dir / "zero.pfm", "invalid size");
}

TEST(MiddleburyCalib, ParsesIrregularSpacing) {
  const std::string text =
      "cam0=[ 999.421 0 294.182 ; 0 999.421 252.932 ; 0 0 1 ] \ncam1=[999.421 0 326.96; 0 999.421 252.932; 0 0 1]\n"
      " doffs= 32.778 \nbaseline=193.001\n width= 714\nheight= 497\n ndisp= 70 \nisint=0\n";
  const MiddleburyCalib calib = ParseMiddleburyCalib(text, "calib.txt");
  EXPECT_DOUBLE_EQ(calib.K0(0, 0), 999.421);
  EXPECT_DOUBLE_EQ(calib.K1(0, 2), 326.96);
  EXPECT_DOUBLE_EQ(calib.doffs_px, 32.778);
  EXPECT_DOUBLE_EQ(calib.baseline_mm, 193.001);
  EXPECT_EQ(calib.width, 714);
  EXPECT_EQ(calib.ndisp, 70);
  EXPECT_THROW(ParseMiddleburyCalib("cam0=[1 0 0; 0 1 0; 0 0 1]\n", "x/calib.txt"), InputError);
  try {
    ParseMiddleburyCalib(text.substr(0, text.find("ndisp")), "scene/calib.txt");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scene/calib.txt: missing 'ndisp='"), std::string::npos) << e.what();
  }
}

// Found while writing tests/fuzz/fuzz_middlebury: "1e999" escaped as std::out_of_range (not an InputError
// naming the file), and a size of 1e300 was cast to int (undefined).
TEST(MiddleburyCalib, NumbersOutOfRangeNameTheFile) {
  const std::string valid = "cam0=[999.4 0 294.1; 0 999.4 252.9; 0 0 1]\ncam1=[999.4 0 326.9; 0 999.4 252.9; 0 0 1]\n"
                            "doffs=32.7\nbaseline=193.0\nwidth=714\nheight=497\nndisp=70\n";
  ASSERT_EQ(ParseMiddleburyCalib(valid, "scene/calib.txt").ndisp, 70);
  for (const auto& [from, to, said] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"baseline=193.0", "baseline=1e999", "'baseline' is not a number"},
           {"width=714", "width=1e300", "'width' must be a whole number of at most 100000"},
           {"height=497", "height=-4e9", "'height' must be a whole number of at most 100000"},
           {"ndisp=70", "ndisp=70.5", "'ndisp' must be a whole number"}}) {
    std::string text = valid;
    text.replace(text.find(from), from.size(), to);
    try {
      ParseMiddleburyCalib(text, "scene/calib.txt");
      ADD_FAILURE() << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scene/calib.txt: " + said), std::string::npos) << e.what();
    }
  }
}

TEST(MiddleburyScore, CountsMissingAsBadAndSkipsOccluded) {
  cv::Mat gt(1, 5, CV_32F, cv::Scalar(10.f)), mask(1, 5, CV_8U, cv::Scalar(255));
  gt.at<float>(0, 4) = std::numeric_limits<float>::infinity();  // unknown: not scored
  mask.at<std::uint8_t>(0, 3) = 128;                            // occluded: not scored
  cv::Mat d = (cv::Mat_<float>(1, 5) << 10.5f, 13.f, std::numeric_limits<float>::quiet_NaN(), 0.f, 10.f);
  const DisparityScores s = ScoreDisparity(d, gt, mask);
  EXPECT_NEAR(s.bad2_pct, 200.0 / 3, 1e-9);  // 13 is off by 3, NaN is missing
  EXPECT_NEAR(s.avgerr_px, (0.5 + 3.0) / 2, 1e-9);
  EXPECT_NEAR(s.density, 2.0 / 3, 1e-9);
}

TEST(Middlebury, SweepBeatsSgbmOnAdirondack) {
  const fs::path scene = kScenes / "Adirondack";
  if (!fs::exists(scene)) GTEST_SKIP() << "Middlebury data absent: " << scene;
  const MiddleburyEvaluation ev = EvaluateMiddlebury(scene, 1);
  EXPECT_EQ(ev.num_disparities, 80);
  EXPECT_TRUE(ev.workload.rectified_fast_path);
  EXPECT_LT(ev.ours.bad2_pct, ev.sgbm.bad2_pct);
  EXPECT_LT(ev.ours.bad2_pct, 10.0);
  EXPECT_GT(ev.sgbm.bad2_pct, 10.0);
  EXPECT_GT(ev.ours.density, 0.95);
}

// Runs the binary; returns its exit code with stdout and stderr captured.
int RunCli(const std::string& args, std::string* out, std::string* err) {
  const fs::path dir = ScratchDir("cli_out");
  const std::string command = std::string(ROVERNAV_BINARY) + " " + args + " >" + (dir / "out").string() + " 2>" +
                              (dir / "err").string();
  const int status = std::system(command.c_str());
  *out = ReadFileText(dir / "out");
  *err = ReadFileText(dir / "err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EvalStereoCli, ReportsBothMethodsAsJson) {
  const fs::path scene = kScenes / "Teddy";
  if (!fs::exists(scene)) GTEST_SKIP() << "Middlebury data absent: " << scene;
  if (!fs::exists(ROVERNAV_BINARY)) GTEST_SKIP() << "rovernav not built: " << ROVERNAV_BINARY;
  std::string out, err;
  ASSERT_EQ(RunCli("eval stereo --middlebury " + scene.string() + " --json --repeats 1", &out, &err), 0) << err;
  const nlohmann::json j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("scene"), "Teddy");
  for (const char* method : {"ours", "sgbm"}) {
    for (const char* key : {"bad2", "avgerr", "density", "time_s"}) EXPECT_TRUE(j.at(method).contains(key)) << key;
  }
  EXPECT_LT(j["ours"]["bad2"].get<double>(), j["sgbm"]["bad2"].get<double>());
  EXPECT_GT(j["time_ratio"].get<double>(), 0.0);
  ASSERT_EQ(RunCli("eval stereo --middlebury " + scene.string() + " --repeats 1", &out, &err), 0) << err;
  EXPECT_NE(out.find("time_ratio"), std::string::npos) << out;
}

TEST(EvalStereoCli, MissingOrGarbledFilesExitOneNamingTheFile) {
  const fs::path scene = kScenes / "Teddy";
  if (!fs::exists(scene)) GTEST_SKIP() << "Middlebury data absent: " << scene;
  if (!fs::exists(ROVERNAV_BINARY)) GTEST_SKIP() << "rovernav not built: " << ROVERNAV_BINARY;
  // A scene folder of links to the real files, then one file removed or replaced at a time.
  const auto make_scene = [&](const std::string& name) {
    const fs::path dir = ScratchDir(name);
    for (const char* file : {"im0.png", "im1.png", "disp0GT.pfm", "mask0nocc.png", "calib.txt"}) {
      fs::create_symlink(scene / file, dir / file);
    }
    return dir;
  };
  std::string out, err;
  fs::path dir = make_scene("cli_missing");
  fs::remove(dir / "disp0GT.pfm");
  EXPECT_EQ(RunCli("eval stereo --middlebury " + dir.string(), &out, &err), 1);
  EXPECT_NE(err.find("disp0GT.pfm"), std::string::npos) << err;

  dir = make_scene("cli_garbled_calib");
  fs::remove(dir / "calib.txt");
  WriteBytes(dir / "calib.txt", "cam0=[ garbage ]\n");
  EXPECT_EQ(RunCli("eval stereo --middlebury " + dir.string(), &out, &err), 1);
  EXPECT_NE(err.find("calib.txt"), std::string::npos) << err;

  dir = make_scene("cli_garbled_image");
  fs::remove(dir / "im1.png");
  WriteBytes(dir / "im1.png", "not a png");
  EXPECT_EQ(RunCli("eval stereo --middlebury " + dir.string(), &out, &err), 1);
  EXPECT_NE(err.find("im1.png"), std::string::npos) << err;

  EXPECT_EQ(RunCli("eval stereo --middlebury " + (dir / "nowhere").string(), &out, &err), 1);
  EXPECT_NE(err.find("nowhere"), std::string::npos) << err;
  EXPECT_EQ(RunCli("eval stereo", &out, &err), 2);  // --middlebury is required
}

}  // namespace
}  // namespace rovernav::stereo
