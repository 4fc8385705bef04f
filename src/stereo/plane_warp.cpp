#include "stereo/plane_warp.h"

#include <algorithm>
#include <atomic>
#include <climits>
#include <cmath>
#include <immintrin.h>
#include <opencv2/imgproc.hpp>

namespace rovernav::stereo::internal {
namespace {

// OpenCV's fixed-point resampling: positions in 1/32 pixel, weights summing to 2^15.
constexpr int kTabBits = 5, kTabSize = 1 << kTabBits;
// cv::warpPerspective's blocks of at most 32 x 32 pixels, 16 rows high.
constexpr int kBlockArea = 32 * 32, kBlockRows = 16;

// Bilinear samples of eight pixels at once: offset[i] is the top-left byte of pixel i's 2 x 2 source
// square in the padded image; fx, fy its position within the square in 1/32 pixel. The weights
// (32 - fx)(32 - fy) ... sum to 1024 = 2^15 / 32, so ((sum + 512) >> 10) is OpenCV's
// ((32 x sum + 2^14) >> 15) (its one weight table entry off by one, (0, 0), gives the same bytes).
__attribute__((target("avx2"))) int SampleAvx2(const std::uint8_t* padded, int step, const int* offset,
                                               const int* fx, const int* fy, int count, std::uint8_t* out) {
  const __m256i low_byte = _mm256_set1_epi32(0xFF), full = _mm256_set1_epi32(kTabSize),
                half = _mm256_set1_epi32(512);
  int i = 0;
  for (; i + 8 <= count; i += 8) {
    const __m256i o = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(offset + i));
    const __m256i row0 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(padded), o, 1);
    const __m256i row1 = _mm256_i32gather_epi32(reinterpret_cast<const int*>(padded + step), o, 1);
    const __m256i ax = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fx + i));
    const __m256i ay = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(fy + i));
    const __m256i bx = _mm256_sub_epi32(full, ax), by = _mm256_sub_epi32(full, ay);
    const __m256i top =
        _mm256_add_epi32(_mm256_mullo_epi32(bx, _mm256_and_si256(row0, low_byte)),
                         _mm256_mullo_epi32(ax, _mm256_and_si256(_mm256_srli_epi32(row0, 8), low_byte)));
    const __m256i bottom =
        _mm256_add_epi32(_mm256_mullo_epi32(bx, _mm256_and_si256(row1, low_byte)),
                         _mm256_mullo_epi32(ax, _mm256_and_si256(_mm256_srli_epi32(row1, 8), low_byte)));
    const __m256i value = _mm256_srli_epi32(
        _mm256_add_epi32(_mm256_add_epi32(_mm256_mullo_epi32(by, top), _mm256_mullo_epi32(ay, bottom)), half), 10);
    const __m128i words = _mm_packus_epi32(_mm256_castsi256_si128(value), _mm256_extracti128_si256(value, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(out + i), _mm_packus_epi16(words, words));
  }
  return i;
}

// SampleAvx2's arithmetic on sixteen pixels at once; the values fit a byte (at most
// (32 x 32 x 255 + 512) >> 10 = 255), so they are truncated to bytes, not saturated.
__attribute__((target("avx512f"))) int SampleAvx512(const std::uint8_t* padded, int step, const int* offset,
                                                    const int* fx, const int* fy, int count,
                                                    std::uint8_t* out) {
  const __m512i low_byte = _mm512_set1_epi32(0xFF), full = _mm512_set1_epi32(kTabSize),
                half = _mm512_set1_epi32(512);
  int i = 0;
  for (; i + 16 <= count; i += 16) {
    const __m512i o = _mm512_loadu_si512(offset + i);
    const __m512i row0 = _mm512_i32gather_epi32(o, padded, 1);
    const __m512i row1 = _mm512_i32gather_epi32(o, padded + step, 1);
    const __m512i ax = _mm512_loadu_si512(fx + i), ay = _mm512_loadu_si512(fy + i);
    const __m512i bx = _mm512_sub_epi32(full, ax), by = _mm512_sub_epi32(full, ay);
    const __m512i top =
        _mm512_add_epi32(_mm512_mullo_epi32(bx, _mm512_and_si512(row0, low_byte)),
                         _mm512_mullo_epi32(ax, _mm512_and_si512(_mm512_srli_epi32(row0, 8), low_byte)));
    const __m512i bottom =
        _mm512_add_epi32(_mm512_mullo_epi32(bx, _mm512_and_si512(row1, low_byte)),
                         _mm512_mullo_epi32(ax, _mm512_and_si512(_mm512_srli_epi32(row1, 8), low_byte)));
    const __m512i value = _mm512_srli_epi32(
        _mm512_add_epi32(_mm512_add_epi32(_mm512_mullo_epi32(by, top), _mm512_mullo_epi32(ay, bottom)), half),
        10);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm512_cvtepi32_epi8(value));
  }
  return i;
}

