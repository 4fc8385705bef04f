#pragma once
// Small mission products written by the tests and the ingest benchmark: PDS3 (attached or detached
// label), VICAR files and PDS4 XML labels with their data files, with a known pattern of samples
// and a known camera model.
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

namespace rovernav::testing {

struct SyntheticProduct {
  std::string mission = "MSL";
  std::string instrument = "NAV_LEFT_B";
  std::string frame_id = "LEFT";
  std::string sclk = "500000000.250";
  int sol = 12;
  int site = 3, drive = 7;
  int width = 64, height = 48;
  int sample_bits = 16;       // 8 or 16
  bool msb = true;
  bool pointer_in_bytes = false;  // ^IMAGE = n <BYTES> instead of a record number
  int record_bytes = 512;
  std::string model_type = "CAHVOR";
  int model_components = -1;  // -1: the right number for model_type
  unsigned seed = 1;
  int bands = 1;                // PDS4: more than 1 makes an Array_3D_Image, Band axis first
  bool signed_samples = false;  // PDS4: SignedMSB2 / SignedLSB2 instead of Unsigned...
  std::string model_c;          // the model's C as printed, e.g. "(0.6,0.66,-1.85)"; empty: the default
};

// The sample at (x, y): 12 bits in a 16-bit word, or 8 bits.
inline std::uint16_t SyntheticSample(const SyntheticProduct& p, int x, int y) {
  const unsigned v = static_cast<unsigned>(x) * 7u + static_cast<unsigned>(y) * 13u + p.seed * 101u;
  return static_cast<std::uint16_t>(p.sample_bits == 8 ? v % 256u : v % 4096u);
}

// Component n (1-based) of the synthetic model, printed as a label prints it.
inline std::string SyntheticComponent(const SyntheticProduct& p, int n) {
  if (p.model_type == "CAHVORE" && n == 8) return "3.0";
  if (p.model_type == "CAHVORE" && n == 9) return "0.37";
  if (n == 1 && !p.model_c.empty()) return p.model_c;
  static const char* kVectors[7] = {"(1.01824,0.66285,-1.84556)",       "(-0.00209933,0.687818,0.725869)",
                                    "(-1225.78,346.188,366.946)",        "(0.102318,-543.602,1207.06)",
                                    "(-0.00209686,0.687818,0.725869)",   "(0.0,0.000118317,0.0063923)",
                                    "(0.002847,0.001342,0.00022)"};
  return kVectors[(n - 1) % 7];
}

inline int ComponentCount(const SyntheticProduct& p) {
  if (p.model_components >= 0) return p.model_components;
  return p.model_type == "CAHV" ? 4 : p.model_type == "CAHVOR" ? 6 : 9;
}

inline std::string SyntheticKeywords(const SyntheticProduct& p) {
  std::string s;
  s += "INSTRUMENT_HOST_ID = \"" + p.mission + "\"\r\n";
  s += "INSTRUMENT_ID = \"" + p.instrument + "\"\r\n";
  s += "FRAME_ID = \"" + p.frame_id + "\"\r\n";
  s += "PRODUCT_ID = \"SYN_" + p.instrument + "_" + p.sclk + "\"\r\n";
  s += "SPACECRAFT_CLOCK_START_COUNT = \"" + p.sclk + "\"\r\n";
  s += "PLANET_DAY_NUMBER = " + std::to_string(p.sol) + "\r\n";
  s += "ROVER_MOTION_COUNTER = (" + std::to_string(p.site) + "," + std::to_string(p.drive) + ",1,0)\r\n";
  s += "/* CAMERA_MODEL DATA ELEMENTS */\r\n";
  s += "GROUP = GEOMETRIC_CAMERA_MODEL_PARMS\r\n  MODEL_TYPE = " + p.model_type + "\r\n";
  for (int n = 1; n <= ComponentCount(p); ++n) {
    s += "  MODEL_COMPONENT_" + std::to_string(n) + " = " + SyntheticComponent(p, n) + "\r\n";
  }
  s += "  REFERENCE_COORD_SYSTEM_NAME = \"ROVER_NAV_FRAME\"\r\n";
  s += "  REFERENCE_COORD_SYSTEM_INDEX = (" + std::to_string(p.site) + "," + std::to_string(p.drive) + ",1,0)\r\n";
  s += "END_GROUP = GEOMETRIC_CAMERA_MODEL_PARMS\r\n";
  s += "GROUP = ROVER_COORD_SYSTEM_PARMS\r\n  COORDINATE_SYSTEM_NAME = \"ROVER_NAV_FRAME\"\r\n";
  s += "  ORIGIN_OFFSET_VECTOR = (1.5,-2.25,0.125)\r\n";
  s += "  ORIGIN_ROTATION_QUATERNION = (0.7071067811865476,0.0,0.0,0.7071067811865476)\r\n";
  s += "  REFERENCE_COORD_SYSTEM_NAME = \"SITE_FRAME\"\r\n  REFERENCE_COORD_SYSTEM_INDEX = " +
       std::to_string(p.site) + "\r\n";
  s += "END_GROUP = ROVER_COORD_SYSTEM_PARMS\r\n";
  return s;
}

inline std::vector<std::uint8_t> SyntheticSamples(const SyntheticProduct& p) {
  std::vector<std::uint8_t> out;
  out.reserve(static_cast<std::size_t>(p.width) * p.height * 2);
  for (int y = 0; y < p.height; ++y) {
    for (int x = 0; x < p.width; ++x) {
      const std::uint16_t v = SyntheticSample(p, x, y);
      if (p.sample_bits == 8) {
        out.push_back(static_cast<std::uint8_t>(v));
      } else if (p.msb) {
        out.push_back(static_cast<std::uint8_t>(v >> 8));
        out.push_back(static_cast<std::uint8_t>(v & 0xff));
      } else {
        out.push_back(static_cast<std::uint8_t>(v & 0xff));
        out.push_back(static_cast<std::uint8_t>(v >> 8));
      }
    }
  }
  return out;
}

// The PDS3 label; `data_file` names the image file for a detached label, empty for an attached one.
inline std::string SyntheticPds3Label(const SyntheticProduct& p, const std::string& data_file, int label_records) {
  const std::string sample_type = p.msb ? "MSB_UNSIGNED_INTEGER" : "LSB_INTEGER";
  const int data_record = data_file.empty() ? label_records + 1 : 1;
  std::string location = p.pointer_in_bytes
                             ? std::to_string((data_record - 1) * p.record_bytes + 1) + " <BYTES>"
                             : std::to_string(data_record);
  std::string pointer = data_file.empty() ? location : "(\"" + data_file + "\", " + location + ")";
  std::string s = "PDS_VERSION_ID = PDS3\r\n/* FILE DATA ELEMENTS */\r\nRECORD_TYPE = FIXED_LENGTH\r\n";
  s += "RECORD_BYTES = " + std::to_string(p.record_bytes) + "\r\n";
  s += "LABEL_RECORDS = " + std::to_string(label_records) + "\r\n";
  s += "^IMAGE = " + pointer + "\r\n";
  s += SyntheticKeywords(p);
  s += "OBJECT = IMAGE\r\n  LINES = " + std::to_string(p.height) + "\r\n  LINE_SAMPLES = " + std::to_string(p.width) +
       "\r\n  SAMPLE_TYPE = " + sample_type + "\r\n  SAMPLE_BITS = " + std::to_string(p.sample_bits) +
       "\r\n  BANDS = 1\r\n  SAMPLE_BIT_MASK = 2#0000111111111111#\r\n  EXPOSURE_DURATION = 409.6 <ms>\r\n"
       "END_OBJECT = IMAGE\r\nEND\r\n";
  return s;
}

// An image file with an attached PDS3 label at `path`; returns the label's size in bytes (where
// the image starts).
inline std::size_t WriteSyntheticPds3(const std::filesystem::path& path, const SyntheticProduct& p) {
  int records = 1;
  std::string label;
  while (true) {  // the label states its own length in records
    label = SyntheticPds3Label(p, "", records);
    const int needed = static_cast<int>((label.size() + p.record_bytes - 1) / p.record_bytes);
    if (needed <= records) break;
    records = needed;
  }
  label.resize(static_cast<std::size_t>(records) * p.record_bytes, ' ');
  const std::vector<std::uint8_t> samples = SyntheticSamples(p);
  std::ofstream out(path, std::ios::binary);
  out.write(label.data(), static_cast<std::streamsize>(label.size()));
  out.write(reinterpret_cast<const char*>(samples.data()), static_cast<std::streamsize>(samples.size()));
  return label.size();
}

// A detached label `label_path` and its raw image `image_path` (no label inside).
inline void WriteSyntheticDetached(const std::filesystem::path& label_path, const std::filesystem::path& image_path,
                                   const SyntheticProduct& p) {
  std::ofstream(label_path, std::ios::binary) << SyntheticPds3Label(p, image_path.filename().string(), 1);
  const std::vector<std::uint8_t> samples = SyntheticSamples(p);
  std::ofstream out(image_path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(samples.data()), static_cast<std::streamsize>(samples.size()));
}

// A VICAR file: label, `header_records` binary header records, lines with `prefix_bytes` prefixes.
inline void WriteSyntheticVicar(const std::filesystem::path& path, const SyntheticProduct& p, int header_records,
                                int prefix_bytes) {
  const int bytes = p.sample_bits == 8 ? 1 : 2;
  const int recsize = prefix_bytes + p.width * bytes;
  std::string body = "  FORMAT='" + std::string(bytes == 1 ? "BYTE" : "HALF") + "'  TYPE='IMAGE'  ORG='BSQ'  NL=" +
                     std::to_string(p.height) + "  NS=" + std::to_string(p.width) + "  NB=1  RECSIZE=" +
                     std::to_string(recsize) + "  NBB=" + std::to_string(prefix_bytes) + "  NLB=" +
                     std::to_string(header_records) + "  INTFMT='" + (p.msb ? "HIGH" : "LOW") + "'";
  body += "  PROPERTY='IDENTIFICATION'  INSTRUMENT_HOST_ID='" + p.mission + "'  INSTRUMENT_ID='" + p.instrument +
          "'  FRAME_ID='" + p.frame_id + "'  SPACECRAFT_CLOCK_START_COUNT='" + p.sclk +
          "'  PLANET_DAY_NUMBER=" + std::to_string(p.sol) + "  ROVER_MOTION_COUNTER=(" + std::to_string(p.site) + "," +
          std::to_string(p.drive) + ")  NOTE='it''s quoted'";
  body += "  PROPERTY='GEOMETRIC_CAMERA_MODEL'  MODEL_TYPE='" + p.model_type + "'";
  for (int n = 1; n <= ComponentCount(p); ++n) {
    body += "  MODEL_COMPONENT_" + std::to_string(n) + "=" + SyntheticComponent(p, n);
  }
  body += "  REFERENCE_COORD_SYSTEM_NAME='ROVER_FRAME'";
  body += "  PROPERTY='ROVER_COORDINATE_SYSTEM'  COORDINATE_SYSTEM_NAME='ROVER_FRAME'  ORIGIN_OFFSET_VECTOR=(1.5,-2.25,"
          "0.125)  ORIGIN_ROTATION_QUATERNION=(1.0,0.0,0.0,0.0)  REFERENCE_COORD_SYSTEM_NAME='SITE_FRAME'  "
          "REFERENCE_COORD_SYSTEM_INDEX=" + std::to_string(p.site);
  body += "  TASK='SYNTH'  USER='test'";
  int label_size = recsize;
  while (static_cast<int>(body.size()) + 20 > label_size) label_size += recsize;
  std::string label = "LBLSIZE=" + std::to_string(label_size) + body;
  label.resize(static_cast<std::size_t>(label_size), ' ');
  std::string data(static_cast<std::size_t>(header_records) * recsize, '\xab');
  const std::vector<std::uint8_t> samples = SyntheticSamples(p);
  const std::size_t line_bytes = static_cast<std::size_t>(p.width) * bytes;
  for (int y = 0; y < p.height; ++y) {
    data.append(static_cast<std::size_t>(prefix_bytes), '\xcd');
    data.append(reinterpret_cast<const char*>(samples.data()) + y * line_bytes, line_bytes);
  }
  std::ofstream out(path, std::ios::binary);
  out << label << data;
}

// The numbers of SyntheticComponent(p, n): "(1.5,-2,3)" -> {"1.5", "-2", "3"}, "3.0" -> {"3.0"}.
inline std::vector<std::string> SyntheticComponentValues(const SyntheticProduct& p, int n) {
  std::string text = SyntheticComponent(p, n);
  if (text.front() == '(') text = text.substr(1, text.size() - 2);
  std::vector<std::string> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    values.push_back(text.substr(start, comma - start));
    start = comma + 1;
  }
  return values;
}

