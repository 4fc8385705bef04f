#pragma once
// The sols a stage runs over (`--sol N` or `--sol A-B`, docs/cli.md): one sol, or an inclusive
// range, so that one `rovernav batch` task can cover several sols (docs/batch.md, sols_per_task).
#include <optional>
#include <string>

namespace rovernav::pipeline {

struct SolRange {
  int first = 0;
  int last = 0;  // inclusive; == first for one sol
  bool Contains(int sol) const { return sol >= first && sol <= last; }
  bool Overlaps(const SolRange& other) const { return first <= other.last && other.first <= last; }
  std::string Describe() const { return (first == last ? "sol " : "sols ") + ToString(); }  // "sol 3", "sols 3-7"
  std::string ToString() const {
    return first == last ? std::to_string(first) : std::to_string(first) + "-" + std::to_string(last);
  }
};

// "N" or "A-B" with 0 <= A <= B; nullopt for anything else.
std::optional<SolRange> ParseSolRange(const std::string& text);

}  // namespace rovernav::pipeline
