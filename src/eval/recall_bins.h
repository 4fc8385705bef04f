#pragma once
// Recall split by the size of the truth objects (a rock's diameter, a rock's height), so that an
// evaluation shows where its misses are: at the size limit or everywhere. Used by `eval roi` and
// `eval hazard`.
#include <limits>
#include <optional>
#include <vector>

namespace rovernav::eval {

struct RecallBin {
  double min = 0;                                         // the bin is [min, max)
  double max = std::numeric_limits<double>::infinity();
  int truth = 0, found = 0;
  // found / truth; none for an empty bin (no truth object of that size: recall is undefined, not 0).
  std::optional<double> Recall() const {
    if (truth <= 0) return std::nullopt;
    return static_cast<double>(found) / truth;
  }
};

// Bins between consecutive increasing edges, the last one open: {a, b, c} -> [a, b), [b, c), [c, inf).
// Edges not above the previous one are skipped.
inline std::vector<RecallBin> MakeRecallBins(const std::vector<double>& edges) {
  std::vector<RecallBin> bins;
  for (double edge : edges) {
    if (!bins.empty() && !(edge > bins.back().min)) continue;
    if (!bins.empty()) bins.back().max = edge;
    bins.push_back({edge});
  }
  return bins;
}

// Counts one truth object of this size; sizes below the first edge fall in no bin.
inline void CountRecall(std::vector<RecallBin>& bins, double size, bool found) {
  for (RecallBin& b : bins) {
    if (size >= b.min && size < b.max) {
      ++b.truth;
      b.found += found;
      return;
    }
  }
}

}  // namespace rovernav::eval
