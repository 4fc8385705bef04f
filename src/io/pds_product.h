#pragma once
// One mission image product: a PDS3 label (attached to its image or detached beside it), a VICAR
// file, a PDS4 XML label beside its data file (io/pds4_label.h), or a raw PNG/JPEG with the public
// raw-image site's `-metadata.json`. What is read from each
// is in docs/formats.md. Values are kept as labelled (mission frames: x north, y east, z down);
// converting them to rovernav's frames is the caller's business. Every problem is an InputError
// that names the file and the problem in one line.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

namespace rovernav::io {

// A CAHV-family camera model exactly as labelled, in its reference frame (ROVER_NAV_FRAME, ...).
struct LabelledCameraModel {
  std::string type;  // "CAHV", "CAHVOR" or "CAHVORE"
  Eigen::Vector3d C = Eigen::Vector3d::Zero(), A = Eigen::Vector3d::Zero();
  Eigen::Vector3d H = Eigen::Vector3d::Zero(), V = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> O, R, E;  // O and R from CAHVOR on, E for CAHVORE
  std::optional<int> T;                    // CAHVORE type: 1 perspective, 2 fisheye, 3 general
  std::optional<double> P;                 // CAHVORE linearity parameter
  std::string reference_frame;             // REFERENCE_COORD_SYSTEM_NAME; empty when not labelled
  std::string reference_index;             // REFERENCE_COORD_SYSTEM_INDEX as printed, e.g. "(54,992,12)"

  // {"C": [x, y, z], ..., "T": 3, "P": 0.37}: the labelled components by name.
  std::string ToJson() const;
};

// The rover's pose in the site frame as labelled (ROVER_COORDINATE_SYSTEM): the rover frame's
// origin in the site frame and the rotation taking rover-frame vectors into the site frame.
struct LabelledRoverPose {
  Eigen::Vector3d origin_offset_m = Eigen::Vector3d::Zero();  // ORIGIN_OFFSET_VECTOR
  std::optional<Eigen::Quaterniond> rotation;                  // ORIGIN_ROTATION_QUATERNION (w, x, y, z)
  std::string frame;            // COORDINATE_SYSTEM_NAME: ROVER_NAV_FRAME, ROVER_FRAME
  std::string reference_frame;  // SITE_FRAME
  std::optional<int> reference_index;  // the site index
};

// Where the first band of the image sits in its file and how its samples are stored.
struct ImageLayout {
  std::uint64_t offset_bytes = 0;
  int lines = 0, samples = 0, bands = 1;
  int sample_bits = 16;       // bits of one stored sample: 8 or 16 (12-bit data stored in 16)
  bool msb_first = true;      // MSB_INTEGER / INTFMT=HIGH
  bool is_signed = false;     // MSB_INTEGER is signed; its negative samples read as 0
  std::uint64_t line_stride_bytes = 0;    // from one line of the first band to the next
  std::uint64_t sample_stride_bytes = 0;  // from one sample to the next (bands interleaved by pixel)
  std::uint64_t RequiredBytes() const;    // from offset_bytes to the first band's last sample, inclusive
};

enum class ProductKind { kPds3, kVicar, kRawJson, kPds4 };
const char* ProductKindName(ProductKind kind);  // "pds3", "vicar", "raw_json", "pds4"

struct MissionProduct {
  ProductKind kind = ProductKind::kPds3;
  std::filesystem::path label_path;  // the file that described the product (label, image, JSON)
  std::filesystem::path image_path;  // the file holding the image bytes (may be label_path)
  std::string mission;     // INSTRUMENT_HOST_ID: MSL, MER1, MER2, M2020
  std::string instrument;  // INSTRUMENT_ID as labelled: NAV_LEFT_B, FRONT_HAZCAM_RIGHT, NAVCAM_LEFT
  std::string camera;      // the instrument without its eye: NAV_B, FRONT_HAZCAM, NAVCAM (one stereo rig)
  std::string eye;         // "left", "right" or "mono"
  std::string product_id;
  std::string sclk;        // SPACECRAFT_CLOCK_START_COUNT as labelled
  double sclk_s = 0;
  std::string start_time;  // START_TIME (PDS4 start_date_time, JSON date_taken_utc) as labelled, UTC
  int sol = 0;             // PLANET_DAY_NUMBER
  std::optional<int> site_index, drive_index;  // ROVER_MOTION_COUNTER (or the raw JSON's site, drive)
  LabelledCameraModel model;
  std::optional<LabelledRoverPose> rover;
  std::optional<ImageLayout> layout;  // binary products; raw JSON images are PNG/JPEG
  int width = 0, height = 0;
  std::vector<std::string> notices;   // what was read but not used (extra bands)
};

// True when the bytes start with a PDS3/ODL attached label or a VICAR label.
bool HasAttachedLabel(std::span<const std::uint8_t> bytes);

// True when `path` is an XML file whose root element is a PDS4 Product_Observational (its first
// 64 KiB are read). False for any other file, readable or not.
bool IsPds4Label(const std::filesystem::path& path);

// Reads the product that `path` describes: a detached label (.LBL, .lbl), a PDS4 label (.xml), an
// image with an attached label (.IMG, .img, VICAR) or a raw-image `-metadata.json`. Checks the
// image is complete.
// With `image_bytes`, the image file's bytes come back too (read once for both).
MissionProduct ReadMissionProduct(const std::filesystem::path& path, std::vector<std::uint8_t>* image_bytes = nullptr);

// The first band of a binary product's image from its file's bytes: CV_8U or CV_16U, one channel.
cv::Mat ReadProductPixels(std::span<const std::uint8_t> file_bytes, const ImageLayout& layout,
                          const std::string& source);

// Decodes the image of bytes that carry their own label (PDS3 attached or VICAR), for stages
// that read stored frames. InputError when the bytes have no attached label.
cv::Mat DecodeLabelledImage(std::span<const std::uint8_t> file_bytes, const std::string& source);

}  // namespace rovernav::io
