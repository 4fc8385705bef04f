#include "io/pds4_label.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlreader.h>

#include "core/error.h"

namespace rovernav::io {
namespace {

// The namespaces of the label's elements (prefixes vary between labels; the URIs do not).
constexpr const char* kPds = "http://pds.nasa.gov/pds4/pds/v1";
constexpr const char* kGeom = "http://pds.nasa.gov/pds4/geom/v1";
constexpr const char* kImg = "http://pds.nasa.gov/pds4/img/v1";
constexpr const char* kImgSurface = "http://pds.nasa.gov/pds4/img_surface/v1";
constexpr const char* kMsn = "http://pds.nasa.gov/pds4/msn/v1";
constexpr const char* kMars2020 = "http://pds.nasa.gov/pds4/mission/mars2020/v1";

// Network access off (no schema or DTD is fetched), entities left unexpanded (no XML_PARSE_NOENT),
// no DTD loaded, libxml2's own size limits kept (no XML_PARSE_HUGE), errors kept out of stderr:
// the one line the user gets is the InputError.
constexpr int kParseOptions = XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING;

void InitLibxml2() {
  static const bool initialised = [] {
    xmlInitParser();  // once, before any thread parses
    return true;
  }();
  (void)initialised;
}

const char* PrefixOf(const char* ns) {
  if (ns == kGeom) return "geom:";
  if (ns == kImg) return "img:";
  if (ns == kImgSurface) return "img_surface:";
  if (ns == kMsn) return "msn:";
  if (ns == kMars2020) return "mars2020:";
  return "";
}

bool IsElement(const xmlNode* node, const char* ns, const char* name) {
  return node && node->type == XML_ELEMENT_NODE && node->ns && node->ns->href &&
         xmlStrEqual(node->ns->href, reinterpret_cast<const xmlChar*>(ns)) &&
         xmlStrEqual(node->name, reinterpret_cast<const xmlChar*>(name));
}

const xmlNode* Child(const xmlNode* parent, const char* ns, const char* name) {
  if (!parent) return nullptr;
  for (const xmlNode* c = parent->children; c; c = c->next) {
    if (IsElement(c, ns, name)) return c;
  }
  return nullptr;
}

std::vector<const xmlNode*> Children(const xmlNode* parent, const char* ns, const char* name) {
  std::vector<const xmlNode*> out;
  if (!parent) return out;
  for (const xmlNode* c = parent->children; c; c = c->next) {
    if (IsElement(c, ns, name)) out.push_back(c);
  }
  return out;
}

class Pds4Parser {
 public:
  explicit Pds4Parser(const std::string& source) : source_(source) {}

  [[noreturn]] void Fail(const std::string& problem) const { throw InputError(source_ + ": " + problem); }

  std::string NameOf(const xmlNode* node) const {
    std::string name = reinterpret_cast<const char*>(node->name);
    if (node->ns && node->ns->href) {
      const std::string href = reinterpret_cast<const char*>(node->ns->href);
      for (const char* ns : {kGeom, kImg, kImgSurface, kMsn, kMars2020}) {
        if (href == ns) return PrefixOf(ns) + name;
      }
    }
    return name;
  }

  // The element's text, trimmed. Entity references are refused rather than expanded.
  std::string Text(const xmlNode* node) const {
    std::string text;
    for (const xmlNode* c = node->children; c; c = c->next) {
      if (c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE) {
        if (c->content) text += reinterpret_cast<const char*>(c->content);
      } else if (c->type == XML_ENTITY_REF_NODE) {
        Fail(NameOf(node) + " holds an entity reference; entities are not expanded");
      }
    }
    const auto first = text.find_first_not_of(" \t\r\n");
    if (first == std::string::npos) return "";
    return text.substr(first, text.find_last_not_of(" \t\r\n") - first + 1);
  }

  std::string TextOf(const xmlNode* parent, const char* ns, const char* name) const {
    const xmlNode* node = Child(parent, ns, name);
    return node ? Text(node) : std::string();
  }

  double Number(const xmlNode* node) const {
    const std::string text = Text(node);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
      Fail(NameOf(node) + " '" + text + "' is not a finite number");
    }
    return value;
  }

  std::optional<double> NumberOf(const xmlNode* parent, const char* ns, const char* name) const {
    const xmlNode* node = Child(parent, ns, name);
    if (!node) return std::nullopt;
    return Number(node);
  }

