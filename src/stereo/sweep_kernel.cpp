#include "stereo/sweep_kernel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>
#include <cstdlib>
#include <new>
#include <optional>
#include <sys/mman.h>

#include "stereo/plane_warp.h"

namespace rovernav::stereo::internal {
namespace {

using Cost = std::int16_t;
// Lambdas inlined into the cloned kernel so that they get its instruction set.
#define ROVERNAV_INLINE __attribute__((always_inline))

// Path sentinel beyond the plane range; kSentinel + p1 still fits an int16 (Validate bounds p1).
constexpr Cost kSentinel = 16000;

// Every H[k] is x -> x + s0 - k, y -> y (rectified rig, planes at whole disparities): returns s0.
bool DetectShifts(const std::vector<Eigen::Matrix3d>& H, int* s0) {
  constexpr double kTol = 1e-6;
  for (std::size_t k = 0; k < H.size(); ++k) {
    const Eigen::Matrix3d h = H[k] / H[k](2, 2);
    Eigen::Matrix3d rest = h - Eigen::Matrix3d::Identity();
    const double tx = rest(0, 2);
    rest(0, 2) = 0;
    if (rest.cwiseAbs().maxCoeff() > kTol || std::abs(tx - std::round(tx)) > kTol) return false;
    const int shift = static_cast<int>(std::lround(tx));
    if (k == 0) *s0 = shift;
    if (shift != *s0 - static_cast<int>(k)) return false;
  }
  return true;
}

// One step of an SGM path (Hirschmueller 2008, Eq. 13) over all planes of one pixel. lp[-1] and
// lp[K] are sentinels. Returns the minimum of out[].
// OpenCV's universal intrinsics (128-bit, the x86-64 baseline): eight planes per instruction.
// The wrapping adds are the scalar code's int16 truncation, so the result is the same bit for bit.
inline Cost PathStep(const Cost* __restrict c, const Cost* __restrict lp, Cost mp, Cost* __restrict out,
                     int K, Cost p1, Cost p2) {
  const Cost cap = static_cast<Cost>(mp + p2);
  Cost m = std::numeric_limits<Cost>::max();
  int k = 0;
  const cv::v_int16x8 v_cap = cv::v_setall_s16(cap), v_p1 = cv::v_setall_s16(p1), v_mp = cv::v_setall_s16(mp);
  cv::v_int16x8 v_m = cv::v_setall_s16(m);
  for (; k + 8 <= K; k += 8) {
    const cv::v_int16x8 side =
        cv::v_add_wrap(cv::v_min(cv::v_load(lp + k - 1), cv::v_load(lp + k + 1)), v_p1);
    const cv::v_int16x8 best = cv::v_min(cv::v_min(cv::v_load(lp + k), side), v_cap);
    const cv::v_int16x8 o = cv::v_sub_wrap(cv::v_add_wrap(cv::v_load(c + k), best), v_mp);
    cv::v_store(out + k, o);
    v_m = cv::v_min(v_m, o);
  }
  m = cv::v_reduce_min(v_m);
  for (; k < K; ++k) {
    const Cost side = static_cast<Cost>(std::min(lp[k - 1], lp[k + 1]) + p1);
    const Cost best = std::min(std::min(lp[k], side), cap);
    const Cost o = static_cast<Cost>(c[k] + best - mp);
    out[k] = o;
    m = std::min(m, o);
  }
  return m;
}

// s[k] = a[k] + b[k] + d[k] + e[k], int16 wrapping as the scalar casts.
inline void SumPaths(const Cost* __restrict a, const Cost* __restrict b, const Cost* __restrict d,
                     const Cost* __restrict e, Cost* __restrict s, int K) {
  int k = 0;
  for (; k + 8 <= K; k += 8) {
    const cv::v_int16x8 sum =
        cv::v_add_wrap(cv::v_add_wrap(cv::v_load(a + k), cv::v_load(b + k)), cv::v_load(d + k));
    cv::v_store(s + k, cv::v_add_wrap(sum, cv::v_load(e + k)));
  }
  for (; k < K; ++k) s[k] = static_cast<Cost>(a[k] + b[k] + d[k] + e[k]);
}

// s[k] += e[k], int16 wrapping.
inline void AddPath(const Cost* __restrict e, Cost* __restrict s, int K) {
  int k = 0;
  for (; k + 8 <= K; k += 8) cv::v_store(s + k, cv::v_add_wrap(cv::v_load(s + k), cv::v_load(e + k)));
  for (; k < K; ++k) s[k] = static_cast<Cost>(s[k] + e[k]);
}

// s[k] += a[k] + b[k] + d[k], int16 wrapping.
inline void AddPaths(const Cost* __restrict a, const Cost* __restrict b, const Cost* __restrict d,
                     Cost* __restrict s, int K) {
  int k = 0;
  for (; k + 8 <= K; k += 8) {
    const cv::v_int16x8 sum =
        cv::v_add_wrap(cv::v_add_wrap(cv::v_load(a + k), cv::v_load(b + k)), cv::v_load(d + k));
    cv::v_store(s + k, cv::v_add_wrap(sum, cv::v_load(s + k)));
  }
  for (; k < K; ++k) s[k] = static_cast<Cost>(s[k] + a[k] + b[k] + d[k]);
}

// The first plane of least cost; *best_cost gets that cost.
inline int FirstMinimum(const Cost* s, int K, Cost* best_cost) {
  int k = 0;
  cv::v_int16x8 v_m = cv::v_setall_s16(std::numeric_limits<Cost>::max());
  for (; k + 8 <= K; k += 8) v_m = cv::v_min(v_m, cv::v_load(s + k));
  Cost m = cv::v_reduce_min(v_m);
  for (; k < K; ++k) m = std::min(m, s[k]);
  *best_cost = m;
  const cv::v_int16x8 v_best = cv::v_setall_s16(m);
  for (k = 0; k + 8 <= K; k += 8) {
    const int mask = cv::v_signmask(cv::v_reinterpret_as_s16(cv::v_load(s + k) == v_best));
    if (mask) return k + __builtin_ctz(static_cast<unsigned>(mask));
  }
  for (; k < K; ++k) {
    if (s[k] == m) return k;
  }
  return K - 1;  // not reached
}

inline Cost MinimumOf(const Cost* s, int K) {
  int k = 0;
  cv::v_int16x8 v_m = cv::v_setall_s16(std::numeric_limits<Cost>::max());
  for (; k + 8 <= K; k += 8) v_m = cv::v_min(v_m, cv::v_load(s + k));
  Cost m = cv::v_reduce_min(v_m);
  for (; k < K; ++k) m = std::min(m, s[k]);
  return m;
}

constexpr Cost kNoCost = std::numeric_limits<Cost>::max();

// The eight-path volumes, tens of MB written a row at a time before they are read: not zeroed,
// in 2 MB pages where the kernel allows them (transparent huge pages on madvise), and kept by the
// calling thread from one sweep to the next, as StereoSGBM keeps its buffer, since faulting in
// fresh pages cost as much as the aggregation itself.
Cost* VolumeScratch(std::size_t count) {
  struct Buffer {
    Cost* data = nullptr;
    std::size_t count = 0;
    ~Buffer() { std::free(data); }
  };
  thread_local Buffer buffer;
  if (count > buffer.count) {
    constexpr std::size_t kHuge = std::size_t{2} << 20;
    const std::size_t bytes = (count * sizeof(Cost) + kHuge - 1) / kHuge * kHuge;
    std::free(buffer.data);
    buffer.data = static_cast<Cost*>(std::aligned_alloc(kHuge, bytes));
    buffer.count = buffer.data ? bytes / sizeof(Cost) : 0;
    if (!buffer.data) throw std::bad_alloc();
    madvise(buffer.data, bytes, MADV_HUGEPAGE);  // advice only: without it the pages are 4 KB
  }
  return buffer.data;
}

// Unnormalised box sums with replicated borders (exact for integer images).
cv::Mat BoxSum(const cv::Mat& image, int window) {
  cv::Mat sum;
  cv::boxFilter(image, sum, CV_32F, cv::Size(window, window), cv::Point(-1, -1), false,
                cv::BORDER_REPLICATE);
  return sum;
}

// q = 1 / sqrt(n * sum_sq - sum^2) for windows with enough texture, else 0.
cv::Mat InverseSpread(const cv::Mat& image, const cv::Mat& sum, int window, double min_std) {
  const double n = static_cast<double>(window) * window;
  const cv::Mat sum_sq = BoxSum(image.mul(image), window);
  cv::Mat q(image.size(), CV_32F);
  const double min_var = n * n * min_std * min_std;
  for (int y = 0; y < image.rows; ++y) {
    const float* s = sum.ptr<float>(y);
    const float* ss = sum_sq.ptr<float>(y);
    float* out = q.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double var = n * ss[x] - static_cast<double>(s[x]) * s[x];
      out[x] = var > min_var ? static_cast<float>(1.0 / std::sqrt(var)) : 0.f;
    }
  }
  return q;
}

}  // namespace

