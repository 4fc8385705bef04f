#include "core/config_json.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"

namespace rovernav::config {

bool Range::Contains(double value) const {
  if (std::isnan(value)) return false;
  if (min_open ? !(value > min) : !(value >= min)) return false;
  if (max_open ? !(value < max) : !(value <= max)) return false;
  return true;
}

namespace {

std::string Format(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

std::string Range::Describe() const {
  const bool has_min = std::isfinite(min), has_max = std::isfinite(max);
  if (has_min && has_max)
    return std::string(min_open ? "(" : "[") + Format(min) + ", " + Format(max) + (max_open ? ")" : "]");
  if (has_min) return (min_open ? "> " : ">= ") + Format(min);
  if (has_max) return (max_open ? "< " : "<= ") + Format(max);
  return "any";
}

namespace {

std::string Join(const std::vector<std::string>& path, const char* key) {
  std::string out;
  for (const std::string& p : path) out += p + ".";
  return out + key;
}

class JsonWriter : public Visitor {
 public:
  nlohmann::json result = nlohmann::json::object();

  void Number(const char* key, double& value, const char*, Range, const char*, bool) override {
    Top()[key] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  }
  void Flag(const char* key, bool& value, const char*) override { Top()[key] = value; }
  void Numbers(const char* key, std::vector<double>& values, const char*, Range, const char*, std::size_t,
               std::size_t) override {
    Top()[key] = values;
  }
  void Strings(const char* key, std::vector<std::string>& values, const std::vector<std::string>&, const char*,
               std::size_t) override {
    Top()[key] = values;
  }

 protected:
  void Begin(const char* key, const char*) override {
    Top()[key] = nlohmann::json::object();
    stack_.push_back(&Top()[key]);
  }
  void End() override { stack_.pop_back(); }
  void IntegerImpl(const char* key, long long& value, const char*, Range, const char*) override { Top()[key] = value; }
  void ChoiceImpl(const char* key, int& index, const std::vector<std::string>& names, const char*) override {
    Top()[key] = names[static_cast<std::size_t>(index)];
  }

 private:
  nlohmann::json& Top() { return stack_.empty() ? result : *stack_.back(); }
  std::vector<nlohmann::json*> stack_;
};

class JsonReader : public Visitor {
 public:
  JsonReader(const nlohmann::json& object, std::string source) : source_(std::move(source)) {
    if (!object.is_object()) Fail("", "expected a JSON object, not " + std::string(object.type_name()));
    levels_.push_back({&object, {}});
  }

  void Finish() { CheckUnknown(); }

  void Number(const char* key, double& value, const char*, Range range, const char*, bool nullable) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    if (j->is_null() && nullable) {
      value = std::nan("");
      return;
    }
    if (!j->is_number()) Fail(key, "expected a number" + std::string(nullable ? " or null" : "") + ", not " + Dump(*j));
    const double x = j->get<double>();
    if (!range.Contains(x)) Fail(key, Format(x) + " is outside " + range.Describe());
    value = x;
  }
  void Flag(const char* key, bool& value, const char*) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_boolean()) Fail(key, "expected true or false, not " + Dump(*j));
    value = j->get<bool>();
  }
  void Numbers(const char* key, std::vector<double>& values, const char*, Range range, const char*,
               std::size_t size_min, std::size_t size_exact) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_array()) Fail(key, "expected a list of numbers, not " + Dump(*j));
    if (size_exact > 0 && j->size() != size_exact)
      Fail(key, "expected " + std::to_string(size_exact) + " numbers, not " + std::to_string(j->size()));
    if (j->size() < size_min) Fail(key, "expected at least " + std::to_string(size_min) + " numbers");
    std::vector<double> read;
    for (const nlohmann::json& e : *j) {
      if (!e.is_number()) Fail(key, "expected a list of numbers, found " + Dump(e));
      const double x = e.get<double>();
      if (!range.Contains(x)) Fail(key, Format(x) + " is outside " + range.Describe());
      read.push_back(x);
    }
    values = read;
  }
  void Strings(const char* key, std::vector<std::string>& values, const std::vector<std::string>& allowed, const char*,
               std::size_t size_min) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_array()) Fail(key, "expected a list of strings, not " + Dump(*j));
    if (j->size() < size_min) Fail(key, "expected at least " + std::to_string(size_min) + " strings");
    std::vector<std::string> read;
    for (const nlohmann::json& e : *j) {
      if (!e.is_string()) Fail(key, "expected a list of strings, found " + Dump(e));
      const std::string s = e.get<std::string>();
      if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end())
        Fail(key, "'" + s + "' is not one of " + JoinNames(allowed));
      read.push_back(s);
    }
    values = read;
  }
  void Check(const char* key, const std::string& problem) override {
    if (!problem.empty() && Present(key)) Fail(key, problem);
  }

 protected:
  void Begin(const char* key, const char*) override {
    const nlohmann::json* j = Find(key);
    if (j != nullptr && !j->is_object()) Fail(key, "expected an object, not " + Dump(*j));
    path_.push_back(key);
    levels_.push_back({j, {}});
  }
  void End() override {
    CheckUnknown();
    levels_.pop_back();
    path_.pop_back();
  }
  void IntegerImpl(const char* key, long long& value, const char*, Range range, const char*) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    if (!j->is_number_integer()) Fail(key, "expected a whole number, not " + Dump(*j));
    const double x = j->get<double>();
    if (!range.Contains(x)) Fail(key, Format(x) + " is outside " + range.Describe());
    value = j->get<long long>();
  }
  void ChoiceImpl(const char* key, int& index, const std::vector<std::string>& names, const char*) override {
    const nlohmann::json* j = Find(key);
    if (j == nullptr) return;
    const auto it = j->is_string() ? std::find(names.begin(), names.end(), j->get<std::string>()) : names.end();
    if (it == names.end()) Fail(key, Dump(*j) + " is not one of " + JoinNames(names));
    index = static_cast<int>(it - names.begin());
  }

 private:
  struct Level {
    const nlohmann::json* object;  // nullptr: the section is absent
    std::set<std::string> seen;
  };

  const nlohmann::json* Find(const char* key) {
    Level& level = levels_.back();
    level.seen.insert(key);
    if (level.object == nullptr) return nullptr;
    const auto it = level.object->find(key);
    return it == level.object->end() ? nullptr : &*it;
  }
  bool Present(const char* key) const {
    const Level& level = levels_.back();
    return level.object != nullptr && level.object->contains(key);
  }
  void CheckUnknown() {
    const Level& level = levels_.back();
    if (level.object == nullptr) return;
    for (const auto& item : level.object->items())
      if (level.seen.count(item.key()) == 0) Fail(item.key().c_str(), "unknown key");
  }
  [[noreturn]] void Fail(const char* key, const std::string& problem) const {
    const std::string where = *key == '\0' && path_.empty() ? "" : Join(path_, key) + ": ";
    throw InputError(source_ + ": " + where + problem);
  }
  static std::string Dump(const nlohmann::json& j) {
    std::string s = j.dump();
    return s.size() > 40 ? s.substr(0, 37) + "..." : s;
  }
  static std::string JoinNames(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
  }

  std::string source_;
  std::vector<std::string> path_;
  std::vector<Level> levels_;
};