  // The values of `node`'s children named `names` that are present, in that order.
  std::vector<double> Values(const xmlNode* node, std::span<const char* const> names) const {
    std::vector<double> values;
    for (const char* name : names) {
      if (const xmlNode* c = Child(node, kGeom, name)) values.push_back(Number(c));
    }
    return values;
  }

  Pds4Indices Indices(const xmlNode* parent, const char* element) const {
    Pds4Indices indices;
    for (const xmlNode* index : Children(parent, kGeom, element)) {
      const xmlNode* value = Child(index, kGeom, "index_value_number");
      if (!value) Fail("geom:" + std::string(element) + " has no geom:index_value_number");
      indices.emplace_back(TextOf(index, kGeom, "index_id"), Number(value));
    }
    return indices;
  }

  // A Coordinate_Space_Reference (or _Present): an indexed frame in place, or a local reference.
  void ReadFrameReference(const xmlNode* reference, std::string& frame_type, Pds4Indices& indices,
                          std::string* local_identifier) const {
    if (!reference) return;
    if (const xmlNode* indexed = Child(reference, kGeom, "Coordinate_Space_Indexed")) {
      frame_type = TextOf(indexed, kGeom, "coordinate_space_frame_type");
      indices = Indices(indexed, "Coordinate_Space_Index");
    }
    if (local_identifier) {
      *local_identifier =
          TextOf(Child(reference, kPds, "Local_Internal_Reference"), kPds, "local_identifier_reference");
    }
  }

  Pds4CameraModel ReadCameraModel(const xmlNode* parameters) const {
    Pds4CameraModel model;
    model.type = TextOf(parameters, kGeom, "model_type");
    if (model.type.empty()) Fail("geom:Camera_Model_Parameters has no geom:model_type");
    const std::string element = model.type + "_Model";
    const xmlNode* components = Child(parameters, kGeom, element.c_str());
    if (model.type == "CAHV" || model.type == "CAHVOR" || model.type == "CAHVORE") {
      if (!components) Fail("geom:Camera_Model_Parameters has no geom:" + element);
      struct Component {
        const char* name;
        std::array<const char*, 3> coordinates;  // all null: a single value
      };
      static constexpr std::array<Component, 9> kComponents = {{
          {"Vector_Center", {"x_position", "y_position", "z_position"}},
          {"Vector_Axis", {"x_unit", "y_unit", "z_unit"}},
          {"Vector_Horizontal", {"x_pixel", "y_pixel", "z_pixel"}},
          {"Vector_Vertical", {"x_pixel", "y_pixel", "z_pixel"}},
          {"Vector_Optical", {"x_unit", "y_unit", "z_unit"}},
          {"Radial_Terms", {"c0", "c1", "c2"}},
          {"Entrance_Terms", {"c0", "c1", "c2"}},
          {"cahvore_model_type", {}},
          {"cahvore_model_parameter", {}},
      }};
      for (const Component& c : kComponents) {
        const xmlNode* node = Child(components, kGeom, c.name);
        if (!node) continue;
        model.components.emplace_back(std::string("geom:") + c.name, c.coordinates[0] == nullptr
                                                                          ? std::vector<double>{Number(node)}
                                                                          : Values(node, c.coordinates));
      }
    }
    ReadFrameReference(Child(parameters, kGeom, "Coordinate_Space_Reference"), model.reference_frame,
                       model.reference_indices, nullptr);
    return model;
  }

  Pds4CoordinateSpace ReadCoordinateSpace(const xmlNode* definition) const {
    Pds4CoordinateSpace space;
    for (const xmlNode* id : Children(definition, kPds, "local_identifier")) space.local_identifiers.push_back(Text(id));
    ReadFrameReference(Child(definition, kGeom, "Coordinate_Space_Present"), space.frame_type, space.indices, nullptr);
    if (const xmlNode* offset = Child(definition, kGeom, "Vector_Origin_Offset")) {
      static constexpr std::array<const char*, 3> kXyz = {"x_position", "y_position", "z_position"};
      space.origin_offset_m = Values(offset, kXyz);
    }
    if (const xmlNode* q = Child(definition, kGeom, "Quaternion_Plus_Direction")) {
      static constexpr std::array<const char*, 4> kQuaternion = {"qcos", "qsin1", "qsin2", "qsin3"};
      space.quaternion = Values(q, kQuaternion);
      space.rotation_direction = TextOf(q, kGeom, "rotation_direction");
    }
    ReadFrameReference(Child(definition, kGeom, "Coordinate_Space_Reference"), space.reference_frame_type,
                       space.reference_indices, &space.reference_local_identifier);
    return space;
  }

