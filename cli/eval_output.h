#pragma once
// Output helpers shared by the `rovernav eval` commands.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "eval/recall_bins.h"

namespace rovernav::cli {

// [{"min": a, "max": b or null (open), "truth": n, "found": m, "recall": m / n or null (n = 0)}, ...]
inline nlohmann::json RecallBinsJson(const std::vector<eval::RecallBin>& bins) {
  nlohmann::json out = nlohmann::json::array();
  for (const eval::RecallBin& b : bins) {
    out.push_back({{"min", b.min},
                   {"max", std::isfinite(b.max) ? nlohmann::json(b.max) : nlohmann::json(nullptr)},
                   {"truth", b.truth},
                   {"found", b.found},
                   {"recall", b.Recall() ? nlohmann::json(*b.Recall()) : nlohmann::json(nullptr)}});
  }
  return out;
}

// One line per bin: "<label> 0.50-1.00 m: 0.812 (13 of 16)", "n/a (0 of 0)" for an empty bin.
inline void PrintRecallBins(const std::string& label, const std::vector<eval::RecallBin>& bins) {
  for (const eval::RecallBin& b : bins) {
    char range[64];
    if (std::isfinite(b.max)) {
      std::snprintf(range, sizeof range, "%.2f-%.2f", b.min, b.max);
    } else {
      std::snprintf(range, sizeof range, ">= %.2f", b.min);
    }
    char recall[32] = "n/a";
    if (const auto r = b.Recall()) std::snprintf(recall, sizeof recall, "%.3f", *r);
    std::printf("%s %s m: %s (%d of %d)\n", label.c_str(), range, recall, b.found, b.truth);
  }
}

}  // namespace rovernav::cli
