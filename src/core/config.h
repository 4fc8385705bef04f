#pragma once
// Typed configuration (issue 26): an Options struct lists its fields once, through a
// `void Visit(config::Visitor&, Options&)` beside it (src/<module>/options_json.h), each field with
// its key, unit, range and a one-line meaning. The same list writes the struct as JSON, reads a
// partial JSON object over it (unknown keys and values out of range are errors naming the key),
// and describes every key for docs/config.md. Ceres' Options-with-a-comment idea, made checkable.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rovernav::config {

// Allowed values of a number: [min, max], either end open or unbounded.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;

  bool Contains(double value) const;
  std::string Describe() const;  // "[0, 1]", "> 0", ">= 1", "any"
};
inline Range Any() { return {}; }
inline Range AtLeast(double min) { return {min, std::numeric_limits<double>::infinity(), false, false}; }
inline Range Above(double min) { return {min, std::numeric_limits<double>::infinity(), true, false}; }
inline Range Between(double min, double max) { return {min, max, false, false}; }

class Visitor {
 public:
  virtual ~Visitor() = default;

  // A nested object: body() visits its fields.
  template <typename Body>
  void Section(const char* key, const char* doc, Body&& body) {
    Begin(key, doc);
    body();
    End();
  }
  // nullable: JSON null stands for NaN ("not given": the stage picks, e.g. from the model).
  virtual void Number(const char* key, double& value, const char* unit, Range range, const char* doc,
                      bool nullable = false) = 0;
  template <typename Int>
  void Integer(const char* key, Int& value, const char* unit, Range range, const char* doc) {
    long long wide = static_cast<long long>(value);
    IntegerImpl(key, wide, unit, range, doc);
    value = static_cast<Int>(wide);
  }
  virtual void Flag(const char* key, bool& value, const char* doc) = 0;
  // One of names; value is an enum whose values pair with them.
  template <typename Enum>
  void Choice(const char* key, Enum& value, const std::vector<std::pair<Enum, const char*>>& names, const char* doc) {
    std::vector<std::string> labels;
    int index = 0;
    for (std::size_t i = 0; i < names.size(); ++i) {
      labels.push_back(names[i].second);
      if (names[i].first == value) index = static_cast<int>(i);
    }
    ChoiceImpl(key, index, labels, doc);
    value = names[static_cast<std::size_t>(index)].first;
  }
  // A list of numbers, each in range; size_exact > 0: exactly that many, else at least size_min.
  virtual void Numbers(const char* key, std::vector<double>& values, const char* unit, Range range, const char* doc,
                       std::size_t size_min = 0, std::size_t size_exact = 0) = 0;
  // A list of strings, each one of allowed (empty: any).
  virtual void Strings(const char* key, std::vector<std::string>& values, const std::vector<std::string>& allowed,
                       const char* doc, std::size_t size_min = 0) = 0;
  // A reader turns a non-empty problem into an error naming this key; other visitors ignore it.
  virtual void Check(const char* /*key*/, const std::string& /*problem*/) {}

 protected:
  virtual void Begin(const char* key, const char* doc) = 0;
  virtual void End() = 0;
  virtual void IntegerImpl(const char* key, long long& value, const char* unit, Range range, const char* doc) = 0;
  virtual void ChoiceImpl(const char* key, int& index, const std::vector<std::string>& names, const char* doc) = 0;
};

// A list of integers through Numbers (each must be whole).
template <typename Int>
void IntegerList(Visitor& v, const char* key, std::vector<Int>& values, const char* unit, Range range, const char* doc,
                 std::size_t size_min = 0) {
  std::vector<double> wide(values.begin(), values.end());
  v.Numbers(key, wide, unit, range, doc, size_min);
  std::string problem;
  for (double x : wide)
    if (x != std::floor(x)) problem = "expected whole numbers";
  v.Check(key, problem);
  values.assign(wide.begin(), wide.end());
}

// One row of docs/config.md.
struct KeyDescription {
  std::string key;    // dotted path: "detector.min_ncc"
  std::string type;   // number, integer, flag, choice, list of numbers, list of strings
  std::string unit;
  std::string default_value;  // as JSON
  std::string range;  // Range::Describe, or the choices
  std::string doc;
};

}  // namespace rovernav::config