  Pds4Array ReadArray(const xmlNode* array) const {
    Pds4Array out;
    out.element = reinterpret_cast<const char*>(array->name);
    const xmlNode* offset = Child(array, kPds, "offset");
    if (!offset) Fail(out.element + " has no offset");
    out.offset_bytes = Number(offset);
    out.axis_index_order = TextOf(array, kPds, "axis_index_order");
    const xmlNode* element_array = Child(array, kPds, "Element_Array");
    if (!element_array) Fail(out.element + " has no Element_Array");
    out.data_type = TextOf(element_array, kPds, "data_type");
    out.scaling_factor = NumberOf(element_array, kPds, "scaling_factor");
    out.value_offset = NumberOf(element_array, kPds, "value_offset");
    std::vector<std::pair<double, std::pair<std::string, double>>> axes;  // by sequence_number
    for (const xmlNode* axis : Children(array, kPds, "Axis_Array")) {
      const xmlNode* elements = Child(axis, kPds, "elements");
      const xmlNode* sequence = Child(axis, kPds, "sequence_number");
      if (!elements || !sequence) Fail(out.element + " has an Axis_Array without elements or sequence_number");
      axes.push_back({Number(sequence), {TextOf(axis, kPds, "axis_name"), Number(elements)}});
    }
    std::sort(axes.begin(), axes.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (std::size_t i = 0; i < axes.size(); ++i) {
      if (axes[i].first != static_cast<double>(i + 1)) {
        Fail(out.element + " Axis_Array sequence_numbers are not 1.." + std::to_string(axes.size()));
      }
      out.axes.push_back(axes[i].second);
    }
    return out;
  }

  Pds4Label Parse(const xmlNode* root) const {
    if (!IsElement(root, kPds, "Product_Observational")) {
      Fail("not a PDS4 Product_Observational label (root element " +
           std::string(reinterpret_cast<const char*>(root->name)) + ")");
    }
    Pds4Label label;
    const xmlNode* identification = Child(root, kPds, "Identification_Area");
    label.logical_identifier = TextOf(identification, kPds, "logical_identifier");
    for (const xmlNode* alias : Children(Child(identification, kPds, "Alias_List"), kPds, "Alias")) {
      if (TextOf(alias, kPds, "comment").find("PRODUCT_ID") != std::string::npos) {
        label.product_id = TextOf(alias, kPds, "alternate_id");
        break;
      }
    }

    const xmlNode* observation = Child(root, kPds, "Observation_Area");
    label.start_date_time = TextOf(Child(observation, kPds, "Time_Coordinates"), kPds, "start_date_time");
    for (const xmlNode* component :
         Children(Child(observation, kPds, "Observing_System"), kPds, "Observing_System_Component")) {
      if (TextOf(component, kPds, "type") != "Host") continue;
      label.host_name = TextOf(component, kPds, "name");
      label.host_lid = TextOf(Child(component, kPds, "Internal_Reference"), kPds, "lid_reference");
      break;
    }
    const xmlNode* discipline = Child(observation, kPds, "Discipline_Area");
    label.instrument = TextOf(Child(Child(discipline, kImgSurface, "Surface_Imaging"), kImgSurface,
                                    "Instrument_Information"),
                              kImgSurface, "ops_instrument_key");
    label.frame_id = TextOf(Child(Child(discipline, kImg, "Imaging"), kImg, "Frame"), kImg, "frame_id");
    const xmlNode* mission = Child(discipline, kMsn, "Mission_Information");
    const xmlNode* mars2020 = Child(Child(Child(observation, kPds, "Mission_Area"), kMars2020, "Mars2020_Parameters"),
                                    kMars2020, "Observation_Information");
    label.sclk = TextOf(mission, kMsn, "spacecraft_clock_start");
    if (label.sclk.empty()) label.sclk = TextOf(mars2020, kMars2020, "spacecraft_clock_start");
    label.sol = NumberOf(Child(mission, kMsn, "Surface_Mission"), kMsn, "start_sol_number");
    if (!label.sol) label.sol = NumberOf(mars2020, kMars2020, "sol_number");

    // The geometry that carries the camera model (the first, "Telemetry" in Mars 2020 EDRs).
    const std::vector<const xmlNode*> landers = Children(Child(discipline, kGeom, "Geometry"), kGeom, "Geometry_Lander");
    const xmlNode* lander = landers.empty() ? nullptr : landers.front();
    for (const xmlNode* l : landers) {
      if (Child(l, kGeom, "Camera_Model_Parameters")) {
        lander = l;
        break;
      }
    }
    if (lander) {
      label.geometry_state = TextOf(lander, kGeom, "geometry_state");
      if (const xmlNode* parameters = Child(lander, kGeom, "Camera_Model_Parameters")) {
        label.model = ReadCameraModel(parameters);
      }
      label.motion_counter = Indices(Child(lander, kGeom, "Motion_Counter"), "Motion_Counter_Index");
      for (const xmlNode* definition : Children(lander, kGeom, "Coordinate_Space_Definition")) {
        label.coordinate_spaces.push_back(ReadCoordinateSpace(definition));
      }
    }

    const std::vector<const xmlNode*> file_areas = Children(root, kPds, "File_Area_Observational");
    label.file_areas = file_areas.size();
    if (!file_areas.empty()) {
      label.file_name = TextOf(Child(file_areas.front(), kPds, "File"), kPds, "file_name");
      for (const xmlNode* c = file_areas.front()->children; c; c = c->next) {
        if (IsElement(c, kPds, "Array_2D_Image") || IsElement(c, kPds, "Array_3D_Image")) {
          label.arrays.push_back(ReadArray(c));
        }
      }
    }
    return label;
  }

 private:
  const std::string& source_;
};

struct DocFree {
  void operator()(xmlDoc* doc) const { xmlFreeDoc(doc); }
};
struct ContextFree {
  void operator()(xmlParserCtxt* context) const { xmlFreeParserCtxt(context); }
};
struct ReaderFree {
  void operator()(xmlTextReader* reader) const { xmlFreeTextReader(reader); }
};

}  // namespace

Pds4Label ParsePds4Label(std::string_view xml, const std::string& source) {
  const Pds4Parser parser(source);
  if (xml.size() > kMaxPds4LabelBytes) {
    parser.Fail("label is " + std::to_string(xml.size()) + " bytes, more than a PDS4 label holds (" +
                std::to_string(kMaxPds4LabelBytes) + ")");
  }
  InitLibxml2();
  const std::unique_ptr<xmlParserCtxt, ContextFree> context(xmlNewParserCtxt());
  if (!context) throw std::bad_alloc();
  const std::unique_ptr<xmlDoc, DocFree> doc(
      xmlCtxtReadMemory(context.get(), xml.data(), static_cast<int>(xml.size()), nullptr, nullptr, kParseOptions));
  if (!doc || !context->wellFormed) {
    const xmlError* error = xmlCtxtGetLastError(context.get());
    std::string message = error && error->message ? error->message : "not well-formed";
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
    for (char& c : message) c = c == '\n' ? ' ' : c;
    const int line = error ? error->line : 0;
    parser.Fail("XML label does not parse: " + message + (line > 0 ? " (line " + std::to_string(line) + ")" : ""));
  }
  // PDS4 labels carry no DTD; one that does could declare entities.
  if (doc->intSubset) parser.Fail("XML label has a DOCTYPE; PDS4 labels have none");
  const xmlNode* root = xmlDocGetRootElement(doc.get());
  if (!root) parser.Fail("XML label has no root element");
  return parser.Parse(root);
}

bool LooksLikePds4Label(std::span<const std::uint8_t> head) {
  if (head.empty() || head.size() > kMaxPds4LabelBytes) return false;
  InitLibxml2();
  const std::unique_ptr<xmlTextReader, ReaderFree> reader(xmlReaderForMemory(
      reinterpret_cast<const char*>(head.data()), static_cast<int>(head.size()), nullptr, nullptr, kParseOptions));
  if (!reader) return false;
  // The first element decides; what follows it (perhaps cut off by `head`) is not read.
  while (xmlTextReaderRead(reader.get()) == 1) {
    if (xmlTextReaderNodeType(reader.get()) != XML_READER_TYPE_ELEMENT) continue;
    const xmlChar* name = xmlTextReaderConstLocalName(reader.get());
    const xmlChar* ns = xmlTextReaderConstNamespaceUri(reader.get());
    return name && ns && xmlStrEqual(name, reinterpret_cast<const xmlChar*>("Product_Observational")) &&
           xmlStrEqual(ns, reinterpret_cast<const xmlChar*>(kPds));
  }
  return false;
}

}  // namespace rovernav::io
