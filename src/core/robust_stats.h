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

// How a quantile q picks its rank k in 0..n-1: the nearest rank round(q (n - 1)), or floor(q (n - 1)).
enum class QuantileRank { kNearest, kFloor };

// The element of rank k (see QuantileRank) of the sorted values; values non-empty, q in [0, 1].
template <class T>
T QuantileInPlace(std::vector<T>& values, double q, QuantileRank rank = QuantileRank::kNearest) {
  const double position = q * static_cast<double>(values.size() - 1);
  const std::size_t k = static_cast<std::size_t>(rank == QuantileRank::kNearest ? std::lround(position) : position);
  const auto kth = values.begin() + static_cast<std::ptrdiff_t>(k);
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
