#include "io/pds_product.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string_view>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "io/image_decode.h"
#include "io/pds4_label.h"
#include "io/pds_label.h"
#include "io/vicar_label.h"

namespace rovernav::io {
namespace {

namespace fs = std::filesystem;

struct KnownInstrument {
  const char* id;      // INSTRUMENT_ID (or the raw JSON's "instrument")
  const char* camera;  // the stereo rig both eyes belong to
  const char* eye;
};

// The engineering and stereo science cameras of MSL, MER and Mars 2020. A product of any other
// instrument is refused: its eye and rig cannot be told, and stereo stages would pair it wrongly.
constexpr std::array<KnownInstrument, 38> kInstruments{{
    {"NAV_LEFT_A", "NAV_A", "left"},       {"NAV_RIGHT_A", "NAV_A", "right"},
    {"NAV_LEFT_B", "NAV_B", "left"},       {"NAV_RIGHT_B", "NAV_B", "right"},
    {"FHAZ_LEFT_A", "FHAZ_A", "left"},     {"FHAZ_RIGHT_A", "FHAZ_A", "right"},
    {"FHAZ_LEFT_B", "FHAZ_B", "left"},     {"FHAZ_RIGHT_B", "FHAZ_B", "right"},
    {"RHAZ_LEFT_A", "RHAZ_A", "left"},     {"RHAZ_RIGHT_A", "RHAZ_A", "right"},
    {"RHAZ_LEFT_B", "RHAZ_B", "left"},     {"RHAZ_RIGHT_B", "RHAZ_B", "right"},
    {"MAST_LEFT", "MAST", "left"},         {"MAST_RIGHT", "MAST", "right"},
    {"NAVCAM_LEFT", "NAVCAM", "left"},     {"NAVCAM_RIGHT", "NAVCAM", "right"},
    {"FRONT_HAZCAM_LEFT", "FRONT_HAZCAM", "left"},
    {"FRONT_HAZCAM_RIGHT", "FRONT_HAZCAM", "right"},
    {"REAR_HAZCAM_LEFT", "REAR_HAZCAM", "left"},
    {"REAR_HAZCAM_RIGHT", "REAR_HAZCAM", "right"},
    {"FRONT_HAZCAM_LEFT_A", "FRONT_HAZCAM_A", "left"},
    {"FRONT_HAZCAM_RIGHT_A", "FRONT_HAZCAM_A", "right"},
    {"FRONT_HAZCAM_LEFT_B", "FRONT_HAZCAM_B", "left"},
    {"FRONT_HAZCAM_RIGHT_B", "FRONT_HAZCAM_B", "right"},
    {"REAR_HAZCAM_LEFT_A", "REAR_HAZCAM_A", "left"},
    {"REAR_HAZCAM_RIGHT_A", "REAR_HAZCAM_A", "right"},
    {"REAR_HAZCAM_LEFT_B", "REAR_HAZCAM_B", "left"},
    {"REAR_HAZCAM_RIGHT_B", "REAR_HAZCAM_B", "right"},
    {"PANCAM_LEFT", "PANCAM", "left"},     {"PANCAM_RIGHT", "PANCAM", "right"},
    {"MCZ_LEFT", "MCZ", "left"},           {"MCZ_RIGHT", "MCZ", "right"},
    {"MI", "MI", "mono"},                  {"MAHLI", "MAHLI", "mono"},
    {"CACHECAM", "CACHECAM", "mono"},      {"SHERLOC_WATSON", "WATSON", "mono"},
    {"MARDI", "MARDI", "mono"},            {"DESCENT_CAMERA", "DESCENT_CAMERA", "mono"},
}};

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Fails with the file's name and the problem, in one line.
[[noreturn]] void Fail(const fs::path& file, const std::string& problem) {
  throw InputError(file.string() + ": " + problem);
}

// `frame_keyword` and `instrument_keyword` name the two in messages (PDS4 names them otherwise).
void SetInstrument(MissionProduct& product, const std::string& instrument, const std::string& frame_id,
                   const std::string& frame_keyword = "FRAME_ID",
                   const std::string& instrument_keyword = "INSTRUMENT_ID") {
  product.instrument = instrument;
  const auto known = std::find_if(kInstruments.begin(), kInstruments.end(),
                                  [&](const KnownInstrument& k) { return instrument == k.id; });
  if (known == kInstruments.end()) Fail(product.label_path, "unknown instrument '" + instrument + "'");
  product.camera = known->camera;
  product.eye = known->eye;
  // FRAME_ID names the eye too; a label whose two disagree cannot be paired.
  const std::string frame = Upper(frame_id);
  if ((frame == "LEFT" || frame == "RIGHT") && Upper(product.eye) != frame) {
    Fail(product.label_path, frame_keyword + " " + frame + " contradicts " + instrument_keyword + " " + instrument);
  }
}

double ParseSclk(const std::string& text, const fs::path& file,
                 const std::string& keyword = "SPACECRAFT_CLOCK_START_COUNT") {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
    Fail(file, keyword + " '" + text + "' is not a clock count");
  }
  return value;
}

// A labelled count or index as an int: a whole number an int holds (casting 1e300 is undefined).
int WholeNumber(double value, const fs::path& file, const std::string& what) {
  if (value != std::floor(value) || std::abs(value) > std::numeric_limits<int>::max()) {
    Fail(file, what + " " + std::to_string(value) + " is not a whole number of at most 2^31");
  }
  return static_cast<int>(value);
}

// The size of an image rovernav reads (io/image_decode.h's bounds), so that strides and offsets
// computed from it cannot wrap 64 bits.
void CheckImageSize(const ImageLayout& layout, const fs::path& file) {
  constexpr int kMaxBands = 1 << 15;
  if (layout.lines > kMaxImageSidePx || layout.samples > kMaxImageSidePx ||
      std::int64_t{layout.lines} * layout.samples > kMaxImagePixels || layout.bands > kMaxBands) {
    Fail(file, "image of " + std::to_string(layout.samples) + "x" + std::to_string(layout.lines) + " samples and " +
                   std::to_string(layout.bands) + " bands is larger than rovernav reads (" +
                   std::to_string(kMaxImageSidePx) + " a side, " + std::to_string(kMaxImagePixels) + " samples, " +
                   std::to_string(kMaxBands) + " bands)");
  }
}

Eigen::Vector3d Vector3(const std::vector<double>& v, const fs::path& file, const std::string& what) {
  if (v.size() != 3) Fail(file, what + " has " + std::to_string(v.size()) + " values, expected 3");
  return {v[0], v[1], v[2]};
}

// Fills the model from its components in label order (C, A, H, V, O, R, E, T, P).
void SetModelComponents(LabelledCameraModel& model, const std::vector<std::vector<double>>& components,
                        const fs::path& file) {
  static const char* kNames[9] = {"C", "A", "H", "V", "O", "R", "E", "T", "P"};
  std::size_t expected = 0;
  if (model.type == "CAHV") expected = 4;
  if (model.type == "CAHVOR") expected = 6;
  if (model.type == "CAHVORE") expected = 9;
  if (expected == 0) Fail(file, "camera model type '" + model.type + "' is not CAHV, CAHVOR or CAHVORE");
  if (components.size() != expected) {
    Fail(file, model.type + " camera model has " + std::to_string(components.size()) + " components, expected " +
                   std::to_string(expected));
  }
  Eigen::Vector3d* vectors[7] = {&model.C, &model.A, &model.H, &model.V, nullptr, nullptr, nullptr};
  for (std::size_t i = 0; i < std::min<std::size_t>(expected, 7); ++i) {
    const std::string what = std::string("camera model component ") + std::to_string(i + 1) + " (" + kNames[i] + ")";
    const Eigen::Vector3d v = Vector3(components[i], file, what);
    if (i < 4) *vectors[i] = v;
    if (i == 4) model.O = v;
    if (i == 5) model.R = v;
    if (i == 6) model.E = v;
  }
  if (expected == 9) {
    if (components[7].size() != 1 || components[8].size() != 1) {
      Fail(file, "CAHVORE camera model components 8 (T) and 9 (P) must be single numbers");
    }
    const double type = components[7][0];
    if (type != 1 && type != 2 && type != 3) {
      Fail(file, "CAHVORE camera model type T = " + std::to_string(type) + ", expected 1, 2 or 3");
    }
    model.T = WholeNumber(type, file, "CAHVORE camera model type T");
    model.P = components[8][0];
  }
}

std::string PrintValue(const OdlValue& value) {
  if (!value.is_sequence) return value.text;
  std::string out = "(";
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    if (i > 0) out += ',';
    out += PrintValue(value.items[i]);
  }
  return out + ")";
}