// Cloned for AVX2 with run-time dispatch (as OpenCV does); the default clone is plain SSE2.
__attribute__((target_clones("avx2", "default"))) KernelOutput RunSweepKernel(const cv::Mat& left, const cv::Mat& right,
                            const std::vector<Eigen::Matrix3d>& H, const KernelParams& params) {
  CV_Assert(left.type() == CV_32F && right.type() == CV_32F && left.size() == right.size());
  const int W = left.cols, Ht = left.rows, K = static_cast<int>(H.size());
  const int ws = params.window_size, r = ws / 2;
  const float n = static_cast<float>(ws * ws);
  const bool zncc = params.zncc;
  const float max_cost = static_cast<float>(params.max_cost);
  const float neutral = zncc ? std::min(512.f, max_cost) : 0.5f * max_cost;

  KernelOutput out;
  int s0 = 0;
  out.fast_path = DetectShifts(H, &s0);
  const bool fast = out.fast_path;

  // Left window statistics; a left window without texture is invalid whatever the cost says.
  const cv::Mat sum_left = BoxSum(left, ws);
  const cv::Mat q_left = InverseSpread(left, sum_left, ws, params.min_texture_std);

  // Fast path: right window statistics once, stored reversed per row so that plane k of pixel x
  // reads index (W - 1 - x + k) contiguously.
  const int rev_len = W + K - 1;
  cv::Mat right_mean, q_right;
  if (fast) {
    const cv::Mat sum_right = BoxSum(right, ws);
    q_right = InverseSpread(right, sum_right, ws, params.min_texture_std);
    right_mean = sum_right / n;
  }
  std::vector<float> rev_grey(rev_len), rev_mean(rev_len), rev_q(rev_len), rev_valid(rev_len);
  auto fill_reversed = [&](int y) ROVERNAV_INLINE {
    const float *grey = right.ptr<float>(y), *mean = right_mean.ptr<float>(y), *q = q_right.ptr<float>(y);
    for (int j = 0; j < rev_len; ++j) {
      const int u = W - 1 + s0 - j;
      const int uc = std::clamp(u, 0, W - 1);
      const bool inside = u == uc;
      rev_grey[j] = grey[uc];
      rev_mean[j] = mean[uc];
      rev_q[j] = inside ? q[uc] : 0.f;
      rev_valid[j] = inside ? 1.f : 0.f;
    }
  };

  // General path: homography coefficients per plane.
  std::vector<std::array<float, 9>> h(K);
  for (int k = 0; k < K; ++k) {
    for (int i = 0; i < 9; ++i) h[k][i] = static_cast<float>(H[k](i / 3, i % 3));
  }
  auto warp = [&](int k, float x, float y, float* u, float* v) ROVERNAV_INLINE {
    const auto& c = h[k];
    const float den = c[6] * x + c[7] * y + c[8];
    *u = (c[0] * x + c[1] * y + c[2]) / den;
    *v = (c[3] * x + c[4] * y + c[5]) / den;
  };
  // The right image warped through every plane, a strip of rows at a time (PlaneWarper: the bytes
  // of cv::warpPerspective's bilinear resampling; 8-bit output keeps the window sums integer and exact).
  // Strips start at multiples of kStripRows (the warp of a row depends on its strip's origin in
  // the last bits); two are kept, since the row leaving the window is up to ws rows behind.
  const int kStripRows = ws <= 16 ? 16 : 32;
  std::array<std::vector<cv::Mat>, 2> strips;
  std::array<int, 2> strip_index{-1, -1};
  if (!fast) strips[0].resize(K), strips[1].resize(K);
  std::optional<PlaneWarper> warper;
  if (!fast) {
    cv::Mat right_8u;
    right.convertTo(right_8u, CV_8U, 1.0, 128.0);
    warper.emplace(right_8u);
  }
  // Row y of the right image warped through plane k.
  auto warped_row = [&](int k, int y) ROVERNAV_INLINE -> const std::uint8_t* {
    const int index = y / kStripRows, slot = index % 2;
    if (strip_index[slot] != index) {
      strip_index[slot] = index;
      const int y0 = index * kStripRows;
      const cv::Size size(W, std::min(kStripRows, Ht - y0));
      for (int j = 0; j < K; ++j) {
        const cv::Matx33d M(H[j](0, 0), H[j](0, 1), H[j](0, 2) + H[j](0, 1) * y0,  // H * shift(0, y0)
                            H[j](1, 0), H[j](1, 1), H[j](1, 2) + H[j](1, 1) * y0, H[j](2, 0), H[j](2, 1),
                            H[j](2, 2) + H[j](2, 1) * y0);
        warper->Warp(M, size, &strips[slot][j]);
      }
    }
    return strips[slot][k].ptr<std::uint8_t>(y - index * kStripRows);
  };

  // Quantities summed over the window: ZNCC fast {L*W}; ZNCC general {L*W, W, W^2}; SAD {|L-W|}.
  // Each row's horizontal window sums go to `fresh`; the vertical sums are updated in the same pass
  // (vsum += fresh - oldest row of the ring), then `fresh` takes the oldest row's place.
  // The general path keeps, plane-major, the vertical window sums of the per-pixel products on
  // rows padded by r replicated columns (graw[(q * K + k) * padded + j]), and takes the horizontal
  // sums when it forms the cost; it needs no ring: the row leaving the window is read again from
  // its warp strip, 1 byte per pixel-plane. Every sum is an exact integer in float, so the order of
  // the additions does not change a bit.
  const int nq = (zncc && !fast) ? 3 : 1;
  const std::size_t plane_row = static_cast<std::size_t>(W) * K;
  const std::size_t block = nq * plane_row;
  const int padded = W + 2 * r;
  std::vector<float> fresh(fast ? block : 0), vsum(fast ? block : 0, 0.f);
  std::vector<std::vector<float>> ring(fast ? ws : 0, std::vector<float>(block, 0.f));
  std::vector<float> graw(fast ? 0 : static_cast<std::size_t>(nq) * K * padded, 0.f);

  auto slide_fast = [&](int y, const float* __restrict old) ROVERNAV_INLINE {
    const float* L = left.ptr<float>(y);
    fill_reversed(y);
    auto term = [&](int x) ROVERNAV_INLINE {  // pointer to the right samples of plane 0.. for left column x
      return rev_grey.data() + (W - 1 - std::clamp(x, 0, W - 1));
    };
    float* __restrict vs = vsum.data();
    float* __restrict d = fresh.data();
    for (int x = 0; x < W; ++x) {
      float* __restrict cur = d + static_cast<std::size_t>(x) * K;
      if (x == 0) {
        std::fill(cur, cur + K, 0.f);
        for (int i = -r; i <= r; ++i) {
          const float l = L[std::clamp(i, 0, W - 1)];
          const float* g = term(i);
          if (zncc) {
            for (int k = 0; k < K; ++k) cur[k] += l * g[k];
          } else {
            for (int k = 0; k < K; ++k) cur[k] += std::abs(l - g[k]);
          }
        }
      } else {
        const float* __restrict prev = cur - K;
        const float la = L[std::min(x + r, W - 1)], ls = L[std::max(x - r - 1, 0)];
        const float* __restrict ga = term(x + r);
        const float* __restrict gs = term(x - r - 1);
        float* __restrict v = vs + static_cast<std::size_t>(x) * K;
        const float* __restrict o = old + static_cast<std::size_t>(x) * K;
        if (zncc) {
          for (int k = 0; k < K; ++k) {
            const float c = prev[k] + la * ga[k] - ls * gs[k];
            cur[k] = c;
            v[k] += c - o[k];
          }
        } else {
          for (int k = 0; k < K; ++k) {
            const float c = prev[k] + std::abs(la - ga[k]) - std::abs(ls - gs[k]);
            cur[k] = c;
            v[k] += c - o[k];
          }
        }
        continue;
      }
      for (int k = 0; k < K; ++k) vs[k] += cur[k] - old[k];
    }
  };

  // General path: add row y_new's products to graw and remove row y_old's (y_old < 0: none).
  std::vector<float> l_pad_new(padded), l_pad_old(padded), w_pad_new(padded), w_pad_old(padded);
  auto pad_left = [&](int y, std::vector<float>& out) ROVERNAV_INLINE {
    const float* L = left.ptr<float>(y);
    for (int j = 0; j < padded; ++j) out[j] = L[std::clamp(j - r, 0, W - 1)];
  };
  auto pad_warped = [&](const std::uint8_t* w8, float* __restrict wp) ROVERNAV_INLINE {
    for (int j = 0; j < r; ++j) wp[j] = static_cast<float>(w8[0]) - 128.f;
    for (int x = 0; x < W; ++x) wp[x + r] = static_cast<float>(w8[x]) - 128.f;
    for (int j = W + r; j < padded; ++j) wp[j] = static_cast<float>(w8[W - 1]) - 128.f;
  };
  auto slide_general = [&](int y_new, int y_old) ROVERNAV_INLINE {
    pad_left(y_new, l_pad_new);
    if (y_old >= 0) {
      pad_left(y_old, l_pad_old);
    } else {
      std::fill(l_pad_old.begin(), l_pad_old.end(), 0.f);
      std::fill(w_pad_old.begin(), w_pad_old.end(), 0.f);
    }
    const float* __restrict ln = l_pad_new.data();
    const float* __restrict lo = l_pad_old.data();
    const float* __restrict wn = w_pad_new.data();
    const float* __restrict wo = w_pad_old.data();
    for (int k = 0; k < K; ++k) {
      pad_warped(warped_row(k, y_new), w_pad_new.data());
      if (y_old >= 0) pad_warped(warped_row(k, y_old), w_pad_old.data());
      float* __restrict g0 = graw.data() + static_cast<std::size_t>(k) * padded;
      if (zncc) {
        float* __restrict g1 = g0 + static_cast<std::size_t>(K) * padded;
        float* __restrict g2 = g1 + static_cast<std::size_t>(K) * padded;
        for (int j = 0; j < padded; ++j) {
          g0[j] += ln[j] * wn[j] - lo[j] * wo[j];
          g1[j] += wn[j] - wo[j];
          g2[j] += wn[j] * wn[j] - wo[j] * wo[j];
        }
      } else {
        for (int j = 0; j < padded; ++j) g0[j] += std::abs(ln[j] - wn[j]) - std::abs(lo[j] - wo[j]);
      }
    }
  };

  // General path: the cost of row y plane-major into cost_pm[k * W + x], four pixels per
  // instruction (OpenCV's universal intrinsics), then transposed into the SGM's pixel-major rows.
  // The arithmetic is warp()'s and the scalar ZNCC's, operation for operation (no FMA), so the
  // costs are the same bit for bit; every lane computes the cost and the inside test, then selects.
  std::vector<Cost> cost_pm(fast ? 0 : plane_row);
  auto box4 = [&](const float* g, int x) ROVERNAV_INLINE {  // horizontal window sum at x..x+3
    cv::v_float32x4 sum = cv::v_load(g + x);
    for (int i = 1; i < ws; ++i) sum = sum + cv::v_load(g + x + i);
    return sum;
  };
  // Wide windows: the horizontal sums of a plane's row at once, by doubling: s_b[x], the sum of
  // 2^b values from x, is s_(b-1)[x] + s_(b-1)[x + 2^(b-1)], and the window is the sum of the s_b
  // its binary digits name (the highest formed in the last pass itself): about log2(ws) + its
  // number of one digits passes instead of ws adds per sum. Every partial sum is a window sum, an
  // exact integer in float, so the sums are box4's bit for bit.
  const bool wide = ws >= 9;
  int top_bit = 0;
  while ((2 << top_bit) <= ws) ++top_bit;
  std::vector<std::vector<float>> doubling(wide ? top_bit : 0, std::vector<float>(padded));
  std::array<std::vector<float>, 3> row_sums;
  for (int q = 0; q < nq && wide; ++q) row_sums[q].assign(W, 0.f);
  auto horizontal_sums = [&](const float* __restrict g, float* __restrict out) ROVERNAV_INLINE {
    // levels[b] = s_b for b < top_bit (levels[0] = g itself).
    const float* levels[8] = {g};
    int len = padded;  // s_b is defined for x < padded - 2^b + 1
    for (int b = 1; b < top_bit; ++b) {
      const int half = 1 << (b - 1);
      const float* __restrict prev = levels[b - 1];
      float* __restrict next = doubling[b].data();
      len -= half;
      for (int x = 0; x < len; ++x) next[x] = prev[x] + prev[x + half];
      levels[b] = next;
    }
    // The highest digit, s_top = s_(top-1) pair, after the lower digits' offsets.
    const int half = 1 << (top_bit - 1), top_offset = ws - (1 << top_bit);
    const float* __restrict last = levels[top_bit - 1];
    for (int x = 0; x < W; ++x) out[x] = last[x + top_offset] + last[x + top_offset + half];
    int offset = 0;
    for (int b = 0; b < top_bit; ++b) {
      if (!((ws >> b) & 1)) continue;
      const float* __restrict term = levels[b];
      for (int x = 0; x < W; ++x) out[x] += term[x + offset];
      offset += 1 << b;
    }
  };
  auto cost_general = [&](int y, const float* __restrict SL, const float* __restrict QL) ROVERNAV_INLINE {
    const float yf = static_cast<float>(y), u_max = W - 0.5f, v_max = Ht - 0.5f;
    const float min_var = n * n * static_cast<float>(params.min_texture_std * params.min_texture_std);
    const cv::v_float32x4 v_n = cv::v_setall_f32(n), v_min_var = cv::v_setall_f32(min_var);
    const cv::v_float32x4 v_zero = cv::v_setzero_f32(), v_one = cv::v_setall_f32(1.f);
    const cv::v_float32x4 v_512 = cv::v_setall_f32(512.f), v_max_cost = cv::v_setall_f32(max_cost);
    const cv::v_float32x4 v_neutral = cv::v_setall_f32(neutral), v_half = cv::v_setall_f32(-0.5f);
    const cv::v_float32x4 v_u_max = cv::v_setall_f32(u_max), v_v_max = cv::v_setall_f32(v_max);
    const cv::v_float32x4 v_sad = cv::v_setall_f32(4.f / n), v_step = cv::v_setall_f32(4.f);
    for (int k = 0; k < K; ++k) {
      const float* c = h[k].data();
      const cv::v_float32x4 c0 = cv::v_setall_f32(c[0]), c3 = cv::v_setall_f32(c[3]),
                            c6 = cv::v_setall_f32(c[6]);
      const cv::v_float32x4 c1y = cv::v_setall_f32(c[1] * yf), c4y = cv::v_setall_f32(c[4] * yf);
      const cv::v_float32x4 c7y = cv::v_setall_f32(c[7] * yf);
      const cv::v_float32x4 c2 = cv::v_setall_f32(c[2]), c5 = cv::v_setall_f32(c[5]),
                            c8 = cv::v_setall_f32(c[8]);
      const float* g0 = graw.data() + static_cast<std::size_t>(k) * padded;
      const float* g1 = g0 + static_cast<std::size_t>(K) * padded;
      const float* g2 = g1 + static_cast<std::size_t>(K) * padded;
      Cost* __restrict out_k = cost_pm.data() + static_cast<std::size_t>(k) * W;
      if (wide) {
        horizontal_sums(g0, row_sums[0].data());
        if (zncc) horizontal_sums(g1, row_sums[1].data()), horizontal_sums(g2, row_sums[2].data());
      }
      // The window sum of quantity q at x..x+3.
      auto sum4 = [&](int q, const float* g, int xp) ROVERNAV_INLINE {
        return wide ? cv::v_load(row_sums[q].data() + xp) : box4(g, xp);
      };
      cv::v_float32x4 xf(0.f, 1.f, 2.f, 3.f);
      int x = 0;
      for (; x + 8 <= W; x += 8) {
        cv::v_int32x4 half[2];
        for (int part = 0; part < 2; ++part, xf = xf + v_step) {
          const int xp = x + 4 * part;
          const cv::v_float32x4 den = c6 * xf + c7y + c8;
          const cv::v_float32x4 u = (c0 * xf + c1y + c2) / den;
          const cv::v_float32x4 vv = (c3 * xf + c4y + c5) / den;
          const cv::v_float32x4 inside = (u >= v_half) & (u <= v_u_max) & (vv >= v_half) & (vv <= v_v_max);
          cv::v_float32x4 value;
          if (zncc) {
            const cv::v_float32x4 sl = sum4(0, g0, xp), sw = sum4(1, g1, xp), sww = sum4(2, g2, xp);
            const cv::v_float32x4 var = v_n * sww - sw * sw;
            const cv::v_float32x4 root = cv::v_sqrt(cv::v_max(var, v_min_var));
            const cv::v_float32x4 rho =
                cv::v_select(var > v_min_var,
                             ((v_n * sl - cv::v_load(SL + xp) * sw) * cv::v_load(QL + xp)) / root, v_zero);
            value = cv::v_min(cv::v_max((v_one - rho) * v_512, v_zero), v_max_cost);
          } else {
            value = cv::v_min(sum4(0, g0, xp) * v_sad, v_max_cost);
          }
          half[part] = cv::v_trunc(cv::v_select(inside, value, v_neutral));
        }
        cv::v_store(out_k + x, cv::v_pack(half[0], half[1]));
      }
      for (; x < W; ++x) {  // the scalar form of the same arithmetic
        const float xs = static_cast<float>(x);
        const float den = c[6] * xs + c[7] * yf + c[8];
        const float u = (c[0] * xs + c[1] * yf + c[2]) / den;
        const float vv = (c[3] * xs + c[4] * yf + c[5]) / den;
        const bool inside = u >= -0.5f && u <= u_max && vv >= -0.5f && vv <= v_max;
        float sl = 0, sw = 0, sww = 0;
        if (wide) {
          sl = row_sums[0][x];
          if (zncc) sw = row_sums[1][x], sww = row_sums[2][x];
        } else {
          for (int i = 0; i < ws; ++i) {
            sl += g0[x + i];
            if (zncc) sw += g1[x + i], sww += g2[x + i];
          }
        }
        float value;
        if (zncc) {
          const float var = n * sww - sw * sw;
          const float rho = var > min_var ? (n * sl - SL[x] * sw) * QL[x] / std::sqrt(var) : 0.f;
          value = std::clamp((1.f - rho) * 512.f, 0.f, max_cost);
        } else {
          value = std::min(sl * (4.f / n), max_cost);
        }
        out_k[x] = static_cast<Cost>(inside ? value : neutral);
      }
    }
  };

  // SGM buffers: per pixel K + 2 entries, the outer two being sentinels; x has one pad each side.
  const int Kp = K + 2;
  const std::size_t path_row = static_cast<std::size_t>(W + 2) * Kp;
  std::vector<Cost> cost_row(path_row, 0), sum_row(path_row, 0);
  std::vector<Cost> prev[3], cur[3], prev_min[3], cur_min[3];
  for (int p = 0; p < 3; ++p) {
    prev[p].assign(path_row, 0);
    cur[p].assign(path_row, 0);
    prev_min[p].assign(W + 2, 0);
    cur_min[p].assign(W + 2, 0);
  }
  auto set_sentinels = [&](std::vector<Cost>& buffer) {
    for (int x = 0; x < W + 2; ++x) {
      buffer[static_cast<std::size_t>(x) * Kp] = kSentinel;
      buffer[static_cast<std::size_t>(x) * Kp + K + 1] = kSentinel;
    }
  };
  for (int p = 0; p < 3; ++p) {
    set_sentinels(prev[p]);
    set_sentinels(cur[p]);
  }
  std::vector<Cost> h_prev(Kp, 0), h_cur(Kp, 0);
  const Cost p1 = static_cast<Cost>(params.p1), p2 = static_cast<Cost>(params.p2);
  auto at = [&](std::vector<Cost>& buffer, int x) ROVERNAV_INLINE { return buffer.data() + static_cast<std::size_t>(x + 1) * Kp + 1; };

  out.plane.create(Ht, W, CV_32F);
  out.confidence.create(Ht, W, CV_32F);
  out.reason.create(Ht, W, CV_8U);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  // Winner-take-all, uniqueness against every non-neighbouring plane, parabolic refinement, on
  // row y's summed costs (sums: the row's path layout).
  auto finish_row = [&](int y, Cost* sums) ROVERNAV_INLINE {
    const float* QL = q_left.ptr<float>(y);
    float* plane_out = out.plane.ptr<float>(y);
    float* conf_out = out.confidence.ptr<float>(y);
    std::uint8_t* reason_out = out.reason.ptr<std::uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      Cost* s = sums + static_cast<std::size_t>(x + 1) * Kp + 1;
      // The first plane of least cost (ties: the farthest plane, as before).
      Cost least = 0;
      const int best = FirstMinimum(s, K, &least);
      // Runner-up outside best +- 1: mask the three (s[-1] and s[K] are padding), reduce, restore.
      const Cost around[3] = {s[best - 1], s[best], s[best + 1]};
      s[best - 1] = s[best] = s[best + 1] = kNoCost;
      const Cost second = MinimumOf(s, K);
      s[best - 1] = around[0], s[best] = around[1], s[best + 1] = around[2];
      const float sb = s[best];
      const float confidence = second == kNoCost || second <= 0 ? 0.f : std::clamp(1.f - sb / second, 0.f, 1.f);
      float sub = static_cast<float>(best);
      if (best > 0 && best < K - 1) {
        const float a = s[best - 1], c = s[best + 1];
        const float den = a - 2.f * sb + c;
        if (den > 0) sub += std::clamp(0.5f * (a - c) / den, -0.5f, 0.5f);
      }
      bool observed = true;
      if (fast) {
        const int u = x + s0 - best;
        observed = u >= 0 && u < W;
      } else {
        float u, vv;
        warp(best, static_cast<float>(x), static_cast<float>(y), &u, &vv);
        observed = u >= -0.5f && u <= W - 0.5f && vv >= -0.5f && vv <= Ht - 0.5f;
      }
      std::uint8_t reason = kValid;
      if (QL[x] == 0.f) {
        reason = kNoTexture;
      } else if (!observed && !params.fill_unobserved) {
        reason = kUnobserved;
      } else if (confidence < params.uniqueness_ratio) {
        reason = kNotUnique;
      }
      reason_out[x] = reason;
      conf_out[x] = confidence;
      plane_out[x] = reason == kValid ? sub : nan;
    }
  };

  // Eight paths need the whole volume: each row's costs and its five forward paths' sum.
  const bool eight_paths = params.aggregate && params.paths == 8;
  Cost* const volume_cost = eight_paths ? VolumeScratch(2 * Ht * path_row) : nullptr;
  Cost* const volume_sum = eight_paths ? volume_cost + Ht * path_row : nullptr;
  // Pixel x of a row in the path layout.
  auto px = [&](Cost* row, int x) ROVERNAV_INLINE { return row + static_cast<std::size_t>(x + 1) * Kp + 1; };
  for (int v = -r; v < Ht + r; ++v) {
    // Slide the vertical window: drop the oldest row, add row v (replicated at the borders).
    if (fast) {
      std::vector<float>& oldest = ring[(v + r) % ws];
      slide_fast(std::clamp(v, 0, Ht - 1), oldest.data());
      std::swap(oldest, fresh);
    } else {
      slide_general(std::clamp(v, 0, Ht - 1), v - ws >= -r ? std::clamp(v - ws, 0, Ht - 1) : -1);
    }
    const int y = v - r;
    if (y < 0) continue;

    // Cost of row y (cost units, truncated at max_cost).
    // The row's costs and path sums: in the volume with eight paths, else in the row buffers.
    Cost* const cost_base = eight_paths ? volume_cost + y * path_row : cost_row.data();
    Cost* const sum_base = eight_paths ? volume_sum + y * path_row : sum_row.data();
    if (eight_paths) {  // the volume is not zeroed; the winner search reads (and restores) the padding
      for (int x = 0; x < W + 2; ++x) {
        sum_base[static_cast<std::size_t>(x) * Kp] = 0;
        sum_base[static_cast<std::size_t>(x) * Kp + K + 1] = 0;
      }
    }
    const float* SL = sum_left.ptr<float>(y);
    const float* QL = q_left.ptr<float>(y);
    if (fast) {
      fill_reversed(y);
      for (int x = 0; x < W; ++x) {
        const float* V = vsum.data() + static_cast<std::size_t>(x) * K;
        Cost* c = px(cost_base, x);
        const int j = W - 1 - x;
        const float* mean = rev_mean.data() + j;
        const float* q = rev_q.data() + j;
        const float* valid = rev_valid.data() + j;
        if (zncc) {
          const float a = n * QL[x], sl = SL[x];
          for (int k = 0; k < K; ++k) {
            const float rho = (V[k] - sl * mean[k]) * a * q[k];
            c[k] = static_cast<Cost>(std::clamp((1.f - rho) * 512.f, 0.f, max_cost));
          }
        } else {
          for (int k = 0; k < K; ++k) {
            const float sad = std::min(V[k] * (4.f / n), max_cost);
            c[k] = static_cast<Cost>(valid[k] * sad + (1.f - valid[k]) * neutral);
          }
        }
      }
    } else {
      cost_general(y, SL, QL);
      // Transpose in tiles of 16 x 16 (both sides stay in cache lines).
      constexpr int kTile = 16;
      for (int x0 = 0; x0 < W; x0 += kTile) {
        const int x1 = std::min(W, x0 + kTile);
        for (int k0 = 0; k0 < K; k0 += kTile) {
          const int k1 = std::min(K, k0 + kTile);
          for (int x = x0; x < x1; ++x) {
            Cost* c = px(cost_base, x);
            for (int k = k0; k < k1; ++k) c[k] = cost_pm[static_cast<std::size_t>(k) * W + x];
          }
        }
      }
    }

    // Aggregation: four paths from the previous row and the current row, then right-to-left.
    Cost* const S = params.aggregate ? sum_base : cost_base;
    if (params.aggregate) {
      std::fill(h_prev.begin(), h_prev.end(), 0);
      h_prev[0] = h_prev[K + 1] = h_cur[0] = h_cur[K + 1] = kSentinel;
      Cost h_min = 0;
      for (int x = 0; x < W; ++x) {
        const Cost* c = px(cost_base, x);
        cur_min[0][x + 1] = PathStep(c, at(prev[0], x - 1), prev_min[0][x], at(cur[0], x), K, p1, p2);
        cur_min[1][x + 1] = PathStep(c, at(prev[1], x), prev_min[1][x + 1], at(cur[1], x), K, p1, p2);
        cur_min[2][x + 1] = PathStep(c, at(prev[2], x + 1), prev_min[2][x + 2], at(cur[2], x), K, p1, p2);
        h_min = PathStep(c, h_prev.data() + 1, h_min, h_cur.data() + 1, K, p1, p2);
        std::swap(h_prev, h_cur);
        Cost* s = px(sum_base, x);
        const Cost *a = at(cur[0], x), *b = at(cur[1], x), *d = at(cur[2], x), *e = h_prev.data() + 1;
        SumPaths(a, b, d, e, s, K);
      }
      std::fill(h_prev.begin(), h_prev.end(), 0);
      h_prev[0] = h_prev[K + 1] = kSentinel;
      h_min = 0;
      for (int x = W - 1; x >= 0; --x) {
        h_min = PathStep(px(cost_base, x), h_prev.data() + 1, h_min, h_cur.data() + 1, K, p1, p2);
        std::swap(h_prev, h_cur);
        Cost* s = px(sum_base, x);
        const Cost* e = h_prev.data() + 1;
        AddPath(e, s, K);
      }
      for (int p = 0; p < 3; ++p) {
        std::swap(prev[p], cur[p]);
        std::swap(prev_min[p], cur_min[p]);
      }
    }

    if (!eight_paths) finish_row(y, S);  // else the backward pass adds three paths first
  }

  // Eight paths: rows stream bottom to top for the down-left, down and down-right paths.
  if (eight_paths) {
    for (int p = 0; p < 3; ++p) {
      std::fill(prev[p].begin(), prev[p].end(), 0);
      std::fill(prev_min[p].begin(), prev_min[p].end(), 0);
      set_sentinels(prev[p]);
    }
    for (int y = Ht - 1; y >= 0; --y) {
      Cost* c_row = volume_cost + y * path_row;
      Cost* s_row = volume_sum + y * path_row;
      for (int x = 0; x < W; ++x) {
        const Cost* c = px(c_row, x);
        cur_min[0][x + 1] = PathStep(c, at(prev[0], x - 1), prev_min[0][x], at(cur[0], x), K, p1, p2);
        cur_min[1][x + 1] = PathStep(c, at(prev[1], x), prev_min[1][x + 1], at(cur[1], x), K, p1, p2);
        cur_min[2][x + 1] = PathStep(c, at(prev[2], x + 1), prev_min[2][x + 2], at(cur[2], x), K, p1, p2);
        AddPaths(at(cur[0], x), at(cur[1], x), at(cur[2], x), px(s_row, x), K);
      }
      for (int p = 0; p < 3; ++p) {
        std::swap(prev[p], cur[p]);
        std::swap(prev_min[p], cur_min[p]);
      }
      finish_row(y, s_row);
    }
  }
  return out;
}

}  // namespace rovernav::stereo::internal
