// Bounds the parsers keep on numbers from files, found while writing the fuzz targets of tests/fuzz
// (docs/development.md, "Fuzzing"): a count or size too large for an int, not whole, or not
// finite is refused with one line naming the file, never cast (casting 1e300 to int is undefined),
// and an image too large for rovernav is refused before any stride or offset is computed from it.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/test_traverse.h"
#include "core/error.h"
#include "core/file_util.h"
#include "io/kitti_sequence.h"
#include "io/pds_product.h"
#include "io/synthetic_pds.h"
#include "io/traverse_manifest.h"
#include "io/vicar_label.h"

namespace rovernav::io {
namespace {

namespace fs = std::filesystem;

// The InputError's message of `read()`, or "" when it read.
template <typename Read>
std::string RefusalOf(Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void Replace(std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
}

class ParserBoundsTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeScratchDir("parser_bounds_test"); }
  void TearDown() override { fs::remove_all(dir_); }

  // A synthetic attached-label PDS3 product whose label text has `from` replaced by `to`.
  fs::path Pds3With(const std::string& from, const std::string& to) {
    const fs::path path = dir_ / "p.IMG";
    testing::WriteSyntheticPds3(path, testing::SyntheticProduct{});
    std::string bytes = ReadFileText(path);
    Replace(bytes, from, to);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    return path;
  }
  fs::path VicarWith(const std::string& from, const std::string& to) {
    const fs::path path = dir_ / "v.vic";
    testing::WriteSyntheticVicar(path, testing::SyntheticProduct{}, 0, 0);
    std::string bytes = ReadFileText(path);
    Replace(bytes, from, to);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    return path;
  }

  fs::path dir_;
};

TEST_F(ParserBoundsTest, Pds3CountsThatNoIntHoldsAreRefused) {
  for (const auto& [from, to, said] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"LINES = 48", "LINES = 1e300", "IMAGE LINES"},
           {"LINE_SAMPLES = 64", "LINE_SAMPLES = 4294967360", "IMAGE LINE_SAMPLES"},
           {"SAMPLE_BITS = 16", "SAMPLE_BITS = 16.5", "IMAGE SAMPLE_BITS"},
           {"PLANET_DAY_NUMBER = 12", "PLANET_DAY_NUMBER = -1e300", "PLANET_DAY_NUMBER"},
           {"ROVER_MOTION_COUNTER = (3,", "ROVER_MOTION_COUNTER = (3e20,", "ROVER_MOTION_COUNTER's site"}}) {
    const fs::path path = Pds3With(from, to);
    const std::string error = RefusalOf([&] { ReadMissionProduct(path); });
    EXPECT_NE(error.find(path.string() + ": " + said), std::string::npos) << to << ": " << error;
    EXPECT_NE(error.find("is not a whole number"), std::string::npos) << to << ": " << error;
  }
}

TEST_F(ParserBoundsTest, Pds3ImagesLargerThanRovernavReadsAreRefused) {
  fs::path path = Pds3With("LINES = 48\r\n  LINE_SAMPLES = 64", "LINES = 30000\r\n  LINE_SAMPLES = 30000");
  std::string error = RefusalOf([&] { ReadMissionProduct(path); });
  EXPECT_NE(error.find(path.string() + ": image of 30000x30000 samples and 1 bands is larger than rovernav reads"),
            std::string::npos) << error;
  path = Pds3With("BANDS = 1", "BANDS = 2000000000");
  error = RefusalOf([&] { ReadMissionProduct(path); });
  EXPECT_NE(error.find("is larger than rovernav reads"), std::string::npos) << error;
}

TEST_F(ParserBoundsTest, Pds3PointersPastAnyFileAreRefusedBeforeTheyAreCast) {
  for (const std::string pointer : {"^IMAGE = 1e300", "^IMAGE = 4503599627370496"}) {  // records of 512
    const fs::path path = Pds3With("^IMAGE = 4", pointer);
    const std::string error = RefusalOf([&] { ReadMissionProduct(path); });
    EXPECT_NE(error.find(path.string() + ": ^IMAGE offset"), std::string::npos) << pointer << ": " << error;
    EXPECT_NE(error.find("is past any file's end"), std::string::npos) << pointer << ": " << error;
  }
}