std::string TextOf(const OdlBlock& block, std::string_view keyword) {
  const OdlValue* value = block.Find(keyword);
  return value ? PrintValue(*value) : std::string();
}

// The metadata every kind of labelled product shares, from a PDS3 label or a VICAR label in the
// same shape (identification keywords at the root, one block per group or property).
void ReadLabelMetadata(const OdlBlock& root, MissionProduct& product) {
  const fs::path& file = product.label_path;
  auto required = [&](std::string_view keyword) {
    const OdlValue* value = root.Find(keyword);
    if (!value) Fail(file, "label has no " + std::string(keyword));
    return value;
  };
  product.mission = Upper(required("INSTRUMENT_HOST_ID")->text);
  SetInstrument(product, Upper(required("INSTRUMENT_ID")->text), TextOf(root, "FRAME_ID"));
  product.product_id = root.Find("PRODUCT_ID") ? root.Find("PRODUCT_ID")->text : product.image_path.stem().string();
  product.sclk = required("SPACECRAFT_CLOCK_START_COUNT")->text;
  product.sclk_s = ParseSclk(product.sclk, file);
  product.start_time = TextOf(root, "START_TIME");
  product.sol = WholeNumber(required("PLANET_DAY_NUMBER")->Number(file.string() + ": PLANET_DAY_NUMBER"), file,
                            "PLANET_DAY_NUMBER");
  if (const OdlValue* counter = root.Find("ROVER_MOTION_COUNTER")) {
    const std::vector<double> counts = counter->Numbers(file.string() + ": ROVER_MOTION_COUNTER");
    if (counts.size() < 2) Fail(file, "ROVER_MOTION_COUNTER has fewer than 2 values (site, drive)");
    product.site_index = WholeNumber(counts[0], file, "ROVER_MOTION_COUNTER's site");
    product.drive_index = WholeNumber(counts[1], file, "ROVER_MOTION_COUNTER's drive");
  }

  const OdlBlock* model_block = root.FindBlock("GEOMETRIC_CAMERA_MODEL_PARMS");
  if (!model_block) model_block = root.FindBlock("GEOMETRIC_CAMERA_MODEL");
  if (!model_block) Fail(file, "label has no GEOMETRIC_CAMERA_MODEL group");
  const OdlValue* type = model_block->Find("MODEL_TYPE");
  if (!type) Fail(file, "GEOMETRIC_CAMERA_MODEL has no MODEL_TYPE");
  product.model.type = Upper(type->text);
  std::vector<std::vector<double>> components;
  for (int i = 1;; ++i) {
    const std::string keyword = "MODEL_COMPONENT_" + std::to_string(i);
    const OdlValue* component = model_block->Find(keyword);
    if (!component) break;
    components.push_back(component->Numbers(file.string() + ": " + keyword));
  }
  SetModelComponents(product.model, components, file);
  product.model.reference_frame = TextOf(*model_block, "REFERENCE_COORD_SYSTEM_NAME");
  product.model.reference_index = TextOf(*model_block, "REFERENCE_COORD_SYSTEM_INDEX");

  // The rover frame's state relative to its site (MSL: ROVER_COORD_SYSTEM_PARMS, MER: ROVER_COORDINATE_SYSTEM).
  for (const OdlBlock& block : root.blocks) {
    const std::string name = Upper(TextOf(block, "COORDINATE_SYSTEM_NAME"));
    if ((name != "ROVER_NAV_FRAME" && name != "ROVER_FRAME") ||
        Upper(TextOf(block, "REFERENCE_COORD_SYSTEM_NAME")) != "SITE_FRAME") {
      continue;
    }
    LabelledRoverPose pose;
    pose.frame = name;
    pose.reference_frame = "SITE_FRAME";
    const OdlValue* offset = block.Find("ORIGIN_OFFSET_VECTOR");
    if (!offset) Fail(file, block.name + " has no ORIGIN_OFFSET_VECTOR");
    pose.origin_offset_m = Vector3(offset->Numbers(file.string() + ": ORIGIN_OFFSET_VECTOR"), file,
                                   block.name + " ORIGIN_OFFSET_VECTOR");
    if (const OdlValue* q = block.Find("ORIGIN_ROTATION_QUATERNION")) {
      const std::vector<double> v = q->Numbers(file.string() + ": ORIGIN_ROTATION_QUATERNION");
      if (v.size() != 4) Fail(file, "ORIGIN_ROTATION_QUATERNION has " + std::to_string(v.size()) + " values, expected 4");
      const Eigen::Quaterniond rotation(v[0], v[1], v[2], v[3]);
      if (std::abs(rotation.norm() - 1.0) > 1e-3) Fail(file, "ORIGIN_ROTATION_QUATERNION is not a unit quaternion");
      pose.rotation = rotation.normalized();
    }
    if (const OdlValue* index = block.Find("REFERENCE_COORD_SYSTEM_INDEX")) {
      const std::vector<double> indices = index->Numbers(file.string() + ": REFERENCE_COORD_SYSTEM_INDEX");
      if (indices.empty()) Fail(file, "REFERENCE_COORD_SYSTEM_INDEX of the rover frame is empty");
      pose.reference_index = WholeNumber(indices[0], file, "REFERENCE_COORD_SYSTEM_INDEX");
    }
    product.rover = pose;
    break;
  }
}