class Describer : public Visitor {
 public:
  std::vector<KeyDescription> rows;

  void Number(const char* key, double& value, const char* unit, Range range, const char* doc, bool nullable) override {
    Add(key, "number", unit, std::isfinite(value) ? nlohmann::json(value).dump() : "null",
        range.Describe() + (nullable ? ", or null" : ""), doc);
  }
  void Flag(const char* key, bool& value, const char* doc) override {
    Add(key, "flag", "", value ? "true" : "false", "true, false", doc);
  }
  void Numbers(const char* key, std::vector<double>& values, const char* unit, Range range, const char* doc,
               std::size_t size_min, std::size_t size_exact) override {
    std::string count = size_exact > 0 ? std::to_string(size_exact) + " values" : "";
    if (size_exact == 0 && size_min > 0) count = "at least " + std::to_string(size_min);
    Add(key, "list of numbers", unit, nlohmann::json(values).dump(), range.Describe() + (count.empty() ? "" : "; " + count),
        doc);
  }
  void Strings(const char* key, std::vector<std::string>& values, const std::vector<std::string>& allowed,
               const char* doc, std::size_t) override {
    std::string choices;
    for (const std::string& a : allowed) choices += (choices.empty() ? "" : ", ") + a;
    Add(key, "list of strings", "", nlohmann::json(values).dump(), choices.empty() ? "any" : choices, doc);
  }

 protected:
  void Begin(const char* key, const char*) override { path_.push_back(key); }
  void End() override { path_.pop_back(); }
  void IntegerImpl(const char* key, long long& value, const char* unit, Range range, const char* doc) override {
    Add(key, "integer", unit, std::to_string(value), range.Describe(), doc);
  }
  void ChoiceImpl(const char* key, int& index, const std::vector<std::string>& names, const char* doc) override {
    std::string choices;
    for (const std::string& n : names) choices += (choices.empty() ? "" : ", ") + n;
    Add(key, "choice", "", "\"" + names[static_cast<std::size_t>(index)] + "\"", choices, doc);
  }

 private:
  void Add(const char* key, const char* type, const char* unit, const std::string& value, const std::string& range,
           const char* doc) {
    rows.push_back({Join(path_, key), type, unit, value, range, doc});
  }
  std::vector<std::string> path_;
};

void Differences(const nlohmann::json& a, const nlohmann::json& b, const std::string& prefix, std::string& first) {
  if (!first.empty()) return;
  if (a.is_object() && b.is_object()) {
    for (const auto& item : a.items()) {
      const std::string key = prefix + item.key();
      if (!b.contains(item.key())) {
        first = key;
        return;
      }
      Differences(item.value(), b.at(item.key()), key + ".", first);
      if (!first.empty()) return;
    }
    for (const auto& item : b.items())
      if (!a.contains(item.key())) {
        first = prefix + item.key();
        return;
      }
    return;
  }
  if (a != b) first = prefix.empty() ? "(the whole configuration)" : prefix.substr(0, prefix.size() - 1);
}

}  // namespace

nlohmann::json WriteJson(const VisitFunction& visit) {
  JsonWriter writer;
  visit(writer);
  return writer.result;
}

void ReadJson(const nlohmann::json& object, const std::string& source, const VisitFunction& visit) {
  JsonReader reader(object, source);
  visit(reader);
  reader.Finish();
}

std::vector<KeyDescription> Describe(const VisitFunction& visit) {
  Describer describer;
  visit(describer);
  return describer.rows;
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadFileText(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for 1e99999
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw InputError(path + ": expected a JSON object, not " + std::string(j.type_name()));
  return j;
}

std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b) {
  std::string first;
  Differences(a, b, "", first);
  return first;
}

std::string MarkdownTable(const std::vector<KeyDescription>& keys) {
  std::string out = "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const KeyDescription& k : keys) {
    std::string doc = k.doc;
    std::replace(doc.begin(), doc.end(), '|', '/');
    out += "| `" + k.key + "` | " + k.type + " | " + (k.unit.empty() ? "-" : k.unit) + " | `" + k.default_value +
           "` | " + k.range + " | " + doc + " |\n";
  }
  return out;
}

}  // namespace rovernav::config
