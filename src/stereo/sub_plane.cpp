#include "stereo/sub_plane.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>

#include "stereo/sweep_kernel.h"

namespace rovernav::stereo::internal {
namespace {

constexpr int kMaxWindow = 31;

}  // namespace

RefineCounts RefineSubPlane(const cv::Mat& left, const cv::Mat& right, const Eigen::Matrix3d& H0,
                            const Eigen::Matrix3d& dH, int num_planes, const RefineParams& params,
                            cv::Mat* plane, cv::Mat* reason) {
  CV_Assert(left.type() == CV_32F && right.type() == CV_32F && plane->type() == CV_32F &&
            plane->size() == left.size() && reason->type() == CV_8U && params.window_size <= kMaxWindow);
  const int W = left.cols, Ht = left.rows, r = params.window_size / 2, ws = params.window_size;
  const int n = ws * ws;
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // ZNCC of the left window (zero-mean l0, norm norm_l) centred on (x, y) with the right window
  // warped through plane t; NaN when the window leaves the right image. Over a window the warp is
  // taken as affine (its Jacobian at the centre): the second-order term of a NavCam homography
  // over +-15 px is far below a thousandth of a pixel.
  const std::size_t right_step = right.step1();
  const auto zncc_at = [&](const float* l0, int x, int y, double t, float norm_l) {
    const Eigen::Matrix3d H = H0 + t * dH;
    const Eigen::Vector3d hc = H * Eigen::Vector3d(x, y, 1.0);
    const double uc = hc.x() / hc.z(), vc = hc.y() / hc.z();
    const float du_dx = static_cast<float>((H(0, 0) - uc * H(2, 0)) / hc.z());
    const float du_dy = static_cast<float>((H(0, 1) - uc * H(2, 1)) / hc.z());
    const float dv_dx = static_cast<float>((H(1, 0) - vc * H(2, 0)) / hc.z());
    const float dv_dy = static_cast<float>((H(1, 1) - vc * H(2, 1)) / hc.z());
    const float u0 = static_cast<float>(uc) - r * (du_dx + du_dy),
                v0 = static_cast<float>(vc) - r * (dv_dx + dv_dy);
    // The window's corners bound its samples (affine map of a square).
    for (int corner = 0; corner < 4; ++corner) {
      const float i = (corner & 1) ? 2.f * r : 0.f, j = (corner & 2) ? 2.f * r : 0.f;
      const float u = u0 + i * du_dx + j * du_dy, v = v0 + i * dv_dx + j * dv_dy;
      if (!(u >= 0.f && v >= 0.f && u < W - 1.f && v < Ht - 1.f)) return nan;
    }
    float s = 0, ss = 0, sl = 0;
    for (int j = 0, k = 0; j < ws; ++j) {
      float u = u0 + j * du_dy, v = v0 + j * dv_dy;
      for (int i = 0; i < ws; ++i, ++k, u += du_dx, v += dv_dx) {
        const int xi = static_cast<int>(u), yi = static_cast<int>(v);
        const float fx = u - xi, fy = v - yi;
        const float* row0 = right.ptr<float>(yi) + xi;
        const float* row1 = row0 + right_step;
        const float top = row0[0] + fx * (row0[1] - row0[0]);
        const float w = top + fy * (row1[0] + fx * (row1[1] - row1[0]) - top);
        s += w, ss += w * w, sl += l0[k] * w;
      }
    }
    const float var = ss - s * s / n;
    return var > 1e-6f ? sl / (norm_l * std::sqrt(var)) : 0.f;
  };

  const double last = num_planes - 1;
  // Rows in fixed stripes, in parallel (cv::parallel_for_); pixels are independent and the counts
  // are summed in stripe order, so the result does not depend on the thread count.
  constexpr int kStripes = 64;
  std::vector<RefineCounts> stripe_counts(kStripes);
  cv::parallel_for_(cv::Range(0, kStripes), [&](const cv::Range& stripes) {
    std::vector<float> l0(n), rho_coarse;
    for (int stripe = stripes.start; stripe < stripes.end; ++stripe) {
      RefineCounts& counts = stripe_counts[stripe];
      for (int y = stripe * Ht / kStripes; y < (stripe + 1) * Ht / kStripes; ++y) {
        float* p_row = plane->ptr<float>(y);
        std::uint8_t* reason_row = reason->ptr<std::uint8_t>(y);
        for (int x = 0; x < W; ++x) {
          if (std::isnan(p_row[x])) continue;
          // Left window, zero mean (replicated borders, as the kernel's box sums).
          float mean = 0;
          for (int j = -r, i = 0; j <= r; ++j) {
            const float* L = left.ptr<float>(std::clamp(y + j, 0, Ht - 1));
            for (int k = -r; k <= r; ++k, ++i) {
              l0[i] = L[std::clamp(x + k, 0, W - 1)];
              mean += l0[i];
            }
          }
          mean /= n;
          float norm_sq = 0;
          for (float& v : l0) v -= mean, norm_sq += v * v;
          const float norm_l = std::sqrt(norm_sq);
          if (!(norm_l > 0)) continue;

          // Coarse samples t = best + j / m, j = -m..m, m set so one step moves the centre by
          // ~2 step_px; then the two half-steps around the coarse optimum; the parabola goes
          // through the best of those and its two neighbours, all step_px apart.
          const double best = std::clamp(std::round(static_cast<double>(p_row[x])), 0.0, last);
          const Eigen::Vector3d centre(x, y, 1.0);
          const Eigen::Vector3d h0 = (H0 + best * dH) * centre, h1 = (H0 + (best + 1) * dH) * centre;
          const double motion_px = (h1.head<2>() / h1.z() - h0.head<2>() / h0.z()).norm();
          const int m = std::clamp(static_cast<int>(std::ceil(motion_px / (2 * params.step_px))), 1, 64);
          const auto rho_at = [&](double t) {
            return t < 0 || t > last ? nan : zncc_at(l0.data(), x, y, t, norm_l);
          };
          float best_rho = nan;
          int best_j = 0;
          rho_coarse.assign(2 * m + 1, nan);
          for (int j = -m; j <= m; ++j) {
            const float rho = rho_at(best + static_cast<double>(j) / m);
            rho_coarse[j + m] = rho;
            if (!std::isnan(rho) && !(rho <= best_rho)) best_rho = rho, best_j = j;
          }
          if (std::isnan(best_rho) || std::isnan(rho_coarse[m])) {
            ++counts.outside;
            continue;  // keep the kernel's estimate
          }
          if (std::abs(best_j) == m && params.reject_at_edge) {
            ++counts.at_edge;
            p_row[x] = nan;
            reason_row[x] = kNotUnique;
            continue;
          }
          // Fine level: the coarse optimum c and the samples half a coarse step either side.
          const double h = 0.5 / m, t_c = best + static_cast<double>(best_j) / m;
          const float below = rho_at(t_c - h), above = rho_at(t_c + h);
          const float coarse_below = best_j > -m ? rho_coarse[best_j + m - 1] : nan;
          const float coarse_above = best_j < m ? rho_coarse[best_j + m + 1] : nan;
          // Triple (rho at t - h, t, t + h) around the best fine sample.
          double t_best = t_c;
          float r_lo = below, r_mid = best_rho, r_hi = above;
          if (!std::isnan(below) && below > best_rho && !(above > below)) {
            t_best = t_c - h, r_lo = coarse_below, r_mid = below, r_hi = best_rho;
          } else if (!std::isnan(above) && above > best_rho) {
            t_best = t_c + h, r_lo = best_rho, r_mid = above, r_hi = coarse_above;
          }
          if (std::max(best_rho, std::max(std::isnan(below) ? -2.f : below,
                                          std::isnan(above) ? -2.f : above)) < params.min_zncc) {
            ++counts.low_score;
            p_row[x] = nan;
            reason_row[x] = kNotUnique;
            continue;
          }
          double offset = 0;
          if (!std::isnan(r_lo) && !std::isnan(r_hi)) {  // parabola in cost 1 - rho
            const double a = 1.0 - r_lo, b = 1.0 - r_mid, c = 1.0 - r_hi;
            const double den = a - 2 * b + c;
            if (den > 0) offset = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
          }
          p_row[x] = static_cast<float>(std::clamp(t_best + offset * h, 0.0, last));
          ++counts.refined;
        }
      }
    }
  });
  RefineCounts counts;
  for (const RefineCounts& c : stripe_counts) {
    counts.refined += c.refined, counts.low_score += c.low_score, counts.at_edge += c.at_edge;
    counts.outside += c.outside;
  }
  return counts;
}

int RemoveSpeckles(int max_size_px, double max_diff_planes, cv::Mat* plane, cv::Mat* reason) {
  CV_Assert(plane->type() == CV_32F && reason->type() == CV_8U);
  if (max_size_px <= 0) return 0;
  double max_plane = 0;
  for (int y = 0; y < plane->rows; ++y) {
    const float* p = plane->ptr<float>(y);
    for (int x = 0; x < plane->cols; ++x) {
      if (!std::isnan(p[x])) max_plane = std::max(max_plane, static_cast<double>(p[x]));
    }
  }
  // cv::filterSpeckles takes 16-bit values: plane indices scaled to fit, invalid = -1.
  const double scale = std::max(1.0, std::floor(32000.0 / (max_plane + 1)));
  cv::Mat fixed(plane->size(), CV_16S);
  for (int y = 0; y < plane->rows; ++y) {
    const float* p = plane->ptr<float>(y);
    std::int16_t* f = fixed.ptr<std::int16_t>(y);
    for (int x = 0; x < plane->cols; ++x) {
      f[x] = std::isnan(p[x]) ? std::int16_t{-1} : static_cast<std::int16_t>(std::lround(p[x] * scale));
    }
  }
  cv::filterSpeckles(fixed, -1, max_size_px, std::max(1.0, max_diff_planes * scale));
  int removed = 0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < plane->rows; ++y) {
    float* p = plane->ptr<float>(y);
    const std::int16_t* f = fixed.ptr<std::int16_t>(y);
    std::uint8_t* why = reason->ptr<std::uint8_t>(y);
    for (int x = 0; x < plane->cols; ++x) {
      if (!std::isnan(p[x]) && f[x] == -1) {
        p[x] = nan;
        why[x] = kNotUnique;
        ++removed;
      }
    }
  }
  return removed;
}

}  // namespace rovernav::stereo::internal