int BytesPerSample(int sample_bits, const fs::path& file) {
  if (sample_bits == 8) return 1;
  if (sample_bits == 12 || sample_bits == 16) return 2;  // 12-bit data comes in 16-bit words
  Fail(file, "SAMPLE_BITS " + std::to_string(sample_bits) + " is not supported (8, 12 or 16)");
}

void CheckFits(const ImageLayout& layout, std::uint64_t file_size, const fs::path& image_file) {
  if (layout.offset_bytes >= file_size) {
    Fail(image_file, "image pointer is past the end of the file (byte " + std::to_string(layout.offset_bytes) +
                         " of " + std::to_string(file_size) + ")");
  }
  const std::uint64_t end = layout.offset_bytes + layout.RequiredBytes();
  if (end > file_size) {
    Fail(image_file, "image is truncated: " + std::to_string(layout.lines) + "x" + std::to_string(layout.samples) +
                         " samples need " + std::to_string(end) + " bytes, the file has " + std::to_string(file_size));
  }
}

void AddBandNotice(MissionProduct& product) {
  if (product.layout && product.layout->bands > 1) {
    product.notices.push_back(product.label_path.string() + ": " + std::to_string(product.layout->bands) +
                              " bands, the first is read");
  }
}

// The file a detached label's pointer names, or the label's own data file when it names none.
fs::path ResolveDataFile(const fs::path& label, const std::string& named) {
  const fs::path dir = label.parent_path();
  std::vector<fs::path> candidates;
  if (!named.empty()) {
    candidates = {dir / named, dir / Upper(named)};
    std::string lower = named;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    candidates.push_back(dir / lower);
  } else {
    const fs::path stripped = label.parent_path() / label.stem();  // x.img.lbl -> x.img
    if (stripped.has_extension()) candidates.push_back(stripped);
    for (const char* ext : {".IMG", ".img"}) candidates.push_back(fs::path(stripped).replace_extension(ext));
  }
  for (const fs::path& candidate : candidates) {
    if (fs::is_regular_file(candidate)) return candidate;
  }
  Fail(label, "the image file " + (named.empty() ? candidates.front().filename().string() : named) + " is missing");
}