std::atomic<bool> g_simd_allowed{true};  // PlaneWarper::UseSimdForTesting

bool HasAvx2() {
  static const bool has = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
  return has && g_simd_allowed.load(std::memory_order_relaxed);
}

bool HasAvx512() {
  static const bool has = (__builtin_cpu_init(), __builtin_cpu_supports("avx512f"));
  return has && g_simd_allowed.load(std::memory_order_relaxed);
}

// The positions' loop vectorises (AVX-512 clone: eight doubles per instruction, AVX2 four; no
// FMA, which would change the rounding: the file compiles with -ffp-contract=off, since AVX-512
// implies FMA).
__attribute__((target_clones("avx512f", "avx2", "default"))) void WarpRows(const cv::Mat& padded, int width,
                                                                           int height, const double* M,
                                                                           cv::Mat* dst) {
  const std::uint8_t* source = padded.ptr<std::uint8_t>(0);
  const int step = static_cast<int>(padded.step);
  const int rows = dst->rows, cols = dst->cols;
  const int block_cols = std::min(kBlockArea / std::min(kBlockRows, rows), cols);
  const bool avx2 = HasAvx2(), avx512 = HasAvx512();
  alignas(32) int offset[kBlockArea], fx[kBlockArea], fy[kBlockArea];
  for (int y = 0; y < rows; ++y) {
    std::uint8_t* out = dst->ptr<std::uint8_t>(y);
    for (int x0 = 0; x0 < cols; x0 += block_cols) {
      const int n = std::min(block_cols, cols - x0);
      const double X0 = M[0] * x0 + M[1] * y + M[2], Y0 = M[3] * x0 + M[4] * y + M[5],
                   W0 = M[6] * x0 + M[7] * y + M[8];
      for (int i = 0; i < n; ++i) {
        const double xi = i;
        double w = W0 + M[6] * xi;
        w = w != 0 ? kTabSize / w : 0.0;
        const double px = std::max(static_cast<double>(INT_MIN), std::min(static_cast<double>(INT_MAX), (X0 + M[0] * xi) * w));
        const double py = std::max(static_cast<double>(INT_MIN), std::min(static_cast<double>(INT_MAX), (Y0 + M[3] * xi) * w));
        const int X = static_cast<int>(std::nearbyint(px)), Y = static_cast<int>(std::nearbyint(py));
        // The replicated border as a clamp: a square left of or above the image reads the padding.
        const int sx = std::clamp(X >> kTabBits, -1, width - 1), sy = std::clamp(Y >> kTabBits, -1, height - 1);
        offset[i] = (sy + 1) * step + sx + 1;
        fx[i] = X & (kTabSize - 1);
        fy[i] = Y & (kTabSize - 1);
      }
      std::uint8_t* o = out + x0;
      int i = avx512 ? SampleAvx512(source, step, offset, fx, fy, n, o) : 0;
      if (avx2) i += SampleAvx2(source, step, offset + i, fx + i, fy + i, n - i, o + i);
      for (; i < n; ++i) {
        const std::uint8_t* p = source + offset[i];
        const int ax = fx[i], bx = kTabSize - ax;
        const int top = bx * p[0] + ax * p[1], bottom = bx * p[step] + ax * p[step + 1];
        o[i] = static_cast<std::uint8_t>(((kTabSize - fy[i]) * top + fy[i] * bottom + 512) >> 10);
      }
    }
  }
}

}  // namespace

PlaneWarper::PlaneWarper(const cv::Mat& src) : width_(src.cols), height_(src.rows) {
  CV_Assert(src.type() == CV_8UC1 && src.cols > 0 && src.rows > 0 && src.cols <= SHRT_MAX && src.rows <= SHRT_MAX);
  // Three columns after: the gathers read four bytes from the last square's left column.
  cv::copyMakeBorder(src, padded_, 1, 1, 1, 3, cv::BORDER_REPLICATE);
}

void PlaneWarper::UseSimdForTesting(bool use) { g_simd_allowed.store(use, std::memory_order_relaxed); }

void PlaneWarper::Warp(const cv::Matx33d& M, cv::Size size, cv::Mat* dst) const {
  dst->create(size, CV_8UC1);
  WarpRows(padded_, width_, height_, M.val, dst);
}

}  // namespace rovernav::stereo::internal
