#pragma once
// JSON for the typed configurations of config.h (nlohmann_json): write a struct, read a partial
// object over it, describe its keys, and find the first key where two configurations differ.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.h"

namespace rovernav::config {

using VisitFunction = std::function<void(Visitor&)>;

// Every field, defaults included; NaN numbers as null.
nlohmann::json WriteJson(const VisitFunction& visit);
// The fields present in `object` replace the struct's; the others keep their values. InputError
// "<source>: <key>: <problem>" for an unknown key, a value of the wrong type or out of range.
void ReadJson(const nlohmann::json& object, const std::string& source, const VisitFunction& visit);
std::vector<KeyDescription> Describe(const VisitFunction& visit);

template <typename T>
nlohmann::json ToJson(const T& options) {
  T copy = options;
  return WriteJson([&copy](Visitor& v) { Visit(v, copy); });
}
template <typename T>
void FromJson(const nlohmann::json& object, const std::string& source, T& options) {
  ReadJson(object, source, [&options](Visitor& v) { Visit(v, options); });
}
template <typename T>
std::vector<KeyDescription> DescribeKeys(const T& defaults) {
  T copy = defaults;
  return Describe([&copy](Visitor& v) { Visit(v, copy); });
}

// A file holding one JSON object; InputError naming the file when it cannot be read or parsed.
nlohmann::json ReadJsonFile(const std::string& path);

// The first key (dotted, in the order of `a`, then keys only `b` has) whose values differ; empty when equal.
std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b);

// The markdown table of docs/config.md for one configuration.
std::string MarkdownTable(const std::vector<KeyDescription>& keys);

}  // namespace rovernav::config