TEST_F(ParserBoundsTest, VicarCountsBeyondAnIntAreRefusedNotWrapped) {
  // NL=4294967344 read as an int was 48: the product read as a valid 64 x 48 image.
  const fs::path path = VicarWith("NL=48", "NL=4294967344");
  const std::string error = RefusalOf([&] { ReadMissionProduct(path); });
  EXPECT_NE(error.find(path.string() + ": VICAR label's NL=4294967344 is out of range"), std::string::npos) << error;
  const std::string bytes = ReadFileText(path);
  const std::string error2 = RefusalOf([&] {
    ParseVicarLabel({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()}, "v.vic");
  });
  EXPECT_NE(error2.find("v.vic: VICAR label's NL=4294967344 is out of range"), std::string::npos) << error2;
}

TEST_F(ParserBoundsTest, VicarRecordsAndImagesLargerThanRovernavReadsAreRefused) {
  fs::path path = VicarWith("RECSIZE=128", "RECSIZE=9223372036854775807");
  std::string error = RefusalOf([&] { ReadMissionProduct(path); });
  EXPECT_NE(error.find(path.string() + ": VICAR RECSIZE 9223372036854775807 is larger than 2^31"), std::string::npos)
      << error;
  path = VicarWith("NL=48  NS=64", "NL=20000  NS=20000");
  error = RefusalOf([&] { ReadMissionProduct(path); });
  EXPECT_NE(error.find(path.string() + ": image of 20000x20000 samples"), std::string::npos) << error;
}

TEST_F(ParserBoundsTest, RawJsonCountsThatNoIntHoldsAreRefused) {
  ASSERT_TRUE(cv::imwrite((dir_ / "NLB_1.png").string(), cv::Mat(3, 4, CV_8U, cv::Scalar(90))));
  const nlohmann::json valid = {
      {"imageid", "NLB_1"}, {"sol", 1234}, {"site", 79}, {"drive", 1442}, {"sclk", 712345678.5},
      {"instrument", "NAV_LEFT_B"}, {"camera_model_type", "CAHV"},
      {"camera_model_component_list", "(1,0,0);(0,0,1);(-1000,0,300);(0,-1000,300)"},
      {"link", "https://mars.nasa.gov/msl-raw-images/NLB_1.png"}};
  const fs::path path = dir_ / "NLB_1-metadata.json";
  std::ofstream(path) << valid.dump();
  ASSERT_EQ(ReadMissionProduct(path).sol, 1234);
  for (const char* key : {"sol", "site", "drive"}) {
    for (const double bad : {1e10, -3e9, 2.5}) {
      nlohmann::json meta = valid;
      meta[key] = bad;
      std::ofstream(path, std::ios::trunc) << meta.dump();
      const std::string error = RefusalOf([&] { ReadMissionProduct(path); });
      EXPECT_NE(error.find(path.string() + ": metadata \"" + key + "\""), std::string::npos) << bad << ": " << error;
      EXPECT_NE(error.find("is not a whole number"), std::string::npos) << bad << ": " << error;
    }
  }
}

TEST_F(ParserBoundsTest, ManifestSizesAndSolsThatNoIntHoldsAreRefused) {
  testing::WriteTestTraverse(dir_ / "t");
  const fs::path manifest = dir_ / "t" / "traverse.json";
  const nlohmann::json valid = nlohmann::json::parse(ReadFileText(manifest));
  struct Case {
    nlohmann::json::json_pointer where;
    double value;
    std::string said;
  };
  for (const Case& c : std::vector<Case>{{"/rigs/0/left/width"_json_pointer, 1e300, "rigs[0].left.width"},
                                         {"/rigs/0/right/height"_json_pointer, -1e300, "rigs[0].right.height"},
                                         {"/rigs/0/left/width"_json_pointer, 64.5, "rigs[0].left.width"},
                                         {"/frames/1/sol"_json_pointer, 1e300, "frames[1].sol"}}) {
    nlohmann::json edited = valid;
    edited[c.where] = c.value;
    std::ofstream(manifest, std::ios::trunc) << edited.dump();
    const std::string error = RefusalOf([&] { ReadTraverseManifest(dir_ / "t"); });
    EXPECT_NE(error.find(manifest.string() + ": " + c.said + ": expected a whole number of at most 2^31"),
              std::string::npos) << c.value << ": " << error;
  }
}