// Reads a PDS3 label's ^IMAGE pointer and IMAGE object. `attached`: the label is in the image file.
// `attached`: the label is in the image file; a pointer naming another file is then refused
// when `resolve_files` is false (bytes read from the store have no directory around them).
void ReadPds3Layout(const OdlBlock& root, MissionProduct& product, bool attached, bool resolve_files = true) {
  const fs::path& file = product.label_path;
  const OdlValue* pointer = root.Find("^IMAGE");
  if (!pointer) Fail(file, "label has no ^IMAGE pointer");
  std::string named_file;
  const OdlValue* location = nullptr;
  if (pointer->is_sequence) {
    if (pointer->items.size() != 2 || !pointer->items[0].quoted) Fail(file, "^IMAGE is not (\"file\", offset)");
    named_file = pointer->items[0].text;
    location = &pointer->items[1];
  } else if (pointer->quoted) {
    named_file = pointer->text;
  } else {
    location = pointer;
  }
  std::uint64_t offset_bytes = 0;
  if (location) {
    const double n = location->Number(file.string() + ": ^IMAGE");
    if (n < 1 || n != std::floor(n)) Fail(file, "^IMAGE offset " + location->text + " is not a positive integer");
    // Offsets beyond 2^53 bytes are past the end of any file; the bound keeps the cast defined.
    constexpr double kMaxOffsetBytes = 9007199254740992.0;  // 2^53
    double offset = n - 1;
    if (Upper(location->unit) != "BYTES") {
      const OdlValue* record_bytes = root.Find("RECORD_BYTES");
      if (!record_bytes) Fail(file, "^IMAGE counts records but the label has no RECORD_BYTES");
      const double r = record_bytes->Number(file.string() + ": RECORD_BYTES");
      if (r < 1 || r != std::floor(r)) Fail(file, "RECORD_BYTES must be a positive integer");
      offset *= r;
    }
    if (!(offset < kMaxOffsetBytes)) Fail(file, "^IMAGE offset " + location->text + " is past any file's end");
    offset_bytes = static_cast<std::uint64_t>(offset);
  }
  const bool names_itself = Upper(named_file) == Upper(file.filename().string());
  if (attached && (named_file.empty() || names_itself)) {
    product.image_path = file;
  } else if (!resolve_files) {
    Fail(file, "the attached label points into another file, " + named_file);
  } else {
    product.image_path = ResolveDataFile(file, named_file);
  }

  const OdlBlock* image = root.FindBlock("IMAGE");
  if (!image || image->kind != "OBJECT") Fail(file, "label has no IMAGE object");
  auto number = [&](std::string_view keyword, std::optional<int> fallback) {
    const OdlValue* value = image->Find(keyword);
    if (!value) {
      if (fallback) return *fallback;
      Fail(file, "IMAGE object has no " + std::string(keyword));
    }
    return WholeNumber(value->Number(file.string() + ": IMAGE " + std::string(keyword)), file,
                       "IMAGE " + std::string(keyword));
  };
  ImageLayout layout;
  layout.lines = number("LINES", std::nullopt);
  layout.samples = number("LINE_SAMPLES", std::nullopt);
  layout.bands = number("BANDS", 1);
  layout.sample_bits = number("SAMPLE_BITS", std::nullopt);
  const int prefix = number("LINE_PREFIX_BYTES", 0), suffix = number("LINE_SUFFIX_BYTES", 0);
  if (layout.lines < 1 || layout.samples < 1 || layout.bands < 1 || prefix < 0 || suffix < 0) {
    Fail(file, "IMAGE object has a non-positive LINES, LINE_SAMPLES or BANDS");
  }
  CheckImageSize(layout, file);
  const std::string sample_type = image->Find("SAMPLE_TYPE") ? Upper(image->Find("SAMPLE_TYPE")->text) : "";
  const std::uint64_t bytes = static_cast<std::uint64_t>(BytesPerSample(layout.sample_bits, file));
  if (sample_type.find("REAL") != std::string::npos || sample_type.find("FLOAT") != std::string::npos) {
    Fail(file, "SAMPLE_TYPE " + sample_type + " is not an integer type");
  }
  layout.msb_first = sample_type.find("LSB") == std::string::npos && sample_type.find("PC_") == std::string::npos &&
                     sample_type.find("VAX") == std::string::npos;
  layout.is_signed = bytes == 2 && sample_type.find("UNSIGNED") == std::string::npos;
  const std::string storage = image->Find("BAND_STORAGE_TYPE") ? Upper(image->Find("BAND_STORAGE_TYPE")->text)
                                                               : "BAND_SEQUENTIAL";
  const std::uint64_t samples = static_cast<std::uint64_t>(layout.samples);
  const std::uint64_t bands = static_cast<std::uint64_t>(layout.bands);
  layout.sample_stride_bytes = bytes;
  layout.line_stride_bytes = prefix + samples * bytes + suffix;
  if (storage == "SAMPLE_INTERLEAVED") {
    layout.sample_stride_bytes = bands * bytes;
    layout.line_stride_bytes = prefix + samples * bands * bytes + suffix;
  } else if (storage == "LINE_INTERLEAVED") {
    layout.line_stride_bytes = bands * (prefix + samples * bytes + suffix);
  } else if (storage != "BAND_SEQUENTIAL") {
    Fail(file, "BAND_STORAGE_TYPE " + storage + " is not supported");
  }
  layout.offset_bytes = offset_bytes + static_cast<std::uint64_t>(prefix);
  product.layout = layout;
  product.width = layout.samples;
  product.height = layout.lines;
}

// A VICAR value as the ODL parser would have read it: lists become sequences.
OdlValue VicarValue(const VicarItem& item) {
  OdlValue value;
  value.quoted = item.quoted;
  if (item.quoted || item.value.empty() || item.value.front() != '(') {
    value.text = item.value;
    return value;
  }
  value.is_sequence = true;
  const std::string inner = item.value.substr(1, item.value.size() - 2);
  std::size_t start = 0;
  while (start <= inner.size()) {
    std::size_t comma = inner.find(',', start);
    if (comma == std::string::npos) comma = inner.size();
    std::string text = inner.substr(start, comma - start);
    OdlValue element;
    if (text.size() >= 2 && text.front() == '\'' && text.back() == '\'') {
      element.quoted = true;
      text = text.substr(1, text.size() - 2);
    }
    element.text = text;
    value.items.push_back(std::move(element));
    start = comma + 1;
  }
  return value;
}

// The VICAR label in the PDS3 shape: system and IDENTIFICATION keys at the root, one block per
// PROPERTY (tasks' history is left out).
OdlBlock VicarToBlock(const VicarLabel& label) {
  OdlBlock root;
  for (const VicarItem& item : label.items) {
    if (item.key == "PROPERTY" || item.key == "TASK" || item.section.rfind("TASK:", 0) == 0) continue;
    if (item.section.empty() || item.section == "IDENTIFICATION") {
      root.keywords.emplace_back(item.key, VicarValue(item));
      continue;
    }
    if (root.blocks.empty() || root.blocks.back().name != item.section) {
      OdlBlock block;
      block.kind = "GROUP";
      block.name = item.section;
      root.blocks.push_back(std::move(block));
    }
    root.blocks.back().keywords.emplace_back(item.key, VicarValue(item));
  }
  return root;
}

ImageLayout VicarLayout(const VicarLabel& label, const fs::path& file) {
  ImageLayout layout;
  const std::string format = Upper(label.format);
  if (format == "BYTE") {
    layout.sample_bits = 8;
  } else if (format == "HALF") {
    layout.sample_bits = 16;
    layout.is_signed = true;
  } else {
    Fail(file, "VICAR FORMAT '" + label.format + "' is not supported (BYTE or HALF)");
  }
  layout.msb_first = Upper(label.int_format) == "HIGH";
  layout.lines = label.lines;
  layout.samples = label.samples;
  layout.bands = label.bands;
  CheckImageSize(layout, file);
  // RECSIZE beyond 2^31 is no image rovernav reads; the bound keeps the strides below 2^47.
  if (label.record_size_bytes > std::numeric_limits<int>::max()) {
    Fail(file, "VICAR RECSIZE " + std::to_string(label.record_size_bytes) + " is larger than 2^31");
  }
  const std::uint64_t bytes = layout.sample_bits / 8;
  const std::uint64_t record = static_cast<std::uint64_t>(label.record_size_bytes);
  const std::uint64_t nbb = static_cast<std::uint64_t>(label.binary_prefix_bytes);
  const std::string org = Upper(label.organization);
  const std::uint64_t line_bytes = nbb + static_cast<std::uint64_t>(label.samples) * bytes *
                                             (org == "BIP" ? static_cast<std::uint64_t>(label.bands) : 1);
  if (line_bytes > record) Fail(file, "VICAR RECSIZE " + std::to_string(record) + " is shorter than one line");
  layout.sample_stride_bytes = org == "BIP" ? bytes * static_cast<std::uint64_t>(label.bands) : bytes;
  layout.line_stride_bytes = org == "BIL" ? record * static_cast<std::uint64_t>(label.bands) : record;
  if (org != "BSQ" && org != "BIL" && org != "BIP") Fail(file, "VICAR ORG '" + label.organization + "' is not supported");
  // The binary header records and each line's binary prefix are skipped.
  layout.offset_bytes = static_cast<std::uint64_t>(label.label_size_bytes) +
                        static_cast<std::uint64_t>(label.binary_header_records) * record + nbb;
  return layout;
}

