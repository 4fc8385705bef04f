#include "stereo/sub_plane.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo/sweep_kernel.h"

namespace rovernav::stereo::internal {

FillCounts FillHoles(const FillParams& params, const cv::Mat& fillable, cv::Mat* plane, cv::Mat* reason) {
  CV_Assert(plane->type() == CV_32F && reason->type() == CV_8U && fillable.type() == CV_8U &&
            plane->size() == reason->size() && plane->size() == fillable.size());
  FillCounts counts;
  if (params.max_px <= 0) return counts;
  const int W = plane->cols, H = plane->rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // The eight directions: the nearest valid winner along each, within max_px (NaN: none).
  constexpr std::array<std::array<int, 2>, 8> kDirections{
      {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, 1}, {1, -1}, {-1, -1}}};
  const std::size_t N = static_cast<std::size_t>(W) * H;
  // Every entry is written by its direction's pass: no initialisation.
  const std::unique_ptr<float[]> found(new float[8 * N]);
  const cv::Mat winners = plane->isContinuous() ? *plane : plane->clone();
  const float* P = winners.ptr<float>(0);
  // The directions are independent: one task each (cv::parallel_for_), each with its own distances.
  cv::parallel_for_(cv::Range(0, static_cast<int>(kDirections.size())), [&](const cv::Range& range) {
    std::vector<std::int16_t> distance(N);
    for (int d = range.start; d < range.end; ++d) {
      const int dx = kDirections[d][0], dy = kDirections[d][1];
      float* F = found.get() + static_cast<std::size_t>(d) * N;
      // p + (dx, dy) is visited before p: rows against dy, columns against dx.
      for (int yi = 0; yi < H; ++yi) {
        const int y = dy > 0 ? H - 1 - yi : yi, yn = y + dy;
        const bool row_inside = yn >= 0 && yn < H;
        for (int xi = 0; xi < W; ++xi) {
          const int x = dx > 0 ? W - 1 - xi : xi, xn = x + dx;
          const std::size_t i = static_cast<std::size_t>(y) * W + x;
          float value = nan;
          std::int16_t dist = 0;
          if (row_inside && xn >= 0 && xn < W) {
            const std::size_t j = static_cast<std::size_t>(yn) * W + xn;
            if (!std::isnan(P[j])) {
              value = P[j], dist = 1;
            } else if (distance[j] > 0 && distance[j] < params.max_px) {
              value = F[j], dist = static_cast<std::int16_t>(distance[j] + 1);
            }
          }
          F[i] = value;
          distance[i] = dist;
        }
      }
    }
  });
  std::vector<float> values;
  values.reserve(8);
  for (int y = 0; y < H; ++y) {
    float* p = plane->ptr<float>(y);
    std::uint8_t* why = reason->ptr<std::uint8_t>(y);
    const std::uint8_t* can = fillable.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      if (!std::isnan(p[x]) || !can[x]) continue;
      const std::size_t i = static_cast<std::size_t>(y) * W + x;
      values.clear();
      for (std::size_t d = 0; d < kDirections.size(); ++d) {
        if (!std::isnan(found[d * N + i])) values.push_back(found[d * N + i]);
      }
      if (static_cast<int>(values.size()) < params.min_directions) continue;
      std::sort(values.begin(), values.end());
      if (values.back() - values.front() > params.max_spread_planes) {
        ++counts.too_spread;
        continue;
      }
      // Hidden in the right view: the background, the lower side (second-lowest, against one
      // outlier; planes run far to near); otherwise the median, as Hirschmueller's (2008) SGM
      // interpolates occlusions and mismatches apart.
      p[x] = why[x] == kOccluded ? values[std::min<std::size_t>(1, values.size() - 1)] : values[values.size() / 2];
      why[x] = kValid;
      ++counts.filled;
    }
  }
  return counts;
}

int MedianFilterPlanes(int window_px, int passes, cv::Mat* plane) {
  CV_Assert(plane->type() == CV_32F && (window_px == 3 || window_px == 5) && passes >= 1);
  cv::Mat filtered = plane->clone();
  for (int y = 0; y < filtered.rows; ++y) {  // gaps take the row's nearest valid winner
    float* row = filtered.ptr<float>(y);
    const int W = filtered.cols;
    int last = -1;
    for (int x = 0; x < W; ++x) {
      if (std::isnan(row[x])) continue;
      const int gap_start = last + 1;
      for (int g = gap_start; g < x; ++g) row[g] = (last < 0 || x - g < g - last) ? row[x] : row[last];
      last = x;
    }
    for (int g = last + 1; g < W; ++g) row[g] = last < 0 ? 0.f : row[last];
  }
  for (int i = 0; i < passes; ++i) {
    cv::Mat next;
    cv::medianBlur(filtered, next, window_px);
    filtered = next;
  }
  int changed = 0;
  for (int y = 0; y < filtered.rows; ++y) {
    const float* before = plane->ptr<float>(y);
    float* after = filtered.ptr<float>(y);
    for (int x = 0; x < filtered.cols; ++x) {
      if (std::isnan(before[x])) {
        after[x] = before[x];  // invalid stays invalid
      } else {
        changed += after[x] != before[x];
      }
    }
  }
  *plane = filtered;
  return changed;
}

}  // namespace rovernav::stereo::internal
