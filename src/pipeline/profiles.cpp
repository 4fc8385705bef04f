#include "pipeline/profiles.h"

#include "core/error.h"
#include "pipeline/stage_config.h"

namespace rovernav::pipeline {

namespace {

template <typename T>
void CheckSection(const nlohmann::json& section, const std::string& source) {
  T options;
  config::FromJson(section, source, options);
}

}  // namespace

std::vector<std::string> ShippedProfileNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : ShippedProfileTexts()) names.push_back(name);
  return names;
}

nlohmann::json ShippedProfile(const std::string& name, const std::string& where) {
  for (const auto& [shipped, text] : ShippedProfileTexts()) {
    if (shipped != name) continue;
    nlohmann::json profile = nlohmann::json::parse(text);
    ValidateProfile(profile, "datasets/profiles/" + name + ".json");
    return profile;
  }
  std::string known;
  for (const std::string& n : ShippedProfileNames()) known += (known.empty() ? "" : ", ") + n;
  throw InputError(where + ": no sensor profile named '" + name + "' (shipped: " + known + ")");
}

void ValidateProfile(const nlohmann::json& profile, const std::string& source) {
  if (!profile.is_object()) throw InputError(source + ": a profile is a JSON object");
  for (const auto& [key, value] : profile.items()) {
    const std::string where = source + ": " + key;
    if (key == "description") {
      if (!value.is_string()) throw InputError(where + ": expected a string");
    } else if (key == "vo") {
      CheckSection<VoRunOptions>(value, where);
    } else if (key == "map") {
      CheckSection<MapRunOptions>(value, where);
    } else if (key == "hazard") {
      CheckSection<HazardRunOptions>(value, where);
    } else if (key == "roi") {
      CheckSection<RoiConfig>(value, where);
    } else if (key == "localize") {
      CheckSection<LocalizeRunOptions>(value, where);
    } else {
      throw InputError(where + ": unknown section (description, vo, map, hazard, roi, localize)");
    }
  }
}

StageRig ResolveStageRig(store::Store& store, const std::string& traverse, const std::string& rig) {
  const store::TraverseRecord t = store.ResolveTraverse(traverse);
  const store::RigRecord r = store.ResolveRig(t, rig);
  StageRig out;
  out.traverse = t.name;
  out.rig = r.rig.name;
  out.profile = r.profile;
  if (!r.profile.empty()) {
    const std::string source = store.db().path() + ": profile '" + r.profile + "' of rig '" + r.rig.name + "'";
    try {
      out.profile_json = nlohmann::json::parse(r.profile_json);
    } catch (const nlohmann::json::exception& e) {
      throw StoreError(source + ": not valid JSON (" + e.what() + ")");
    }
    ValidateProfile(out.profile_json, source);
  }
  return out;
}

}  // namespace rovernav::pipeline