bool StartsWithKeyword(std::span<const std::uint8_t> bytes, std::string_view keyword) {
  std::size_t i = 0;
  while (i < bytes.size() && i < 64 && std::isspace(bytes[i])) ++i;
  return bytes.size() >= i + keyword.size() && std::memcmp(bytes.data() + i, keyword.data(), keyword.size()) == 0;
}

bool HasOdlLabel(std::span<const std::uint8_t> bytes) {
  return StartsWithKeyword(bytes, "PDS_VERSION_ID") || StartsWithKeyword(bytes, "ODL_VERSION_ID");
}

std::string_view AsText(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// "(a,b,c)" into numbers.
std::vector<double> ParseTuple(std::string text, const fs::path& file, const std::string& what) {
  text.erase(std::remove_if(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }), text.end());
  if (!text.empty() && text.front() == '(') {
    if (text.back() != ')') Fail(file, what + " '" + text + "' is not closed");
    text = text.substr(1, text.size() - 2);
  }
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string item = text.substr(start, comma - start);
    char* end = nullptr;
    const double value = std::strtod(item.c_str(), &end);
    if (item.empty() || end != item.c_str() + item.size()) Fail(file, what + ": '" + item + "' is not a number");
    out.push_back(value);
    start = comma + 1;
  }
  return out;
}

MissionProduct ReadRawJson(const fs::path& path) {
  MissionProduct product;
  product.kind = ProductKind::kRawJson;
  product.label_path = path;
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(ReadFileText(path));
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("metadata does not parse: ") + e.what());
  }
  auto field = [&](const char* name) -> const nlohmann::json& {
    if (!meta.is_object() || !meta.contains(name)) Fail(path, std::string("metadata has no \"") + name + "\"");
    return meta.at(name);
  };
  try {
    const std::string link = meta.value("link", std::string());
    if (link.find("mars2020") != std::string::npos) {
      product.mission = "M2020";
    } else if (link.find("msl") != std::string::npos) {
      product.mission = "MSL";
    } else {
      Fail(path, "metadata \"link\" names neither the Mars 2020 nor the MSL raw-image site");
    }
    SetInstrument(product, Upper(field("instrument").get<std::string>()), "");
    product.product_id = meta.value("imageid", path.stem().string());
    product.start_time = meta.value("date_taken_utc", std::string());
    const nlohmann::json& sclk = field("sclk");
    product.sclk_s = sclk.get<double>();
    product.sclk = sclk.dump();
    product.sol = WholeNumber(field("sol").get<double>(), path, "metadata \"sol\"");
    if (meta.contains("site")) product.site_index = WholeNumber(meta.at("site").get<double>(), path, "metadata \"site\"");
    if (meta.contains("drive")) {
      product.drive_index = WholeNumber(meta.at("drive").get<double>(), path, "metadata \"drive\"");
    }
    product.model.type = Upper(field("camera_model_type").get<std::string>());
    std::vector<std::vector<double>> components;
    const std::string list = field("camera_model_component_list").get<std::string>();
    std::size_t start = 0;
    while (start <= list.size()) {
      std::size_t semicolon = list.find(';', start);
      if (semicolon == std::string::npos) semicolon = list.size();
      components.push_back(ParseTuple(list.substr(start, semicolon - start), path,
                                      "camera model component " + std::to_string(components.size() + 1)));
      start = semicolon + 1;
    }
    SetModelComponents(product.model, components, path);
    // The raw-image site gives the rover's position in its site frame but no attitude.
    if (meta.contains("xyz")) {
      LabelledRoverPose pose;
      pose.origin_offset_m = Vector3(ParseTuple(meta.at("xyz").get<std::string>(), path, "xyz"), path, "xyz");
      pose.reference_frame = "SITE_FRAME";
      pose.reference_index = product.site_index;
      product.rover = pose;
    }
    // The image beside the metadata, named like it, with the link's extension.
    const std::string stem = path.filename().string().substr(0, path.filename().string().size() - 14);
    const std::string extension = fs::path(link).extension().string();
    product.image_path = path.parent_path() / (stem + extension);
    if (!fs::is_regular_file(product.image_path)) Fail(path, "the image file " + stem + extension + " is missing");
    const DecodedImage image = DecodeImage(ReadFileBytes(product.image_path), product.image_path.string());
    product.width = image.width;
    product.height = image.height;
    if (meta.contains("dimension")) {
      const std::vector<double> size = ParseTuple(meta.at("dimension").get<std::string>(), path, "dimension");
      if (size.size() != 2 || size[0] != image.width || size[1] != image.height) {
        Fail(path, "metadata \"dimension\" " + meta.at("dimension").get<std::string>() + " differs from the image's " +
                       std::to_string(image.width) + "x" + std::to_string(image.height));
      }
    }
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("metadata field of the wrong type: ") + e.what());
  }
  return product;
}

// The missions whose PDS4 labels are read, by their instrument host's context LID
// (urn:nasa:pds:context:instrument_host:spacecraft.mars2020): the mission names the PDS3 and
// VICAR labels of the same rovers use (INSTRUMENT_HOST_ID), so both kinds join one traverse.
struct KnownHost {
  const char* lid_suffix;
  const char* mission;
};
constexpr std::array<KnownHost, 2> kHosts{{{"spacecraft.mars2020", "M2020"}, {"spacecraft.msl", "MSL"}}};