inline std::string Pds4Indexed(const std::string& frame, const std::vector<std::pair<std::string, int>>& indices) {
  std::string s = "<geom:Coordinate_Space_Indexed>\n<geom:coordinate_space_frame_type>" + frame +
                  "</geom:coordinate_space_frame_type>\n";
  for (const auto& [id, value] : indices) {
    s += "<geom:Coordinate_Space_Index><geom:index_id>" + id + "</geom:index_id><geom:index_value_number>" +
         std::to_string(value) + "</geom:index_value_number></geom:Coordinate_Space_Index>\n";
  }
  return s + "</geom:Coordinate_Space_Indexed>\n";
}

// A PDS4 Product_Observational label in the shape of a Mars 2020 Navcam EDR's (the element names
// of the real label quoted in github.com/pds-data-dictionaries/ldd-img,
// docs/source/user/user-guide.md): its data file `data_file` holds the image at `offset_bytes`.
// The rover pose is ROVER_NAV_FRAME (1.5, -2.25, 0.125) in SITE_FRAME_<site>, rotated 90 degrees
// about z; an RSM_HEAD_FRAME before it and a second, "Initial" geometry after it (drive - 1) are
// there to be passed over.
inline std::string SyntheticPds4Label(const SyntheticProduct& p, const std::string& data_file,
                                      std::uint64_t offset_bytes) {
  const std::string host = p.mission == "M2020" ? "mars2020" : p.mission == "MSL" ? "msl" : "x" + p.mission;
  std::string frame_id = p.frame_id;
  for (std::size_t i = 1; i < frame_id.size(); ++i) frame_id[i] = static_cast<char>(std::tolower(static_cast<unsigned char>(frame_id[i])));
  const std::string type = p.sample_bits == 8 ? "UnsignedByte"
                                              : std::string(p.signed_samples ? "Signed" : "Unsigned") +
                                                    (p.msb ? "MSB2" : "LSB2");
  const std::string site = std::to_string(p.site), drive = std::to_string(p.drive);
  std::string s = R"(<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<?xml-model href="https://pds.nasa.gov/pds4/pds/v1/PDS4_PDS_1G00.sch" schematypens="http://purl.oclc.org/dsdl/schematron"?>
<Product_Observational xmlns="http://pds.nasa.gov/pds4/pds/v1"
    xmlns:geom="http://pds.nasa.gov/pds4/geom/v1" xmlns:img="http://pds.nasa.gov/pds4/img/v1"
    xmlns:img_surface="http://pds.nasa.gov/pds4/img_surface/v1" xmlns:msn="http://pds.nasa.gov/pds4/msn/v1"
    xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance">
  <Identification_Area>
    <logical_identifier>urn:nasa:pds:mars2020_navcam_ops_raw:data:syn_)" + p.sclk + R"(</logical_identifier>
    <version_id>1.0</version_id>
    <product_class>Product_Observational</product_class>
    <Alias_List><Alias><alternate_id>SYN_)" + p.instrument + "_" + p.sclk + R"(</alternate_id><comment>VICAR PRODUCT_ID</comment></Alias></Alias_List>
  </Identification_Area>
  <Observation_Area>
    <Time_Coordinates>
      <start_date_time>2022-11-27T01:08:36.002Z</start_date_time>
      <stop_date_time>2022-11-27T01:08:37.102Z</stop_date_time>
    </Time_Coordinates>
    <Investigation_Area><name>Mars2020</name><type>Mission</type></Investigation_Area>
    <Observing_System>
      <Observing_System_Component>
        <name>Rover</name>
        <type>Host</type>
        <Internal_Reference>
          <lid_reference>urn:nasa:pds:context:instrument_host:spacecraft.)" + host + R"(</lid_reference>
          <reference_type>is_instrument_host</reference_type>
        </Internal_Reference>
      </Observing_System_Component>
      <Observing_System_Component><name>Camera</name><type>Instrument</type></Observing_System_Component>
    </Observing_System>
    <Discipline_Area>
      <geom:Geometry>
        <geom:Geometry_Lander>
          <geom:geometry_state>Telemetry</geom:geometry_state>
          <local_identifier>geom_telemetry_state</local_identifier>
          <geom:Camera_Model_Parameters>
            <geom:model_type>)" + p.model_type + R"(</geom:model_type>
            <geom:)" + p.model_type + "_Model>\n";
  static const char* kElements[9] = {"Vector_Center",  "Vector_Axis",   "Vector_Horizontal",
                                     "Vector_Vertical", "Vector_Optical", "Radial_Terms",
                                     "Entrance_Terms",  "cahvore_model_type", "cahvore_model_parameter"};
  static const char* kCoordinates[7][3] = {{"x_position", "y_position", "z_position"}, {"x_unit", "y_unit", "z_unit"},
                                           {"x_pixel", "y_pixel", "z_pixel"},          {"x_pixel", "y_pixel", "z_pixel"},
                                           {"x_unit", "y_unit", "z_unit"},             {"c0", "c1", "c2"},
                                           {"c0", "c1", "c2"}};
  for (int n = 1; n <= ComponentCount(p); ++n) {
    const std::vector<std::string> values = SyntheticComponentValues(p, n);
    const std::string element = std::string("geom:") + kElements[(n - 1) % 9];
    if (n > 7) {
      s += "<" + element + ">" + values[0] + "</" + element + ">\n";
      continue;
    }
    s += "<" + element + ">";
    for (std::size_t i = 0; i < values.size() && i < 3; ++i) {
      const std::string c = std::string("geom:") + kCoordinates[n - 1][i];
      s += "<" + c + (n == 1 ? " unit=\"m\"" : "") + ">" + values[i] + "</" + c + ">";
    }
    s += "</" + element + ">\n";
  }
  s += "</geom:" + p.model_type + "_Model>\n<geom:Coordinate_Space_Reference>\n" +
       Pds4Indexed("ROVER_NAV_FRAME", {{"SITE", p.site}, {"DRIVE", p.drive}, {"POSE", 1}}) +
       "</geom:Coordinate_Space_Reference>\n</geom:Camera_Model_Parameters>\n";
  const std::string rover_id = "ROVER_NAV_FRAME_" + site + "_" + drive + "_1";
  s += "<geom:Coordinate_Space_Definition>\n<local_identifier>RSM_HEAD_FRAME_" + site +
       "</local_identifier>\n<geom:Coordinate_Space_Present>\n" +
       Pds4Indexed("RSM_HEAD_FRAME", {{"SITE", p.site}, {"DRIVE", p.drive}}) +
       "</geom:Coordinate_Space_Present>\n<geom:Vector_Origin_Offset><geom:x_position unit=\"m\">0.8</geom:x_position>"
       "<geom:y_position unit=\"m\">0.5</geom:y_position><geom:z_position unit=\"m\">-1.9</geom:z_position>"
       "</geom:Vector_Origin_Offset>\n<geom:Coordinate_Space_Reference><Local_Internal_Reference>"
       "<local_identifier_reference>" + rover_id + "</local_identifier_reference></Local_Internal_Reference>"
       "</geom:Coordinate_Space_Reference>\n</geom:Coordinate_Space_Definition>\n";
  s += "<geom:Coordinate_Space_Definition>\n<local_identifier>" + rover_id + "</local_identifier>\n<local_identifier>" +
       rover_id + "_TELEMETRY</local_identifier>\n<geom:Coordinate_Space_Present>\n" +
       Pds4Indexed("ROVER_NAV_FRAME", {{"SITE", p.site}, {"DRIVE", p.drive}, {"POSE", 1}}) +
       "</geom:Coordinate_Space_Present>\n<geom:Vector_Origin_Offset><geom:x_position unit=\"m\">1.5</geom:x_position>"
       "<geom:y_position unit=\"m\">-2.25</geom:y_position><geom:z_position unit=\"m\">0.125</geom:z_position>"
       "</geom:Vector_Origin_Offset>\n<geom:Quaternion_Plus_Direction><geom:qcos>0.7071067811865476</geom:qcos>"
       "<geom:qsin1>0.0</geom:qsin1><geom:qsin2>0.0</geom:qsin2><geom:qsin3>0.7071067811865476</geom:qsin3>"
       "<geom:rotation_direction>Forward</geom:rotation_direction></geom:Quaternion_Plus_Direction>\n"
       "<geom:Coordinate_Space_Reference><Local_Internal_Reference><local_identifier_reference>SITE_FRAME_" + site +
       "</local_identifier_reference><local_reference_type>to_reference_coordinate_space</local_reference_type>"
       "</Local_Internal_Reference></geom:Coordinate_Space_Reference>\n</geom:Coordinate_Space_Definition>\n";
  s += "<geom:Coordinate_Space_Definition>\n<local_identifier>SITE_FRAME_" + site +
       "</local_identifier>\n<geom:Coordinate_Space_Present>\n" + Pds4Indexed("SITE_FRAME", {{"SITE", p.site}}) +
       "</geom:Coordinate_Space_Present>\n<geom:Vector_Origin_Offset><geom:x_position unit=\"m\">36.5</geom:x_position>"
       "<geom:y_position unit=\"m\">-10.6</geom:y_position><geom:z_position unit=\"m\">-1.1</geom:z_position>"
       "</geom:Vector_Origin_Offset>\n<geom:Coordinate_Space_Reference>\n" +
       Pds4Indexed("SITE_FRAME", {{"SITE", p.site - 1}}) +
       "</geom:Coordinate_Space_Reference>\n</geom:Coordinate_Space_Definition>\n";
  auto motion_counter = [&](int drive_index) {
    return "<geom:Motion_Counter><geom:name>RMC</geom:name><geom:Motion_Counter_Index><geom:index_id>SITE</geom:index_id>"
           "<geom:index_value_number>" + site + "</geom:index_value_number></geom:Motion_Counter_Index>"
           "<geom:Motion_Counter_Index><geom:index_id>DRIVE</geom:index_id><geom:index_value_number>" +
           std::to_string(drive_index) + "</geom:index_value_number></geom:Motion_Counter_Index></geom:Motion_Counter>\n";
  };
  s += motion_counter(p.drive) + "</geom:Geometry_Lander>\n<geom:Geometry_Lander>\n"
       "<geom:geometry_state>Initial</geom:geometry_state>\n" + motion_counter(p.drive - 1) +
       "</geom:Geometry_Lander>\n</geom:Geometry>\n";
  s += "<img:Imaging>\n<Local_Internal_Reference><local_identifier_reference>image</local_identifier_reference>"
       "<local_reference_type>imaging_parameters_to_image_object</local_reference_type></Local_Internal_Reference>\n"
       "<img:Frame><img:frame_id>" + frame_id + "</img:frame_id><img:frame_type_name>Stereo</img:frame_type_name>"
       "</img:Frame>\n<img:Sampling><img:sample_bits>" + std::string(p.sample_bits == 8 ? "8" : "12") +
       "</img:sample_bits></img:Sampling>\n</img:Imaging>\n";
  s += "<img_surface:Surface_Imaging><img_surface:Instrument_Information><img_surface:ops_instrument_key>" + p.instrument +
       "</img_surface:ops_instrument_key></img_surface:Instrument_Information></img_surface:Surface_Imaging>\n";
  s += "<msn:Mission_Information>\n<msn:product_type_name>ECM</msn:product_type_name>\n<msn:spacecraft_clock_start>" +
       p.sclk + "</msn:spacecraft_clock_start>\n<msn:Surface_Mission><msn:start_sol_number>" + std::to_string(p.sol) +
       "</msn:start_sol_number></msn:Surface_Mission>\n</msn:Mission_Information>\n";
  s += "</Discipline_Area>\n</Observation_Area>\n<File_Area_Observational>\n<File><file_name>" + data_file +
       "</file_name></File>\n";
  const bool three_d = p.bands > 1;
  const std::string array = three_d ? "Array_3D_Image" : "Array_2D_Image";
  s += "<" + array + ">\n<local_identifier>image</local_identifier>\n<offset unit=\"byte\">" +
       std::to_string(offset_bytes) + "</offset>\n<axes>" + (three_d ? "3" : "2") +
       "</axes>\n<axis_index_order>Last Index Fastest</axis_index_order>\n<Element_Array><data_type>" + type +
       "</data_type><unit>DN</unit></Element_Array>\n";
  int sequence = 1;
  auto axis = [&](const std::string& name, int elements) {
    s += "<Axis_Array><axis_name>" + name + "</axis_name><elements>" + std::to_string(elements) +
         "</elements><sequence_number>" + std::to_string(sequence++) + "</sequence_number></Axis_Array>\n";
  };
  if (three_d) axis("Band", p.bands);
  axis("Line", p.height);
  axis("Sample", p.width);
  s += "</" + array + ">\n</File_Area_Observational>\n</Product_Observational>\n";
  return s;
}

