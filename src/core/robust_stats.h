#pragma once
// The robust statistics rovernav uses: the median (the upper one, element n/2 of the sorted
// values), quantiles by rank, and the MAD spread (1.4826 x the median absolute deviation: the
// standard deviation of a normal distribution). Each reorders its vector (std::nth_element).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace rovernav {

// Element n/2 of the sorted values; values non-empty.
template <class T>
T MedianInPlace(std::vector<T>& values) {
  const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

// How a quantile q of n values picks its rank k in 0..n-1:
//   kNearest: round(q (n - 1));  kFloor: floor(q (n - 1));
//   kUpper: floor(q n), at most n - 1 (MedianInPlace's element n/2 at q = 0.5);
//   kCeilOfN: ceil(q n) - 1, at least 0 (the textbook nearest-rank percentile).
enum class QuantileRank { kNearest, kFloor, kUpper, kCeilOfN };

inline std::size_t QuantileIndex(std::size_t n, double q, QuantileRank rank) {
  const double last = static_cast<double>(n - 1);
  switch (rank) {
    case QuantileRank::kNearest: return static_cast<std::size_t>(std::lround(q * last));
    case QuantileRank::kFloor: return static_cast<std::size_t>(q * last);
    case QuantileRank::kUpper: return std::min(n - 1, static_cast<std::size_t>(q * static_cast<double>(n)));
    case QuantileRank::kCeilOfN:
      return static_cast<std::size_t>(std::max(0.0, std::ceil(q * static_cast<double>(n)) - 1));
  }
  return 0;
}

// The element of rank k (see QuantileRank) of the sorted values; values non-empty, q in [0, 1].
template <class T>
T QuantileInPlace(std::vector<T>& values, double q, QuantileRank rank = QuantileRank::kNearest) {
  const auto kth = values.begin() + static_cast<std::ptrdiff_t>(QuantileIndex(values.size(), q, rank));
  std::nth_element(values.begin(), kth, values.end());
  return *kth;
}

struct MedianAndSpread {
  double median = 0;
  double mad_sigma = 0;  // 1.4826 x the median absolute deviation
};

// The median and MAD spread of values (non-empty); values are left as the absolute deviations.
template <class T>
MedianAndSpread MedianAndMadInPlace(std::vector<T>& values) {
  MedianAndSpread out;
  out.median = MedianInPlace(values);
  for (T& x : values) x = static_cast<T>(std::abs(x - out.median));
  out.mad_sigma = 1.4826 * MedianInPlace(values);
  return out;
}

}  // namespace rovernav