// Of a PDS4 model's components, by element name, in label order (C, A, H, V, O, R, E, T, P).
constexpr std::array<const char*, 9> kPds4Components = {
    "geom:Vector_Center",   "geom:Vector_Axis",         "geom:Vector_Horizontal",
    "geom:Vector_Vertical", "geom:Vector_Optical",      "geom:Radial_Terms",
    "geom:Entrance_Terms",  "geom:cahvore_model_type",  "geom:cahvore_model_parameter"};

std::optional<double> IndexValue(const Pds4Indices& indices, const std::string& id) {
  for (const auto& [name, value] : indices) {
    if (Upper(name) == id) return value;
  }
  return std::nullopt;
}

// "(30,1344,4)": the indices as REFERENCE_COORD_SYSTEM_INDEX prints them.
std::string PrintIndices(const Pds4Indices& indices, const fs::path& file) {
  if (indices.empty()) return "";
  std::string out = "(";
  for (std::size_t i = 0; i < indices.size(); ++i) {
    if (i > 0) out += ',';
    out += std::to_string(WholeNumber(indices[i].second, file, "geom:index_value_number of " + indices[i].first));
  }
  return out + ")";
}

void SetPds4Model(const Pds4CameraModel& labelled, MissionProduct& product) {
  const fs::path& file = product.label_path;
  LabelledCameraModel& model = product.model;
  model.type = Upper(labelled.type);
  const std::size_t expected = model.type == "CAHV" ? 4 : model.type == "CAHVOR" ? 6 : model.type == "CAHVORE" ? 9 : 0;
  if (expected == 0) Fail(file, "camera model type '" + model.type + "' is not CAHV, CAHVOR or CAHVORE");
  // Each component is an element of its own: name the ones missing or out of place.
  std::string wrong;
  for (std::size_t i = 0; i < kPds4Components.size(); ++i) {
    const bool present = std::any_of(labelled.components.begin(), labelled.components.end(),
                                     [&](const auto& c) { return c.first == kPds4Components[i]; });
    if (present != (i < expected)) {
      wrong += std::string(wrong.empty() ? "" : ", ") + kPds4Components[i] + (present ? " is extra" : " is missing");
    }
  }
  if (!wrong.empty()) {
    Fail(file, model.type + " camera model has " + std::to_string(labelled.components.size()) +
                   " components, expected " + std::to_string(expected) + " (" + wrong + ")");
  }
  std::vector<std::vector<double>> components;
  for (const auto& component : labelled.components) components.push_back(component.second);
  SetModelComponents(model, components, file);
  model.reference_frame = labelled.reference_frame;
  model.reference_index = PrintIndices(labelled.reference_indices, file);
}

// The rover frame's pose in its site frame: the Coordinate_Space_Definition of ROVER_NAV_FRAME
// (or ROVER_FRAME) whose reference is a SITE_FRAME, named in place or by its local_identifier.
std::optional<LabelledRoverPose> Pds4RoverPose(const Pds4Label& label, MissionProduct& product) {
  const fs::path& file = product.label_path;
  for (const Pds4CoordinateSpace& space : label.coordinate_spaces) {
    const std::string frame = Upper(space.frame_type);
    if (frame != "ROVER_NAV_FRAME" && frame != "ROVER_FRAME") continue;
    std::optional<double> site;
    bool references_site = Upper(space.reference_frame_type) == "SITE_FRAME";
    if (references_site) site = IndexValue(space.reference_indices, "SITE");
    if (!references_site && !space.reference_local_identifier.empty()) {
      for (const Pds4CoordinateSpace& other : label.coordinate_spaces) {
        const auto& ids = other.local_identifiers;
        if (std::find(ids.begin(), ids.end(), space.reference_local_identifier) == ids.end()) continue;
        references_site = Upper(other.frame_type) == "SITE_FRAME";
        if (references_site) site = IndexValue(other.indices, "SITE");
        break;
      }
    }
    if (!references_site) continue;
    LabelledRoverPose pose;
    pose.frame = frame;
    pose.reference_frame = "SITE_FRAME";
    if (site) pose.reference_index = WholeNumber(*site, file, "the SITE index of the rover frame's site");
    if (!space.origin_offset_m) Fail(file, "the " + frame + " Coordinate_Space_Definition has no geom:Vector_Origin_Offset");
    pose.origin_offset_m = Vector3(*space.origin_offset_m, file, frame + " geom:Vector_Origin_Offset");
    if (space.quaternion) {
      const std::vector<double>& q = *space.quaternion;
      if (q.size() != 4) {
        Fail(file, frame + " geom:Quaternion_Plus_Direction has " + std::to_string(q.size()) +
                       " values, expected 4 (qcos, qsin1, qsin2, qsin3)");
      }
      const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
      if (std::abs(rotation.norm() - 1.0) > 1e-3) Fail(file, frame + " geom:Quaternion_Plus_Direction is not a unit quaternion");
      // Forward (present to reference) rotates rover-frame vectors into the site frame, as the
      // ORIGIN_ROTATION_QUATERNION of the same frame in the rovers' PDS3 and VICAR labels.
      const std::string& direction = space.rotation_direction;
      if (direction.empty() || direction == "Forward" || direction == "Present to Reference") {
        pose.rotation = rotation.normalized();
      } else if (direction == "Reverse" || direction == "Reference to Present") {
        pose.rotation = rotation.normalized().conjugate();
      } else {
        product.notices.push_back(file.string() + ": " + frame + " rotation_direction '" + direction +
                                  "' is not read; the frame has no prior attitude");
      }
    }
    return pose;
  }
  return std::nullopt;
}

