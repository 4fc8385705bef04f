// Writes the seed corpus tests/fuzz/corpus/<target>/ from the suite's fixtures: the synthetic PDS3,
// VICAR and PDS4 products of tests/io/synthetic_pds.h (shrunk to 8 x 6 pixels), blobs through the
// store's encoder, a PFM through WritePfm, and small manifests, calibrations and KITTI files in the
// formats docs/formats.md describes. Each seed starts with the selector byte its target reads.
// Usage: make_corpus CORPUS_DIR (scripts/fuzz --make-corpus).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "io/synthetic_pds.h"
#include "store/blob.h"
#include "stereo/middlebury.h"

namespace fs = std::filesystem;

namespace {

fs::path g_corpus;

void Seed(const std::string& target, const std::string& name, char selector, const std::string& body) {
  fs::create_directories(g_corpus / target);
  std::ofstream out(g_corpus / target / name, std::ios::binary | std::ios::trunc);
  out.put(selector);
  out << body;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string Bytes(const std::vector<std::uint8_t>& bytes) { return {bytes.begin(), bytes.end()}; }

constexpr char kRig[] = R"({"name": "navcam",
  "left": {"width": 128, "height": 96, "fx": 110.0, "fy": 110.0, "cx": 63.5, "cy": 47.5,
           "distortion": [0.01, -0.002, 0.0, 0.0, 0.0]},
  "right": {"width": 128, "height": 96, "fx": 110.0, "fy": 110.0, "cx": 63.5, "cy": 47.5},
  "T_right_left": {"position": [-0.42, 0.0, 0.0], "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0]},
  "T_body_left": {"position": [0.8, 0.21, 1.9], "quaternion_wxyz": [0.5, -0.5, 0.5, -0.5]}})";

std::string Manifest(bool with_poses) {
  std::string frames;
  for (int i = 0; i < 3; ++i) {
    const std::string n = std::to_string(i);
    frames += std::string(i ? ",\n" : "") + R"(  {"rig": "navcam", "sol": 2, "timestamp_s": )" + n + R"(.5, "left": "left/)" + n +
              R"(.png", "right": "right/)" + n + R"(.png")";
    if (with_poses) {
      frames += R"(, "prior_pose": {"position": [)" + n + R"(.0, 0.1, 0.0], "quaternion_wxyz": [1.0, 0.0, 0.0, 0.0]})";
      frames += R"(, "truth_pose": {"position": [)" + n + R"(.0, 0.0, 0.0], "quaternion_wxyz": [0.9238795, 0.0, 0.0, 0.3826834]})";
    }
    frames += "}";
  }
  return std::string(R"({"format": "rovernav-traverse/1", "name": "tiny",
 "site": {"name": "tiny site", "body": )") + (with_poses ? "\"Mars\", \"a_m\": 3396190.0, \"inv_f\": 169.8" : "\"Earth\", \"a_m\": 6378137.0, \"inv_f\": 298.257223563") +
         R"(, "origin": {"lat_deg": -4.59, "lon_deg": 137.44, "height_m": -4500.0}},
 "rover": {"name": "sim"},
 "rigs": [)" + kRig + "],\n \"frames\": [\n" + frames + "]}\n";
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rovernav;
  if (argc != 2) {
    std::cerr << "usage: make_corpus CORPUS_DIR\n";
    return 2;
  }
  g_corpus = argv[1];
  const fs::path scratch = fs::temp_directory_path() / "rovernav-make-corpus";
  fs::create_directories(scratch);

  Seed("fuzz_manifest", "manifest-poses", 0, Manifest(true));
  Seed("fuzz_manifest", "manifest-plain", 0, Manifest(false));
  Seed("fuzz_manifest", "calibration", 1, kRig);

  const std::string p0 = "7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 0.000000000000e+00 "
                         "0.000000000000e+00 7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 "
                         "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00";
  const std::string p1 = "7.188560000000e+02 0.000000000000e+00 6.071928000000e+02 -3.861448000000e+02 "
                         "0.000000000000e+00 7.188560000000e+02 1.852157000000e+02 0.000000000000e+00 "
                         "0.000000000000e+00 0.000000000000e+00 1.000000000000e+00 0.000000000000e+00";
  Seed("fuzz_kitti", "calib-labelled", 0, "P0: " + p0 + "\nP1: " + p1 + "\nP2: " + p0 + "\n");
  Seed("fuzz_kitti", "calib-bare", 0, p0 + "\n" + p1 + "\n");
  Seed("fuzz_kitti", "poses", 1,
       "1.000000e+00 9.043680e-12 2.326809e-11 5.551115e-17 9.043683e-12 1.000000e+00 2.392370e-10 "
       "3.330669e-16 2.326810e-11 2.392370e-10 9.999999e-01 -4.440892e-16\n"
       "9.999978e-01 5.272628e-04 -2.066935e-03 -4.690294e-02 -5.296506e-04 9.999992e-01 -1.154865e-03 "
       "-2.839928e-02 2.066324e-03 1.155958e-03 9.999971e-01 8.586941e-01\n");

  Seed("fuzz_middlebury", "calib", 0,
       "cam0=[999.421 0 294.182; 0 999.421 252.932; 0 0 1]\ncam1=[999.421 0 326.96; 0 999.421 252.932; 0 0 1]\n"
       "doffs=32.778\nbaseline=193.001\nwidth=714\nheight=497\nndisp=70\nisint=0\nvmin=23\nvmax=67\n");
  cv::Mat disparity(3, 4, CV_32F);
  for (int i = 0; i < 12; ++i) disparity.at<float>(i / 4, i % 4) = 20.0f + 0.5f * static_cast<float>(i);
  disparity.at<float>(1, 2) = std::numeric_limits<float>::infinity();
  stereo::WritePfm(scratch / "d.pfm", disparity);
  Seed("fuzz_middlebury", "pfm-little", 1, Slurp(scratch / "d.pfm"));
  std::string big_endian = Slurp(scratch / "d.pfm");
  {  // the same map big-endian: a positive scale and swapped samples
    const std::size_t header = big_endian.size() - 12 * 4;
    std::string swapped = "Pf\n4 3\n1.0\n";
    for (std::size_t at = header; at < big_endian.size(); at += 4) {
      for (int b = 3; b >= 0; --b) swapped.push_back(big_endian[at + static_cast<std::size_t>(b)]);
    }
    big_endian = swapped;
  }
  Seed("fuzz_middlebury", "pfm-big", 1, big_endian);

  const std::vector<float> floats = {1.5f, -2.0f, 0.25f, 8.0f, 3.0f, 9.5f};
  const std::vector<std::uint16_t> shorts = {1, 2, 3, 65535};
  const std::vector<double> doubles = {1e-300, 2.5};
  const std::vector<std::int64_t> longs = {-7};
  const std::vector<std::uint8_t> bytes = {1, 2, 3, 4, 5, 6, 7, 8};
  auto blob = [&](const std::string& name, const std::vector<std::uint8_t>& encoded) {
    // The blob target reads every byte (no selector): the seed is the blob alone.
    fs::create_directories(g_corpus / "fuzz_blob");
    std::ofstream(g_corpus / "fuzz_blob" / name, std::ios::binary) << Bytes(encoded);
  };
  blob("f32-2x3", store::EncodeArray<float>(floats, {2, 3}));
  blob("u16-4", store::EncodeArray<std::uint16_t>(shorts, {4}));
  blob("f64-1x2x1", store::EncodeArray<double>(doubles, {1, 2, 1}));
  blob("i64-1x1x1x1", store::EncodeArray<std::int64_t>(longs, {1, 1, 1, 1}));
  blob("u8-2x2x2", store::EncodeArray<std::uint8_t>(bytes, {2, 2, 2}));
  blob("i32-0", store::EncodeArray<std::int32_t>(std::span<const std::int32_t>(), {0}));

  testing::SyntheticProduct product;
  product.width = 8;
  product.height = 6;
  product.record_bytes = 128;
  Seed("fuzz_label", "pds3", 0, testing::SyntheticPds3Label(product, "", 12));
  testing::SyntheticProduct cahvore = product;
  cahvore.model_type = "CAHVORE";
  cahvore.pointer_in_bytes = true;
  Seed("fuzz_label", "pds3-detached-cahvore", 0, testing::SyntheticPds3Label(cahvore, "FUZZ.IMG", 1));
  testing::WriteSyntheticVicar(scratch / "v.vic", product, 1, 4);
  const std::string vicar = Slurp(scratch / "v.vic");
  Seed("fuzz_label", "vicar", 1, vicar.substr(0, vicar.find("USER='test'") + 11));
  testing::SyntheticProduct m2020 = product;
  m2020.mission = "M2020";
  m2020.instrument = "NAVCAM_RIGHT";
  m2020.frame_id = "RIGHT";
  m2020.model_type = "CAHVORE";
  Seed("fuzz_label", "pds4-cahvore", 2, testing::SyntheticPds4Label(m2020, "FUZZ.IMG", 0));

  testing::WriteSyntheticPds3(scratch / "p16.img", product);
  Seed("fuzz_product", "pds3-msb16", 0, Slurp(scratch / "p16.img"));
  testing::SyntheticProduct lsb8 = product;
  lsb8.msb = false;
  lsb8.sample_bits = 8;
  lsb8.pointer_in_bytes = true;
  lsb8.model_type = "CAHV";
  testing::WriteSyntheticPds3(scratch / "p8.img", lsb8);
  Seed("fuzz_product", "pds3-lsb8", 0, Slurp(scratch / "p8.img"));
  Seed("fuzz_product", "vicar-half", 0, vicar);
  testing::SyntheticProduct low = lsb8;
  low.msb = false;
  low.sample_bits = 16;
  testing::WriteSyntheticVicar(scratch / "v8.vic", low, 0, 0);
  Seed("fuzz_product", "vicar-low", 0, Slurp(scratch / "v8.vic"));
  // PDS4 labels of the target's FUZZ.IMG (64 KiB): 16-bit MSB at byte 100, 8-bit in 3 bands.
  Seed("fuzz_product", "pds4-msb16", 2, testing::SyntheticPds4Label(m2020, "FUZZ.IMG", 100));
  testing::SyntheticProduct bands = m2020;
  bands.sample_bits = 8;
  bands.bands = 3;
  bands.model_type = "CAHVOR";
  Seed("fuzz_product", "pds4-8bit-3bands", 2, testing::SyntheticPds4Label(bands, "FUZZ.IMG", 0));
  // A raw-image site's metadata for a 4 x 3 image (the fuzz target writes FUZZ.png beside it).
  Seed("fuzz_product", "raw-json", 1,
       R"json({"imageid": "NLB_0123", "sol": 1234, "site": 79, "drive": 1442, "sclk": 712345678.123,
 "instrument": "NAV_LEFT_B", "camera_model_type": "CAHVOR",
 "camera_model_component_list": "(1.01824,0.66285,-1.84556);(-0.00209933,0.687818,0.725869);(-1225.78,346.188,366.946);(0.102318,-543.602,1207.06);(-0.00209686,0.687818,0.725869);(0.0,0.000118317,0.0063923)",
 "xyz": "(35.2,-12.5,-0.25)", "dimension": "(4,3)",
 "link": "https://mars.nasa.gov/msl-raw-images/proj/msl/redops/ods/surface/sol/01234/opgs/edr/ncam/NLB_0123.png"})json");
  fs::remove_all(scratch);
  return 0;
}
