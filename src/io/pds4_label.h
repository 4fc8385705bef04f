#pragma once
// PDS4 product labels: the XML label (Product_Observational) beside a Mars 2020 (or MSL) image
// data file, parsed with libxml2 (no network, no entity expansion, no DTD). Only the elements
// rovernav reads are taken, by namespace and name, and kept as labelled; what they mean for a
// product is pds_product.h's business. Every problem is an InputError naming the label.
//
// The element names and their nesting are those of a real Mars 2020 Navcam EDR label (bundle
// mars2020_navcam_ops_raw, product NLF_0629_0722782785_631ECM_N0301344NCAM00427_06_095J01, quoted
// whole in the PDS Imaging dictionary's user guide: github.com/pds-data-dictionaries/ldd-img,
// docs/source/user/user-guide.md, "Example of actual M2020 Label"), with the geom (1G00_1960),
// img, img_surface, msn and mars2020 dictionaries it declares.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rovernav::io {

// (index_id, index_value_number) pairs as labelled: (SITE, 30), (DRIVE, 1344), (POSE, 4), ...
using Pds4Indices = std::vector<std::pair<std::string, double>>;

// One Array_2D_Image or Array_3D_Image of File_Area_Observational.
struct Pds4Array {
  std::string element;           // "Array_2D_Image" or "Array_3D_Image"
  double offset_bytes = 0;       // <offset unit="byte">: from the data file's first byte
  std::string axis_index_order;  // "Last Index Fastest" (the only order PDS4 allows)
  std::string data_type;         // Element_Array: UnsignedByte, UnsignedMSB2, SignedLSB2, ...
  std::optional<double> scaling_factor, value_offset;  // Element_Array, when labelled
  // (axis_name, elements) in sequence_number order (slowest first): Line, Sample[, Band].
  std::vector<std::pair<std::string, double>> axes;
};

// geom:Camera_Model_Parameters: geom:model_type and its geom:<type>_Model's components.
struct Pds4CameraModel {
  std::string type;  // CAHV, CAHVOR, CAHVORE (or PSPH, which rovernav refuses)
  // The components present, in C, A, H, V, O, R, E, T, P order, by element name
  // (geom:Vector_Center, ..., geom:cahvore_model_parameter) with their values as labelled: a
  // vector's x, y, z (or c0, c1, c2) elements that are present, in that order; T and P one value.
  std::vector<std::pair<std::string, std::vector<double>>> components;
  std::string reference_frame;  // Coordinate_Space_Reference/.../coordinate_space_frame_type
  Pds4Indices reference_indices;
};

// One geom:Coordinate_Space_Definition: a frame's origin and attitude in its reference frame.
struct Pds4CoordinateSpace {
  std::vector<std::string> local_identifiers;  // ROVER_NAV_FRAME_30_1344_4_..., SITE_FRAME_30
  std::string frame_type;                      // Coordinate_Space_Present: ROVER_NAV_FRAME, SITE_FRAME
  Pds4Indices indices;
  std::optional<std::vector<double>> origin_offset_m;  // geom:Vector_Origin_Offset x, y, z
  std::optional<std::vector<double>> quaternion;       // geom:Quaternion_Plus_Direction qcos, qsin1..3
  std::string rotation_direction;                      // its geom:rotation_direction: Forward, ...
  // Coordinate_Space_Reference: either a frame named in place (frame type and indices) or the
  // local_identifier of another Coordinate_Space_Definition of the label.
  std::string reference_frame_type;
  Pds4Indices reference_indices;
  std::string reference_local_identifier;
};

struct Pds4Label {
  std::string logical_identifier;  // Identification_Area
  std::string product_id;          // the Alias whose comment names PRODUCT_ID, else empty
  std::string start_date_time;     // Time_Coordinates, UTC as labelled
  std::string host_lid;            // Observing_System_Component of type Host: its lid_reference
  std::string host_name;
  std::string instrument;          // img_surface:Instrument_Information/ops_instrument_key
  std::string frame_id;            // img:Imaging/img:Frame/img:frame_id: Left, Right, Mono
  std::string sclk;                // msn:spacecraft_clock_start (else the Mars 2020 mission area's)
  std::optional<double> sol;       // msn:Surface_Mission/start_sol_number (else mars2020:sol_number)
  std::string file_name;           // File_Area_Observational/File/file_name
  std::vector<Pds4Array> arrays;   // the image arrays of that File_Area_Observational
  std::size_t file_areas = 0;      // File_Area_Observational elements (one is read)
  // The first geom:Geometry_Lander holding a camera model: its model, its motion counter
  // (geom:Motion_Counter_Index pairs) and its coordinate spaces.
  std::string geometry_state;      // geom:geometry_state: Telemetry, Initial, ...
  std::optional<Pds4CameraModel> model;
  Pds4Indices motion_counter;
  std::vector<Pds4CoordinateSpace> coordinate_spaces;
};

// Labels larger than this are refused unread (real ones are ~100 KB).
constexpr std::size_t kMaxPds4LabelBytes = 16u << 20;

// Parses a PDS4 Product_Observational label. `source` names the file in error messages.
Pds4Label ParsePds4Label(std::string_view xml, const std::string& source);

// True when `head` (the first bytes of a file; 64 KiB are enough) is XML whose root element is a
// PDS4 Product_Observational. Never throws.
bool LooksLikePds4Label(std::span<const std::uint8_t> head);

}  // namespace rovernav::io