// Where the first band of a PDS4 Array_2D_Image / Array_3D_Image lies in its data file.
ImageLayout Pds4Layout(const Pds4Array& array, MissionProduct& product) {
  const fs::path& file = product.label_path;
  ImageLayout layout;
  if (array.axis_index_order != "Last Index Fastest") {
    Fail(file, array.element + " axis_index_order '" + array.axis_index_order + "' is not Last Index Fastest");
  }
  const std::string& type = array.data_type;
  if (type == "UnsignedByte") {
    layout.sample_bits = 8;
  } else if (type == "UnsignedMSB2" || type == "UnsignedLSB2" || type == "SignedMSB2" || type == "SignedLSB2") {
    layout.sample_bits = 16;  // 12-bit data is stored in 16-bit words
    layout.msb_first = type.find("MSB") != std::string::npos;
    layout.is_signed = type.rfind("Signed", 0) == 0;
  } else {
    Fail(file, "data_type '" + type + "' is not supported (UnsignedByte, UnsignedMSB2, UnsignedLSB2, SignedMSB2, SignedLSB2)");
  }
  const std::size_t expected_axes = array.element == "Array_3D_Image" ? 3 : 2;
  if (array.axes.size() != expected_axes) {
    Fail(file, array.element + " has " + std::to_string(array.axes.size()) + " Axis_Array, expected " +
                   std::to_string(expected_axes));
  }
  // Strides from the axis order: the last axis is the fastest.
  const std::uint64_t bytes = layout.sample_bits / 8;
  std::vector<std::uint64_t> strides(array.axes.size());
  std::vector<int> sizes(array.axes.size());
  bool has_line = false, has_sample = false, has_band = false;
  for (std::size_t i = 0; i < array.axes.size(); ++i) {
    const auto& [name, elements] = array.axes[i];
    sizes[i] = WholeNumber(elements, file, array.element + " " + name + " elements");
    if (sizes[i] < 1) Fail(file, array.element + " " + name + " has " + std::to_string(sizes[i]) + " elements");
    if (name == "Line") {
      layout.lines = sizes[i];
      has_line = true;
    } else if (name == "Sample") {
      layout.samples = sizes[i];
      has_sample = true;
    } else if (name == "Band" && expected_axes == 3) {
      layout.bands = sizes[i];
      has_band = true;
    } else {
      Fail(file, array.element + " axis '" + name + "' is not Line, Sample" + (expected_axes == 3 ? " or Band" : ""));
    }
  }
  if (!has_line || !has_sample || (expected_axes == 3 && !has_band)) {
    Fail(file, array.element + " axes are not Line, Sample" + std::string(expected_axes == 3 ? " and Band" : "") +
                   " (each once)");
  }
  CheckImageSize(layout, file);  // before the strides, which it bounds
  std::uint64_t stride = bytes;
  for (std::size_t i = array.axes.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= static_cast<std::uint64_t>(sizes[i]);
  }
  for (std::size_t i = 0; i < array.axes.size(); ++i) {
    if (array.axes[i].first == "Line") layout.line_stride_bytes = strides[i];
    if (array.axes[i].first == "Sample") layout.sample_stride_bytes = strides[i];
  }
  constexpr double kMaxOffsetBytes = 9007199254740992.0;  // 2^53: past any file's end; keeps the cast defined
  if (array.offset_bytes < 0 || array.offset_bytes != std::floor(array.offset_bytes) ||
      !(array.offset_bytes < kMaxOffsetBytes)) {
    Fail(file, array.element + " offset " + std::to_string(array.offset_bytes) + " is not a byte offset in a file");
  }
  layout.offset_bytes = static_cast<std::uint64_t>(array.offset_bytes);
  if ((array.scaling_factor && *array.scaling_factor != 1) || (array.value_offset && *array.value_offset != 0)) {
    product.notices.push_back(file.string() + ": Element_Array scaling_factor and value_offset are not applied; "
                              "the pixels are the stored integers");
  }
  return layout;
}

MissionProduct ReadPds4(const fs::path& path) {
  MissionProduct product;
  product.kind = ProductKind::kPds4;
  product.label_path = path;
  const Pds4Label label = ParsePds4Label(ReadFileText(path), path.string());

  const std::string host = label.host_lid.substr(label.host_lid.rfind(':') + 1);
  const auto known = std::find_if(kHosts.begin(), kHosts.end(), [&](const KnownHost& h) { return host == h.lid_suffix; });
  if (known == kHosts.end()) {
    Fail(path, "instrument host '" + (label.host_lid.empty() ? label.host_name : label.host_lid) +
                   "' is not Mars 2020 or MSL (Observing_System_Component of type Host)");
  }
  product.mission = known->mission;
  if (label.instrument.empty()) Fail(path, "label has no img_surface:ops_instrument_key");
  SetInstrument(product, Upper(label.instrument), label.frame_id, "img:frame_id", "img_surface:ops_instrument_key");
  product.product_id = label.product_id;
  if (product.product_id.empty()) product.product_id = label.logical_identifier.substr(label.logical_identifier.rfind(':') + 1);
  if (product.product_id.empty()) product.product_id = path.stem().string();
  if (label.sclk.empty()) Fail(path, "label has no msn:spacecraft_clock_start");
  product.sclk = label.sclk;
  product.sclk_s = ParseSclk(product.sclk, path, "msn:spacecraft_clock_start");
  product.start_time = label.start_date_time;
  if (!label.sol) Fail(path, "label has no msn:start_sol_number");
  product.sol = WholeNumber(*label.sol, path, "msn:start_sol_number");
  if (const auto site = IndexValue(label.motion_counter, "SITE")) {
    product.site_index = WholeNumber(*site, path, "geom:Motion_Counter SITE");
  }
  if (const auto drive = IndexValue(label.motion_counter, "DRIVE")) {
    product.drive_index = WholeNumber(*drive, path, "geom:Motion_Counter DRIVE");
  }
  if (!label.model) Fail(path, "label has no geom:Camera_Model_Parameters");
  SetPds4Model(*label.model, product);
  product.rover = Pds4RoverPose(label, product);

  if (label.file_areas == 0) Fail(path, "label has no File_Area_Observational");
  if (label.file_name.empty()) Fail(path, "File_Area_Observational has no File file_name");
  if (label.arrays.empty()) Fail(path, "File_Area_Observational has no Array_2D_Image or Array_3D_Image");
  if (label.file_areas > 1 || label.arrays.size() > 1) {
    product.notices.push_back(path.string() + ": " + std::to_string(label.arrays.size()) + " image arrays in " +
                              std::to_string(label.file_areas) +
                              " File_Area_Observational, the first array of the first is read");
  }
  product.layout = Pds4Layout(label.arrays.front(), product);
  product.width = product.layout->samples;
  product.height = product.layout->lines;
  product.image_path = ResolveDataFile(path, label.file_name);
  return product;
}

}  // namespace

