// PDS3 (ODL), VICAR and PDS4 (XML) labels and mission products: syntax, layouts of 8/16-bit
// MSB/LSB samples, binary headers and line prefixes, and the one-line errors of bad products.
#include <gtest/gtest.h>

#include <fstream>

#include "common/test_traverse.h"
#include "core/error.h"
#include "core/file_util.h"
#include "io/pds4_label.h"
#include "io/pds_label.h"
#include "io/pds_product.h"
#include "io/synthetic_pds.h"
#include "io/vicar_label.h"

namespace rovernav::io {
namespace {

namespace fs = std::filesystem;
using testing::SyntheticProduct;

std::string ErrorOf(const fs::path& path) {
  try {
    ReadMissionProduct(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

class PdsProductTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeScratchDir("pds_product_test"); }
  void TearDown() override { fs::remove_all(dir_); }

  // Every sample of the product's first band equals the pattern it was written with.
  static void ExpectPattern(const MissionProduct& product, const SyntheticProduct& p) {
    const cv::Mat pixels = ReadProductPixels(ReadFileBytes(product.image_path), *product.layout, "test");
    ASSERT_EQ(pixels.cols, p.width);
    ASSERT_EQ(pixels.rows, p.height);
    ASSERT_EQ(pixels.depth(), p.sample_bits == 8 ? CV_8U : CV_16U);
    int wrong = 0;
    for (int y = 0; y < p.height; ++y) {
      for (int x = 0; x < p.width; ++x) {
        const int v = p.sample_bits == 8 ? pixels.at<std::uint8_t>(y, x) : pixels.at<std::uint16_t>(y, x);
        wrong += v != testing::SyntheticSample(p, x, y);
      }
    }
    EXPECT_EQ(wrong, 0);
  }

  fs::path dir_;
};

TEST(OdlLabel, ReadsGroupsSequencesUnitsQuotesAndComments) {
  const std::string text =
      "PDS_VERSION_ID = PDS3\r\n/* a comment */\r\nMSL:ACTIVE_FLIGHT_STRING_ID = B\r\n"
      "PRODUCER = \"MULTIMISSION INSTRUMENT PROCESSING \r\n   LAB\"\r\n"
      "^IMAGE = (\"X.IMG\"\r\n   ,23)\r\nANGLE = (4.73721 <rad>,0.769993 <rad>)\r\nMASK = 2#0000111111111111#\r\n"
      "GROUP = G\r\n  NAMES = (\"C\",\"A\")\r\n  EMPTY = ()\r\nEND_GROUP = G\r\n"
      "OBJECT = IMAGE\r\n  LINES = 1024\r\nEND_OBJECT\r\nEND\r\n   padding";
  const OdlLabel label = ParseOdl(text, "t.lbl");
  EXPECT_EQ(label.root.Find("MSL:ACTIVE_FLIGHT_STRING_ID")->text, "B");
  EXPECT_EQ(label.root.Find("PRODUCER")->text, "MULTIMISSION INSTRUMENT PROCESSING \r\n   LAB");
  const OdlValue* pointer = label.root.Find("^IMAGE");
  ASSERT_TRUE(pointer->is_sequence);
  EXPECT_TRUE(pointer->items[0].quoted);
  EXPECT_EQ(pointer->items[0].text, "X.IMG");
  EXPECT_EQ(pointer->items[1].Number("t"), 23);
  const OdlValue* angle = label.root.Find("ANGLE");
  EXPECT_EQ(angle->items[1].unit, "rad");
  EXPECT_DOUBLE_EQ(angle->Numbers("t")[0], 4.73721);
  EXPECT_EQ(label.root.Find("MASK")->Number("t"), 4095);
  EXPECT_EQ(label.root.FindBlock("G")->Find("NAMES")->items[1].text, "A");
  EXPECT_TRUE(label.root.FindBlock("G")->Find("EMPTY")->items.empty());
  EXPECT_EQ(label.root.FindBlock("IMAGE")->kind, "OBJECT");
  EXPECT_EQ(label.end_offset_bytes, text.find("   padding"));
}

TEST(OdlLabel, MalformedLabelsNameTheFileAndLine) {
  // The last: brackets nested far deeper than any label's, refused rather than overflowing the stack.
  const std::string deep = "A = " + std::string(100000, '(') + "1" + std::string(100000, ')') + "\r\nEND\r\n";
  const std::string bad[] = {"A = 1\r\nB = (1, 2\r\nEND\r\n", "A = 1\r\nGROUP = G\r\nEND\r\n", "A = \"open\r\nEND\r\n",
                             "A = 1\r\n= 2\r\nEND\r\n", "A = 1\r\n", deep};
  for (const std::string& text : bad) {
    try {
      ParseOdl(text, "bad.lbl");
      ADD_FAILURE() << "parsed: " << text.substr(0, 80);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.lbl: label does not parse: line "), std::string::npos) << e.what();
    }
  }
}

TEST(VicarLabel, ReadsSystemKeysPropertiesAndQuotes) {
  const std::string text = "LBLSIZE=200  FORMAT='HALF'  NL=2  NS=3  RECSIZE=6  NBB=0  NLB=0  INTFMT='HIGH'  "
                           "PROPERTY='IDENTIFICATION'  NOTE='it''s'  LIST=(1,2)";
  std::vector<std::uint8_t> bytes(text.begin(), text.end());
  bytes.resize(200 + 12, ' ');
  const VicarLabel label = ParseVicarLabel(bytes, "v.vic");
  EXPECT_EQ(label.label_size_bytes, 200);
  EXPECT_EQ(label.format, "HALF");
  EXPECT_EQ(label.int_format, "HIGH");
  EXPECT_EQ(label.lines, 2);
  EXPECT_EQ(label.samples, 3);
  EXPECT_EQ(label.Find("NOTE"), "it's");
  EXPECT_EQ(label.Find("LIST"), "(1,2)");
  EXPECT_EQ(label.items.back().section, "IDENTIFICATION");
  const std::vector<std::uint8_t> short_file(bytes.begin(), bytes.begin() + 100);
  EXPECT_THROW(ParseVicarLabel(short_file, "v.vic"), InputError);  // LBLSIZE past the end
}

TEST_F(PdsProductTest, ReadsAttachedLabelsOf8And16BitMsbAndLsbSamples) {
  for (int bits : {8, 16}) {
    for (bool msb : {true, false}) {
      for (bool in_bytes : {false, true}) {
        SyntheticProduct p;
        p.sample_bits = bits;
        p.msb = msb;
        p.pointer_in_bytes = in_bytes;
        const fs::path path = dir_ / (std::string(msb ? "msb" : "lsb") + std::string(in_bytes ? "_bytes_" : "_records_") +
                                      std::to_string(bits) + ".IMG");
        testing::WriteSyntheticPds3(path, p);
        const MissionProduct product = ReadMissionProduct(path);
        SCOPED_TRACE(path.string());
        EXPECT_EQ(product.kind, ProductKind::kPds3);
        EXPECT_EQ(product.layout->msb_first, msb);
        EXPECT_EQ(product.layout->offset_bytes % p.record_bytes, 0u);
        ExpectPattern(product, p);
      }
    }
  }
}

TEST_F(PdsProductTest, ReadsTheMetadataAndTheModelAsLabelled) {
  SyntheticProduct p;
  p.model_type = "CAHVORE";
  p.instrument = "RHAZ_RIGHT_A";
  p.frame_id = "RIGHT";
  testing::WriteSyntheticPds3(dir_ / "r.IMG", p);
  const MissionProduct product = ReadMissionProduct(dir_ / "r.IMG");
  EXPECT_EQ(product.mission, "MSL");
  EXPECT_EQ(product.camera, "RHAZ_A");
  EXPECT_EQ(product.eye, "right");
  EXPECT_EQ(product.sclk, p.sclk);
  EXPECT_DOUBLE_EQ(product.sclk_s, 500000000.25);
  EXPECT_EQ(product.sol, p.sol);
  EXPECT_EQ(product.site_index, p.site);
  EXPECT_EQ(product.drive_index, p.drive);
  EXPECT_EQ(product.model.type, "CAHVORE");
  EXPECT_EQ(product.model.C, Eigen::Vector3d(1.01824, 0.66285, -1.84556));
  EXPECT_EQ(*product.model.E, Eigen::Vector3d(0.002847, 0.001342, 0.00022));
  EXPECT_EQ(*product.model.T, 3);
  EXPECT_EQ(*product.model.P, 0.37);
  EXPECT_EQ(product.model.reference_frame, "ROVER_NAV_FRAME");
  EXPECT_EQ(product.model.reference_index, "(3,7,1,0)");
  ASSERT_TRUE(product.rover);
  EXPECT_EQ(product.rover->origin_offset_m, Eigen::Vector3d(1.5, -2.25, 0.125));
  EXPECT_EQ(product.rover->reference_index, p.site);
  EXPECT_NEAR(product.rover->rotation->w(), 0.7071067811865476, 1e-15);
}

TEST_F(PdsProductTest, ReadsDetachedLabelsPointingIntoTheirImageFile) {
  SyntheticProduct p;
  p.msb = false;
  p.pointer_in_bytes = true;
  testing::WriteSyntheticDetached(dir_ / "d.LBL", dir_ / "d.IMG", p);
  const MissionProduct product = ReadMissionProduct(dir_ / "d.LBL");
  EXPECT_EQ(product.image_path, dir_ / "d.IMG");
  EXPECT_EQ(product.layout->offset_bytes, 0u);
  ExpectPattern(product, p);
}

TEST_F(PdsProductTest, VicarSkipsBinaryHeadersAndLinePrefixes) {
  for (bool msb : {true, false}) {
    for (int bits : {8, 16}) {
      SyntheticProduct p;
      p.mission = "MER2";
      p.instrument = "NAVCAM_RIGHT";
      p.frame_id = "RIGHT";
      p.model_type = "CAHV";
      p.msb = msb;
      p.sample_bits = bits;
      const fs::path path = dir_ / (std::string(msb ? "msb_" : "lsb_") + std::to_string(bits) + ".vic");
      testing::WriteSyntheticVicar(path, p, 2, 6);
      const MissionProduct product = ReadMissionProduct(path);
      SCOPED_TRACE(path.string());
      EXPECT_EQ(product.kind, ProductKind::kVicar);
      EXPECT_EQ(product.eye, "right");
      EXPECT_EQ(product.model.type, "CAHV");
      EXPECT_EQ(product.model.H, Eigen::Vector3d(-1225.78, 346.188, 366.946));
      EXPECT_EQ(product.rover->frame, "ROVER_FRAME");
      ExpectPattern(product, p);
      // The stored bytes decode on their own, as stages read them.
      const cv::Mat decoded = DecodeLabelledImage(ReadFileBytes(path), path.string());
      EXPECT_EQ(decoded.cols, p.width);
    }
  }
}

TEST_F(PdsProductTest, TheEmbeddedVicarLabelOfARealProductReadsAsItsPds3Label) {
  const fs::path label = fs::path(ROVERNAV_SHARED_DATA) / "mars-rover/vicar-rs/msl/navcam/NRB_701384494RAD_F0933408NCAM00200M1.LBL";
  if (!fs::exists(label)) GTEST_SKIP() << "../shared/data/mars-rover is absent on this machine";
  const MissionProduct pds3 = ReadMissionProduct(label);
  // The VICAR part of the product file (^IMAGE_HEADER onwards) is a VICAR file of its own.
  const std::vector<std::uint8_t> bytes = ReadFileBytes(pds3.image_path);
  const std::string text(bytes.begin(), bytes.end());
  const std::size_t vicar_start = text.find("LBLSIZE=");
  ASSERT_NE(vicar_start, std::string::npos);
  const fs::path vicar_path = dir_ / "navcam.vic";
  std::ofstream(vicar_path, std::ios::binary).write(text.data() + vicar_start, text.size() - vicar_start);
  const MissionProduct vicar = ReadMissionProduct(vicar_path);
  EXPECT_EQ(vicar.kind, ProductKind::kVicar);
  EXPECT_EQ(vicar.instrument, pds3.instrument);
  EXPECT_EQ(vicar.eye, "right");
  EXPECT_EQ(vicar.sclk, pds3.sclk);
  EXPECT_EQ(vicar.sol, pds3.sol);
  EXPECT_EQ(vicar.model.ToJson(), pds3.model.ToJson());
  EXPECT_EQ(vicar.rover->origin_offset_m, pds3.rover->origin_offset_m);
  EXPECT_EQ(vicar.layout->offset_bytes + vicar_start, pds3.layout->offset_bytes);
  const cv::Mat a = ReadProductPixels(bytes, *pds3.layout, "pds3");
  const cv::Mat b = ReadProductPixels(ReadFileBytes(vicar_path), *vicar.layout, "vicar");
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  double max_value = 0;
  cv::minMaxLoc(a, nullptr, &max_value);
  EXPECT_GT(max_value, 0.0);
  EXPECT_LE(max_value, 4095.0);  // 12-bit data in 16-bit words
}

TEST_F(PdsProductTest, ALabelThatDoesNotParseNamesTheFile) {
  std::ofstream(dir_ / "bad.LBL") << "PDS_VERSION_ID = PDS3\r\nRECORD_BYTES = (512\r\nEND\r\n";
  const std::string error = ErrorOf(dir_ / "bad.LBL");
  EXPECT_NE(error.find((dir_ / "bad.LBL").string() + ": label does not parse"), std::string::npos) << error;
}

TEST_F(PdsProductTest, APointerPastTheEndOfTheFileIsRefused) {
  SyntheticProduct p;
  testing::WriteSyntheticPds3(dir_ / "a.IMG", p);
  const std::uintmax_t label_bytes = ReadMissionProduct(dir_ / "a.IMG").layout->offset_bytes;
  fs::resize_file(dir_ / "a.IMG", label_bytes);  // the label stays, the image is gone
  const std::string error = ErrorOf(dir_ / "a.IMG");
  EXPECT_NE(error.find("a.IMG: image pointer is past the end of the file"), std::string::npos) << error;
}

TEST_F(PdsProductTest, ATruncatedImageIsRefused) {
  SyntheticProduct p;
  testing::WriteSyntheticPds3(dir_ / "t.IMG", p);
  fs::resize_file(dir_ / "t.IMG", fs::file_size(dir_ / "t.IMG") - 1);
  const std::string error = ErrorOf(dir_ / "t.IMG");
  EXPECT_NE(error.find("t.IMG: image is truncated"), std::string::npos) << error;
}

TEST_F(PdsProductTest, AModelWithTheWrongNumberOfComponentsIsRefused) {
  for (const auto& [type, count] : std::vector<std::pair<std::string, int>>{{"CAHV", 3}, {"CAHVOR", 7}, {"CAHVORE", 8}}) {
    SyntheticProduct p;
    p.model_type = type;
    p.model_components = count;
    const fs::path path = dir_ / (type + ".IMG");
    testing::WriteSyntheticPds3(path, p);
    const std::string error = ErrorOf(path);
    EXPECT_NE(error.find(type + " camera model has " + std::to_string(count) + " components"), std::string::npos)
        << error;
  }
}

TEST_F(PdsProductTest, AnUnknownInstrumentIsRefused) {
  SyntheticProduct p;
  p.instrument = "CHEMCAM_RMI";
  testing::WriteSyntheticPds3(dir_ / "u.IMG", p);
  const std::string error = ErrorOf(dir_ / "u.IMG");
  EXPECT_NE(error.find("u.IMG: unknown instrument 'CHEMCAM_RMI'"), std::string::npos) << error;
}

TEST_F(PdsProductTest, AnEyeThatContradictsTheInstrumentIsRefused) {
  SyntheticProduct p;
  p.frame_id = "RIGHT";  // instrument NAV_LEFT_B
  testing::WriteSyntheticPds3(dir_ / "e.IMG", p);
  EXPECT_NE(ErrorOf(dir_ / "e.IMG").find("FRAME_ID RIGHT contradicts INSTRUMENT_ID NAV_LEFT_B"), std::string::npos);
}

// PDS4: a Mars 2020 left Navcam product unless a test says otherwise.
SyntheticProduct Pds4Product() {
  SyntheticProduct p;
  p.mission = "M2020";
  p.instrument = "NAVCAM_LEFT";
  p.sclk = "722782785.631";
  p.sol = 629;
  p.site = 30;
  p.drive = 1344;
  p.width = 40;
  p.height = 24;
  return p;
}

std::string ReplacedOnce(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST_F(PdsProductTest, ReadsPds4LabelsOf8And16BitMsbAndLsbSignedAndUnsignedSamples) {
  struct Case {
    int bits;
    bool msb, is_signed;
    const char* data_type;
  };
  for (const Case& c : {Case{8, true, false, "UnsignedByte"}, Case{16, true, false, "UnsignedMSB2"},
                        Case{16, false, false, "UnsignedLSB2"}, Case{16, true, true, "SignedMSB2"},
                        Case{16, false, true, "SignedLSB2"}}) {
    SyntheticProduct p = Pds4Product();
    p.sample_bits = c.bits;
    p.msb = c.msb;
    p.signed_samples = c.is_signed;
    const fs::path label = dir_ / (std::string(c.data_type) + ".xml");
    const fs::path data = dir_ / (std::string(c.data_type) + ".IMG");
    const std::size_t header_bytes = 100 + static_cast<std::size_t>(c.bits);  // not a multiple of a record
    testing::WriteSyntheticPds4(label, data, p, header_bytes);
    SCOPED_TRACE(c.data_type);
    EXPECT_NE(ReadFileText(label).find(std::string("<data_type>") + c.data_type + "</data_type>"), std::string::npos);
    const MissionProduct product = ReadMissionProduct(label);
    EXPECT_EQ(product.kind, ProductKind::kPds4);
    EXPECT_STREQ(ProductKindName(product.kind), "pds4");
    EXPECT_EQ(product.image_path, data);
    EXPECT_EQ(product.layout->offset_bytes, header_bytes);
    EXPECT_EQ(product.layout->sample_bits, c.bits);
    EXPECT_EQ(product.layout->msb_first, c.msb || c.bits == 8);
    EXPECT_EQ(product.layout->is_signed, c.is_signed);
    EXPECT_EQ(product.layout->line_stride_bytes, static_cast<std::uint64_t>(p.width * c.bits / 8));
    ExpectPattern(product, p);
    if (c.is_signed) {  // a negative sample is no count: it reads as 0, as PDS3 MSB_INTEGER's do
      std::vector<std::uint8_t> bytes = ReadFileBytes(data);
      bytes[header_bytes] = c.msb ? 0x80 : 0x05;
      bytes[header_bytes + 1] = c.msb ? 0x05 : 0x80;
      EXPECT_EQ(ReadProductPixels(bytes, *product.layout, "signed").at<std::uint16_t>(0, 0), 0);
    }
  }
}

TEST_F(PdsProductTest, ReadsEveryPds4FieldAsLabelled) {
  SyntheticProduct p = Pds4Product();
  p.instrument = "NAVCAM_RIGHT";
  p.frame_id = "RIGHT";
  p.model_type = "CAHVORE";
  testing::WriteSyntheticPds4(dir_ / "NRF.xml", dir_ / "NRF.IMG", p, 64);
  const MissionProduct product = ReadMissionProduct(dir_ / "NRF.xml");
  EXPECT_EQ(product.label_path, dir_ / "NRF.xml");
  EXPECT_EQ(product.mission, "M2020");  // spacecraft.mars2020, as the PDS3 and VICAR labels name it
  EXPECT_EQ(product.instrument, "NAVCAM_RIGHT");
  EXPECT_EQ(product.camera, "NAVCAM");
  EXPECT_EQ(product.eye, "right");
  EXPECT_EQ(product.product_id, "SYN_NAVCAM_RIGHT_722782785.631");  // the VICAR PRODUCT_ID alias
  EXPECT_EQ(product.sclk, "722782785.631");
  EXPECT_DOUBLE_EQ(product.sclk_s, 722782785.631);
  EXPECT_EQ(product.start_time, "2022-11-27T01:08:36.002Z");
  EXPECT_EQ(product.sol, 629);
  EXPECT_EQ(product.site_index, 30);
  EXPECT_EQ(product.drive_index, 1344);  // the Telemetry geometry's, not the Initial one's 1343
  EXPECT_EQ(product.width, 40);
  EXPECT_EQ(product.height, 24);
  EXPECT_TRUE(product.notices.empty());

  const LabelledCameraModel& m = product.model;
  EXPECT_EQ(m.type, "CAHVORE");
  EXPECT_EQ(m.C, Eigen::Vector3d(1.01824, 0.66285, -1.84556));
  EXPECT_EQ(m.A, Eigen::Vector3d(-0.00209933, 0.687818, 0.725869));
  EXPECT_EQ(m.H, Eigen::Vector3d(-1225.78, 346.188, 366.946));
  EXPECT_EQ(m.V, Eigen::Vector3d(0.102318, -543.602, 1207.06));
  EXPECT_EQ(*m.O, Eigen::Vector3d(-0.00209686, 0.687818, 0.725869));
  EXPECT_EQ(*m.R, Eigen::Vector3d(0.0, 0.000118317, 0.0063923));
  EXPECT_EQ(*m.E, Eigen::Vector3d(0.002847, 0.001342, 0.00022));
  EXPECT_EQ(*m.T, 3);
  EXPECT_EQ(*m.P, 0.37);
  EXPECT_EQ(m.reference_frame, "ROVER_NAV_FRAME");
  EXPECT_EQ(m.reference_index, "(30,1344,1)");
  // Stored exactly as labelled: the same model through a PDS3 label prints the same JSON.
  testing::WriteSyntheticPds3(dir_ / "same.IMG", p);
  EXPECT_EQ(m.ToJson(), ReadMissionProduct(dir_ / "same.IMG").model.ToJson());

  // The rover frame of the site named by its local reference, not the RSM head or the site itself.
  ASSERT_TRUE(product.rover);
  EXPECT_EQ(product.rover->frame, "ROVER_NAV_FRAME");
  EXPECT_EQ(product.rover->reference_frame, "SITE_FRAME");
  EXPECT_EQ(product.rover->reference_index, 30);
  EXPECT_EQ(product.rover->origin_offset_m, Eigen::Vector3d(1.5, -2.25, 0.125));
  ASSERT_TRUE(product.rover->rotation);
  EXPECT_NEAR(product.rover->rotation->w(), 0.7071067811865476, 1e-15);
  EXPECT_NEAR(product.rover->rotation->z(), 0.7071067811865476, 1e-15);
  EXPECT_EQ(product.rover->rotation->x(), 0.0);
}

TEST_F(PdsProductTest, Pds4ReverseRotationIsTheInverseAndAThreeBandArrayReadsItsFirstBand) {
  SyntheticProduct p = Pds4Product();
  p.bands = 3;
  p.sample_bits = 8;
  testing::WriteSyntheticPds4(dir_ / "rgb.xml", dir_ / "rgb.IMG", p, 10);
  const std::string reversed =
      ReplacedOnce(ReadFileText(dir_ / "rgb.xml"), "<geom:rotation_direction>Forward", "<geom:rotation_direction>Reverse");
  std::ofstream(dir_ / "rgb.xml", std::ios::binary) << reversed;
  const MissionProduct product = ReadMissionProduct(dir_ / "rgb.xml");
  EXPECT_EQ(product.layout->bands, 3);
  EXPECT_EQ(product.layout->line_stride_bytes, 40u);  // Band, Line, Sample: bands one after another
  ASSERT_EQ(product.notices.size(), 1u);
  EXPECT_NE(product.notices[0].find("3 bands, the first is read"), std::string::npos);
  ExpectPattern(product, p);
  EXPECT_NEAR(product.rover->rotation->z(), -0.7071067811865476, 1e-15);  // conjugated
}

TEST_F(PdsProductTest, APds4LabelBesideAMars2020StyleDataFileWithItsOwnOdlHeader) {
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4WithOdlHeader(dir_ / "NLF.xml", dir_ / "NLF.IMG", p);
  const MissionProduct pds4 = ReadMissionProduct(dir_ / "NLF.xml");
  const MissionProduct pds3 = ReadMissionProduct(dir_ / "NLF.IMG");  // the data file read as PDS3
  EXPECT_EQ(pds4.kind, ProductKind::kPds4);
  EXPECT_EQ(pds4.layout->offset_bytes, pds3.layout->offset_bytes);
  ExpectPattern(pds4, p);
  // Stages decode the stored data file through its own header.
  const std::vector<std::uint8_t> bytes = ReadFileBytes(dir_ / "NLF.IMG");
  EXPECT_EQ(cv::countNonZero(DecodeLabelledImage(bytes, "NLF.IMG") != ReadProductPixels(bytes, *pds4.layout, "x")), 0);
}

TEST_F(PdsProductTest, Pds4NamespacesAreMatchedByTheirUriNotTheirPrefix) {
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4(dir_ / "a.xml", dir_ / "a.IMG", p);
  std::string text = ReadFileText(dir_ / "a.xml");
  for (std::size_t at = text.find("geom:"); at != std::string::npos; at = text.find("geom:", at)) text.replace(at, 5, "g:");
  text = ReplacedOnce(text, "xmlns:geom=", "xmlns:g=");
  std::ofstream(dir_ / "b.xml", std::ios::binary) << text;
  EXPECT_EQ(ReadMissionProduct(dir_ / "b.xml").model.ToJson(), ReadMissionProduct(dir_ / "a.xml").model.ToJson());
  // The same names in another namespace are not the geom dictionary's.
  std::ofstream(dir_ / "c.xml", std::ios::binary)
      << ReplacedOnce(text, "http://pds.nasa.gov/pds4/geom/v1", "http://example.org/not-geom");
  EXPECT_NE(ErrorOf(dir_ / "c.xml").find("c.xml: label has no geom:Camera_Model_Parameters"), std::string::npos);
}

TEST_F(PdsProductTest, TellsPds4ProductLabelsFromOtherXml) {
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4(dir_ / "a.xml", dir_ / "a.IMG", p);
  EXPECT_TRUE(IsPds4Label(dir_ / "a.xml"));
  std::ofstream(dir_ / "collection.xml")
      << "<?xml version=\"1.0\"?>\n<Product_Collection xmlns=\"http://pds.nasa.gov/pds4/pds/v1\"/>\n";
  std::ofstream(dir_ / "plain.xml") << "<?xml version=\"1.0\"?>\n<Product_Observational/>\n";  // no PDS namespace
  std::ofstream(dir_ / "text.xml") << "not XML at all";
  for (const char* name : {"collection.xml", "plain.xml", "text.xml", "absent.xml", "a.IMG"}) {
    EXPECT_FALSE(IsPds4Label(dir_ / name)) << name;
  }
  EXPECT_NE(ErrorOf(dir_ / "collection.xml").find("not a PDS4 Product_Observational label (root element Product_Collection)"),
            std::string::npos);
}

TEST_F(PdsProductTest, APds4LabelThatDoesNotParseNamesTheFileAndLine) {
  testing::WriteSyntheticPds4(dir_ / "cut.xml", dir_ / "cut.IMG", Pds4Product());
  const std::string text = ReadFileText(dir_ / "cut.xml");
  std::ofstream(dir_ / "cut.xml", std::ios::binary) << text.substr(0, text.size() / 2);
  const std::string error = ErrorOf(dir_ / "cut.xml");
  EXPECT_NE(error.find((dir_ / "cut.xml").string() + ": XML label does not parse: "), std::string::npos) << error;
  EXPECT_NE(error.find("(line "), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;  // one line
}

TEST_F(PdsProductTest, APds4LabelWithEntitiesIsRefusedUnexpanded) {
  testing::WriteSyntheticPds4(dir_ / "e.xml", dir_ / "e.IMG", Pds4Product());
  std::string text = ReadFileText(dir_ / "e.xml");
  text = ReplacedOnce(text, "<Product_Observational ",
                 "<!DOCTYPE Product_Observational [<!ENTITY cam \"NAVCAM_LEFT\">]>\n<Product_Observational ");
  text = ReplacedOnce(text, ">NAVCAM_LEFT</img_surface:ops_instrument_key>", ">&cam;</img_surface:ops_instrument_key>");
  std::ofstream(dir_ / "e.xml", std::ios::binary) << text;
  const std::string error = ErrorOf(dir_ / "e.xml");
  EXPECT_NE(error.find("e.xml: XML label has a DOCTYPE"), std::string::npos) << error;
}

TEST_F(PdsProductTest, APds4ArrayPastTheEndOfItsDataFileIsRefused) {
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4(dir_ / "a.xml", dir_ / "a.IMG", p, 256);
  fs::resize_file(dir_ / "a.IMG", 256);  // the header stays, the image is gone
  EXPECT_NE(ErrorOf(dir_ / "a.xml").find("a.IMG: image pointer is past the end of the file (byte 256 of 256)"),
            std::string::npos)
      << ErrorOf(dir_ / "a.xml");
}

TEST_F(PdsProductTest, ATruncatedPds4ImageIsRefused) {
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4(dir_ / "t.xml", dir_ / "t.IMG", p, 32);
  fs::resize_file(dir_ / "t.IMG", fs::file_size(dir_ / "t.IMG") - 1);
  EXPECT_NE(ErrorOf(dir_ / "t.xml").find("t.IMG: image is truncated"), std::string::npos) << ErrorOf(dir_ / "t.xml");
}

TEST_F(PdsProductTest, APds4ModelWithTheWrongComponentsIsRefused) {
  struct Case {
    std::string type;
    int count;
    std::string expected;
  };
  for (const Case& c : {Case{"CAHVORE", 7, "CAHVORE camera model has 7 components, expected 9 "
                                           "(geom:cahvore_model_type is missing, geom:cahvore_model_parameter is missing)"},
                        Case{"CAHV", 5, "CAHV camera model has 5 components, expected 4 (geom:Vector_Optical is extra)"},
                        Case{"CAHVOR", 4, "CAHVOR camera model has 4 components, expected 6"}}) {
    SyntheticProduct p = Pds4Product();
    p.model_type = c.type;
    p.model_components = c.count;
    const fs::path label = dir_ / (c.type + ".xml");
    testing::WriteSyntheticPds4(label, dir_ / (c.type + ".IMG"), p);
    EXPECT_NE(ErrorOf(label).find(label.string() + ": " + c.expected), std::string::npos) << ErrorOf(label);
  }
  // A vector without its z.
  SyntheticProduct p = Pds4Product();
  testing::WriteSyntheticPds4(dir_ / "v.xml", dir_ / "v.IMG", p);
  const std::string without_z = ReplacedOnce(ReadFileText(dir_ / "v.xml"), "<geom:z_pixel>366.946</geom:z_pixel>", "");
  std::ofstream(dir_ / "v.xml", std::ios::binary) << without_z;
  EXPECT_NE(ErrorOf(dir_ / "v.xml").find("camera model component 3 (H) has 2 values, expected 3"), std::string::npos)
      << ErrorOf(dir_ / "v.xml");
}

TEST_F(PdsProductTest, APds4UnknownInstrumentHostOrEyeIsRefused) {
  SyntheticProduct p = Pds4Product();
  p.instrument = "SUPERCAM_RMI";
  testing::WriteSyntheticPds4(dir_ / "rmi.xml", dir_ / "rmi.IMG", p);
  EXPECT_NE(ErrorOf(dir_ / "rmi.xml").find("rmi.xml: unknown instrument 'SUPERCAM_RMI'"), std::string::npos);
  p = Pds4Product();
  p.mission = "JUNO";
  testing::WriteSyntheticPds4(dir_ / "juno.xml", dir_ / "juno.IMG", p);
  EXPECT_NE(ErrorOf(dir_ / "juno.xml").find("instrument host 'urn:nasa:pds:context:instrument_host:spacecraft.xJUNO' "
                                            "is not Mars 2020 or MSL"),
            std::string::npos)
      << ErrorOf(dir_ / "juno.xml");
  p = Pds4Product();
  p.frame_id = "RIGHT";  // instrument NAVCAM_LEFT
  testing::WriteSyntheticPds4(dir_ / "eye.xml", dir_ / "eye.IMG", p);
  EXPECT_NE(ErrorOf(dir_ / "eye.xml").find("img:frame_id RIGHT contradicts img_surface:ops_instrument_key NAVCAM_LEFT"),
            std::string::npos)
      << ErrorOf(dir_ / "eye.xml");
}

TEST_F(PdsProductTest, APds4LabelWhoseDataFileIsMissingIsRefused) {
  testing::WriteSyntheticPds4(dir_ / "m.xml", dir_ / "m.IMG", Pds4Product());
  fs::remove(dir_ / "m.IMG");
  EXPECT_NE(ErrorOf(dir_ / "m.xml").find("m.xml: the image file m.IMG is missing"), std::string::npos)
      << ErrorOf(dir_ / "m.xml");
}

}  // namespace
}  // namespace rovernav::io