// A number beyond a double ("298.2E7223563", found by fuzz_manifest) is nlohmann's out_of_range,
// not a parse_error: refused like any malformed manifest, naming the file.
TEST_F(ParserBoundsTest, ManifestNumbersBeyondADoubleAreRefusedNamingTheFile) {
  testing::WriteTestTraverse(dir_ / "t");
  const fs::path manifest = dir_ / "t" / "traverse.json";
  std::string text = ReadFileText(manifest);
  const std::size_t at = text.find("\"a_m\"");
  ASSERT_NE(at, std::string::npos);
  const std::size_t value = text.find(':', at) + 1, end = text.find_first_of(",}", value);
  text.replace(value, end - value, " 298.2E7223563");
  std::ofstream(manifest, std::ios::trunc) << text;
  std::string error;
  EXPECT_NO_FATAL_FAILURE(error = RefusalOf([&] { ReadTraverseManifest(dir_ / "t"); }));
  EXPECT_NE(error.find(manifest.string() + ": not valid JSON"), std::string::npos) << error;
}

class KittiBoundsTest : public ParserBoundsTest {
 protected:
  void SetUp() override {
    ParserBoundsTest::SetUp();
    for (const char* eye : {"image_0", "image_1"}) {
      fs::create_directories(dir_ / eye);
      ASSERT_TRUE(cv::imwrite((dir_ / eye / "000000.png").string(), cv::Mat(3, 4, CV_8U, cv::Scalar(90))));
    }
    Write("calib.txt", "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\n"
                       "P1: 718.856 0 607.1928 -386.1448 0 718.856 185.2157 0 0 0 1 0\n");
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name, std::ios::trunc) << text; }
  std::string Refusal() {
    return RefusalOf([&] { LoadKittiSequence(dir_.string()); });
  }
};

TEST_F(KittiBoundsTest, AValidSequenceReads) {
  Write("poses.txt", "1 0 0 0.5 0 1 0 0 0 0 1 2\n");
  const KittiSequence sequence = LoadKittiSequence(dir_.string());
  ASSERT_EQ(sequence.T_first_left_truth.size(), 1u);
  EXPECT_DOUBLE_EQ(sequence.T_first_left_truth[0].translation().z(), 2.0);
}

TEST_F(KittiBoundsTest, NumbersThatAreNotWhollyFiniteNumbersAreRefused) {
  // stod read "0.5x" as 0.5, and "nan" and "inf" as numbers: a NaN pose was accepted as truth.
  for (const std::string word : {"nan", "inf", "-inf", "0.5x", "1e999"}) {
    Write("poses.txt", "1 0 0 " + word + " 0 1 0 0 0 0 1 2\n");
    const std::string error = Refusal();
    EXPECT_NE(error.find((dir_ / "poses.txt").string() + ": not a finite number: '" + word + "'"), std::string::npos)
        << word << ": " << error;
  }
  Write("calib.txt", "P0: 718.856 0 607.1928 0 0 718.856 185.2157 0 0 0 1 0\nP1: nan 0 607 -386 0 718 185 0 0 0 1 0\n");
  EXPECT_NE(Refusal().find((dir_ / "calib.txt").string() + ": not a finite number: 'nan'"), std::string::npos);
}

TEST_F(KittiBoundsTest, APoseWhoseMatrixIsNoRotationIsRefused) {
  // A zero matrix normalised to a quaternion gave a NaN pose.
  Write("poses.txt", "0 0 0 1 0 0 0 2 0 0 0 3\n");
  EXPECT_NE(Refusal().find((dir_ / "poses.txt").string() + ": pose 0 is not a rotation and translation"),
            std::string::npos) << Refusal();
  Write("poses.txt", "-1 0 0 1 0 1 0 2 0 0 1 3\n");  // a reflection
  EXPECT_NE(Refusal().find("pose 0 is not a rotation and translation"), std::string::npos) << Refusal();
}

}  // namespace
}  // namespace rovernav::io