std::string LabelledCameraModel::ToJson() const {
  nlohmann::ordered_json j;
  auto put = [&](const char* name, const Eigen::Vector3d& v) { j[name] = {v.x(), v.y(), v.z()}; };
  put("C", C);
  put("A", A);
  put("H", H);
  put("V", V);
  if (O) put("O", *O);
  if (R) put("R", *R);
  if (E) put("E", *E);
  if (T) j["T"] = *T;
  if (P) j["P"] = *P;
  return j.dump();
}

std::uint64_t ImageLayout::RequiredBytes() const {
  const std::uint64_t bytes = sample_bits == 8 ? 1 : 2;
  return static_cast<std::uint64_t>(lines - 1) * line_stride_bytes +
         static_cast<std::uint64_t>(samples - 1) * sample_stride_bytes + bytes;
}

const char* ProductKindName(ProductKind kind) {
  switch (kind) {
    case ProductKind::kPds3: return "pds3";
    case ProductKind::kVicar: return "vicar";
    case ProductKind::kRawJson: return "raw_json";
    case ProductKind::kPds4: return "pds4";
  }
  return "?";
}

bool HasAttachedLabel(std::span<const std::uint8_t> bytes) { return HasOdlLabel(bytes) || LooksLikeVicar(bytes); }

bool IsPds4Label(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::vector<std::uint8_t> head(64u << 10);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return LooksLikePds4Label(head);
}

MissionProduct ReadMissionProduct(const fs::path& path, std::vector<std::uint8_t>* image_bytes) {
  if (!fs::is_regular_file(path)) Fail(path, "no such file");
  const std::string name = path.filename().string();
  if (EndsWith(name, "-metadata.json")) {
    MissionProduct product = ReadRawJson(path);
    if (image_bytes) *image_bytes = ReadFileBytes(product.image_path);
    return product;
  }

  MissionProduct product;
  product.label_path = path;
  const std::string extension = Upper(path.extension().string());
  if (extension == ".XML") {
    product = ReadPds4(path);
    if (image_bytes) *image_bytes = ReadFileBytes(product.image_path);
  } else if (extension == ".LBL") {
    const std::string text = ReadFileText(path);
    const OdlLabel label = ParseOdl(text, path.string());
    ReadLabelMetadata(label.root, product);
    ReadPds3Layout(label.root, product, false);
    if (image_bytes) *image_bytes = ReadFileBytes(product.image_path);
  } else {
    std::vector<std::uint8_t> bytes = ReadFileBytes(path);
    product.image_path = path;
    if (LooksLikeVicar(bytes)) {
      product.kind = ProductKind::kVicar;
      const VicarLabel label = ParseVicarLabel(bytes, path.string());
      ReadLabelMetadata(VicarToBlock(label), product);
      product.layout = VicarLayout(label, path);
      product.width = label.samples;
      product.height = label.lines;
    } else if (HasOdlLabel(bytes)) {
      const OdlLabel label = ParseOdl(AsText(bytes), path.string());
      ReadLabelMetadata(label.root, product);
      ReadPds3Layout(label.root, product, true);
    } else {
      Fail(path, "not a PDS3, PDS4, VICAR or raw-image product (no label)");
    }
    if (image_bytes && product.image_path == path) *image_bytes = std::move(bytes);
    if (image_bytes && product.image_path != path) *image_bytes = ReadFileBytes(product.image_path);
  }
  CheckFits(*product.layout, image_bytes ? image_bytes->size() : fs::file_size(product.image_path), product.image_path);
  AddBandNotice(product);
  return product;
}

cv::Mat ReadProductPixels(std::span<const std::uint8_t> file_bytes, const ImageLayout& layout,
                          const std::string& source) {
  if (layout.offset_bytes >= file_bytes.size() || layout.offset_bytes + layout.RequiredBytes() > file_bytes.size()) {
    throw InputError(source + ": image is truncated");
  }
  const std::uint8_t* base = file_bytes.data() + layout.offset_bytes;
  if (layout.sample_bits == 8) {
    cv::Mat pixels(layout.lines, layout.samples, CV_8UC1);
    for (int y = 0; y < layout.lines; ++y) {
      const std::uint8_t* line = base + static_cast<std::uint64_t>(y) * layout.line_stride_bytes;
      std::uint8_t* out = pixels.ptr<std::uint8_t>(y);
      for (int x = 0; x < layout.samples; ++x) out[x] = line[static_cast<std::uint64_t>(x) * layout.sample_stride_bytes];
    }
    return pixels;
  }
  cv::Mat pixels(layout.lines, layout.samples, CV_16UC1);
  const int hi = layout.msb_first ? 0 : 1;
  for (int y = 0; y < layout.lines; ++y) {
    const std::uint8_t* line = base + static_cast<std::uint64_t>(y) * layout.line_stride_bytes;
    std::uint16_t* out = pixels.ptr<std::uint16_t>(y);
    for (int x = 0; x < layout.samples; ++x) {
      const std::uint8_t* sample = line + static_cast<std::uint64_t>(x) * layout.sample_stride_bytes;
      const std::uint16_t word = static_cast<std::uint16_t>((sample[hi] << 8) | sample[1 - hi]);
      // Signed samples below zero are invalid counts in an integer image; they read as 0.
      out[x] = layout.is_signed && (word & 0x8000u) ? 0 : word;
    }
  }
  return pixels;
}

cv::Mat DecodeLabelledImage(std::span<const std::uint8_t> file_bytes, const std::string& source) {
  ImageLayout layout;
  if (LooksLikeVicar(file_bytes)) {
    layout = VicarLayout(ParseVicarLabel(file_bytes, source), source);
  } else if (HasOdlLabel(file_bytes)) {
    MissionProduct product;
    product.label_path = source;
    const OdlLabel label = ParseOdl(AsText(file_bytes), source);
    ReadPds3Layout(label.root, product, true, false);
    layout = *product.layout;
  } else {
    throw InputError(source + ": no attached PDS3 or VICAR label");
  }
  return ReadProductPixels(file_bytes, layout, source);
}

}  // namespace rovernav::io
