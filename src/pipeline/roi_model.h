#pragma once
// Which ROI model a `rovernav roi` run uses: trained from the simulator's labels and stored
// (--train-from), copied from another store (--model-store), or one already stored (--model).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "roi/knn_classifier.h"
#include "store/roi_table.h"
#include "store/store.h"

namespace rovernav::pipeline {

struct RoiModelChoice {
  std::string name = "default";  // model name in roi_models (unique per side)
  std::string train_from;        // simulator output folder: train on its labels, store under name
  std::string model_store;       // another store: copy its model of that name into this one
};

struct RoiModelSummary {
  std::int64_t model_id = 0;     // 0 until stored
  std::string name, feature_set, origin;  // origin: "trained", "copied" or "stored"
  int k = 0;
  double loo_accuracy = 0;
  int training_samples = 0;
  std::string provenance;        // JSON
};

struct TrainedModel {
  roi::TrainResult result;
  std::string provenance_json;
};

struct ResolvedModel {
  roi::KnnModel model;
  RoiModelSummary summary;
  std::optional<store::RoiModelRecord> pending;  // trained or copied: the caller inserts it in its transaction
};

// InputError naming the store when the model exists already (training), is missing, or is malformed.
ResolvedModel ResolveRoiModel(store::Store& store, const std::string& side, const RoiModelChoice& choice,
                              const std::function<TrainedModel()>& train);

}  // namespace rovernav::pipeline
