#include "pipeline/sol_range.h"

#include <charconv>

namespace rovernav::pipeline {

namespace {

std::optional<int> NonNegative(const std::string& s) {
  int value = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (s.empty() || error != std::errc() || end != s.data() + s.size() || value < 0) return std::nullopt;
  return value;
}

}  // namespace

std::optional<SolRange> ParseSolRange(const std::string& text) {
  const std::size_t dash = text.find('-');
  const auto first = NonNegative(text.substr(0, dash));
  const auto last = dash == std::string::npos ? first : NonNegative(text.substr(dash + 1));
  if (!first || !last || *last < *first) return std::nullopt;
  return SolRange{*first, *last};
}

}  // namespace rovernav::pipeline