// A PDS4 label `label_path` and its data file `data_path`: `header_bytes` bytes of 0xEE, then the
// bands one after another (band b with seed + b, so the first is SyntheticSamples(p)).
inline void WriteSyntheticPds4(const std::filesystem::path& label_path, const std::filesystem::path& data_path,
                               const SyntheticProduct& p, std::size_t header_bytes = 0) {
  std::ofstream(label_path, std::ios::binary) << SyntheticPds4Label(p, data_path.filename().string(), header_bytes);
  std::ofstream out(data_path, std::ios::binary);
  const std::string header(header_bytes, '\xee');
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  for (int b = 0; b < p.bands; ++b) {
    SyntheticProduct band = p;
    band.seed = p.seed + static_cast<unsigned>(b);
    const std::vector<std::uint8_t> samples = SyntheticSamples(band);
    out.write(reinterpret_cast<const char*>(samples.data()), static_cast<std::streamsize>(samples.size()));
  }
}

// As Mars 2020 ships them: the data file `data_path` is an image with an attached PDS3 label
// (its own ODL header) and the PDS4 label points past that header.
inline void WriteSyntheticPds4WithOdlHeader(const std::filesystem::path& label_path,
                                            const std::filesystem::path& data_path, const SyntheticProduct& p) {
  const std::size_t header_bytes = WriteSyntheticPds3(data_path, p);
  std::ofstream(label_path, std::ios::binary) << SyntheticPds4Label(p, data_path.filename().string(), header_bytes);
}

}  // namespace rovernav::testing
