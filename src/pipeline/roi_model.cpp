#include "pipeline/roi_model.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"

namespace rovernav::pipeline {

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
      nlohmann::json provenance = {{"copied_from", std::filesystem::absolute(choice.model_store).string()},
                                   {"original_model_id", there->model_id}};
      try {
        provenance["original"] = nlohmann::json::parse(there->provenance);
      } catch (const nlohmann::json::exception&) {
        provenance["original"] = there->provenance;
      }
      record.provenance = provenance.dump();
      out.summary.origin = "copied";
      out.pending = record;
    }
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

}  // namespace rovernav::pipeline
