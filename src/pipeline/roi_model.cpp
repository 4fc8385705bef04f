#include "pipeline/roi_model.h"

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace rovernav::pipeline {

namespace {

// A model's provenance as JSON (a stored text that is not JSON stays a string).
nlohmann::json ProvenanceJson(const std::string& provenance) {
  try {
    return nlohmann::json::parse(provenance);
  } catch (const nlohmann::json::exception&) {
    return provenance;
  }
}

}  // namespace

ResolvedModel ResolveRoiModel(store::Store& store, const std::string& side, const RoiModelChoice& choice,
                              const std::function<TrainedModel()>& train) {
  if (choice.name.empty()) throw InputError("--model: empty model name");
  if (!choice.train_from.empty() && !choice.model_store.empty())
    throw InputError("--train-from and --model-store exclude each other");
  ResolvedModel out;
  const std::string what = store.db().path() + ": " + side + " ROI model '" + choice.name + "'";
  const std::optional<store::RoiModelRecord> here = store::FindRoiModel(store, side, choice.name);
  store::RoiModelRecord record;
  if (!choice.train_from.empty()) {
    if (here) throw InputError(what + " exists already; train under another --model name");
    TrainedModel trained = train();
    out.model = trained.result.model;
    record.side = side;
    record.name = choice.name;
    record.feature_set = roi::FeatureSetName(out.model.feature_set);
    record.k = out.model.k;
    record.loo_accuracy = out.model.loo_accuracy;
    record.provenance = trained.provenance_json;
    record.model = out.model.Serialize();
    out.summary.origin = "trained";
    out.pending = record;
  } else if (!choice.model_store.empty()) {
    if (!std::filesystem::exists(choice.model_store)) throw InputError(choice.model_store + ": no such store");
    store::Store other(choice.model_store, store::OpenMode::kReadOnly);
    std::optional<store::RoiModelRecord> there = store::FindRoiModel(other, side, choice.name);
    if (!there) throw InputError(choice.model_store + ": no " + side + " ROI model '" + choice.name + "'");
    out.model = roi::KnnModel::Deserialize(there->model, choice.model_store + " roi_models " + choice.name);
    if (here) {
      if (here->model != there->model) throw InputError(what + " exists already and differs from " + choice.model_store + "'s");
      record = *here;
      out.summary.origin = "stored";
      out.summary.model_id = here->model_id;
    } else {
      record = *there;
      const nlohmann::json provenance = {{"copied_from", std::filesystem::absolute(choice.model_store).string()},
                                         {"original_model_id", there->model_id},
                                         {"original", ProvenanceJson(there->provenance)}};
      record.provenance = provenance.dump();
      out.summary.origin = "copied";
      out.pending = record;
    }
  } else if (!here && choice.name == RoiModelChoice{}.name && ShippedRoiModel(side)) {
    // A fresh store: the model the project ships, stored under "default" so that later runs reuse it.
    const store::RoiModelRecord shipped = *ShippedRoiModel(side);
    out.model = roi::KnnModel::Deserialize(shipped.model, "datasets/models/" + side + ".json");
    record = shipped;
    record.name = choice.name;
    const nlohmann::json provenance = {{"shipped", "datasets/models/" + side + ".json"},
                                       {"original", ProvenanceJson(shipped.provenance)}};
    record.provenance = provenance.dump();
    out.summary.origin = "shipped";
    out.pending = record;
  } else {
    if (!here)
      throw InputError(what + " is not stored; train one with --train-from SIMDIR or copy one with --model-store");
    record = *here;
    out.model = roi::KnnModel::Deserialize(here->model, what);
    out.summary.origin = "stored";
    out.summary.model_id = here->model_id;
  }
  out.summary.name = choice.name;
  out.summary.feature_set = record.feature_set;
  out.summary.k = record.k;
  out.summary.loo_accuracy = record.loo_accuracy;
  out.summary.training_samples = out.model.train.rows;
  out.summary.provenance = record.provenance;
  return out;
}

nlohmann::json RoiModelFileJson(const store::RoiModelRecord& record) {
  return {{"format", "rovernav-roi-model/1"},       {"side", record.side},         {"name", record.name},
          {"feature_set", record.feature_set},         {"k", record.k},               {"loo_accuracy", record.loo_accuracy},
          {"provenance", ProvenanceJson(record.provenance)}, {"model", nlohmann::json::from_cbor(record.model)}};
}

store::RoiModelRecord RoiModelFromFileJson(const nlohmann::json& file, const std::string& source) {
  if (!file.is_object() || file.value("format", "") != "rovernav-roi-model/1")
    throw InputError(source + ": not a rovernav ROI model file (format rovernav-roi-model/1)");
  store::RoiModelRecord record;
  try {
    record.side = file.at("side").get<std::string>();
    record.name = file.at("name").get<std::string>();
    record.feature_set = file.at("feature_set").get<std::string>();
    record.k = file.at("k").get<int>();
    record.loo_accuracy = file.at("loo_accuracy").get<double>();
    const nlohmann::json& provenance = file.at("provenance");
    record.provenance = provenance.is_string() ? provenance.get<std::string>() : provenance.dump();
    record.model = nlohmann::json::to_cbor(file.at("model"));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(source + ": " + e.what());
  }
  if (record.side != "orbital" && record.side != "rover") throw InputError(source + ": side must be orbital or rover");
  const roi::KnnModel model = roi::KnnModel::Deserialize(record.model, source);  // checks the model
  if (roi::FeatureSetName(model.feature_set) != record.feature_set || model.k != record.k)
    throw InputError(source + ": feature_set or k differ from the model's");
  return record;
}

nlohmann::json ExportRoiModel(store::Store& store, const std::string& side, const std::string& name) {
  const std::optional<store::RoiModelRecord> record = store::FindRoiModel(store, side, name);
  if (!record) throw InputError(store.db().path() + ": no " + side + " ROI model '" + name + "'");
  return RoiModelFileJson(*record);
}

std::optional<store::RoiModelRecord> ShippedRoiModel(const std::string& side) {
  // Parsed once per process: the files hold thousands of training vectors.
  static std::map<std::string, std::optional<store::RoiModelRecord>> parsed;
  if (const auto it = parsed.find(side); it != parsed.end()) return it->second;
  std::optional<store::RoiModelRecord>& result = parsed[side];
  for (const auto& [name, text] : ShippedModelTexts()) {
    if (name != side) continue;
    const std::string source = "datasets/models/" + name + ".json";
    nlohmann::json file;
    try {
      file = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw StoreError(source + ": not valid JSON (" + e.what() + ")");
    }
    store::RoiModelRecord record = RoiModelFromFileJson(file, source);
    if (record.side != side) throw StoreError(source + ": holds a " + record.side + " model");
    result = std::move(record);
  }
  return result;
}

}  // namespace rovernav::pipeline
