#include "sim/noise.h"

#include <cmath>

namespace rovernav::sim {

std::uint64_t Hash64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t HashCombine(std::uint64_t seed, std::int64_t a, std::int64_t b, std::int64_t c) {
  std::uint64_t h = Hash64(seed ^ 0x5851f42d4c957f2dULL);
  h = Hash64(h ^ static_cast<std::uint64_t>(a));
  h = Hash64(h ^ static_cast<std::uint64_t>(b) * 0x2545f4914f6cdd1dULL);
  h = Hash64(h ^ static_cast<std::uint64_t>(c) * 0x9e3779b97f4a7c15ULL);
  return h;
}

namespace {

inline double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

inline double Grad(std::uint64_t seed, std::int64_t ix, std::int64_t iy, double dx, double dy) {
  // 16 evenly spaced unit gradients.
  static constexpr double kCos[16] = {1,        0.92388,  0.707107,  0.382683, 0,        -0.382683,
                                      -0.707107, -0.92388, -1,       -0.92388, -0.707107, -0.382683,
                                      0,        0.382683, 0.707107,  0.92388};
  const unsigned k = static_cast<unsigned>(
      Hash64(seed ^ (static_cast<std::uint64_t>(ix) * 0x9e3779b97f4a7c15ULL) ^
             (static_cast<std::uint64_t>(iy) * 0xc2b2ae3d27d4eb4fULL)) >> 60);
  return kCos[k] * dx + kCos[(k + 12) & 15] * dy;
}

}  // namespace

double GradientNoise(std::uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double dx = x - fx, dy = y - fy;
  const double u = Fade(dx), v = Fade(dy);
  const double n00 = Grad(seed, ix, iy, dx, dy);
  const double n10 = Grad(seed, ix + 1, iy, dx - 1, dy);
  const double n01 = Grad(seed, ix, iy + 1, dx, dy - 1);
  const double n11 = Grad(seed, ix + 1, iy + 1, dx - 1, dy - 1);
  const double a = n00 + u * (n10 - n00);
  const double b = n01 + u * (n11 - n01);
  return 1.4 * (a + v * (b - a));
}

namespace {

// Per-octave rotations by an irrational angle, so the lattices of the octaves never line up.
struct OctaveRotations {
  double c[64], s[64];
  OctaveRotations() {
    for (int i = 0; i < 64; ++i) {
      c[i] = std::cos(0.61803398875 * (i + 1));
      s[i] = std::sin(0.61803398875 * (i + 1));
    }
  }
};
const OctaveRotations kRotations;

}  // namespace

double FbmOctaves(std::uint64_t seed, double x_m, double y_m, double base_wavelength_m, int first_octave,
                  int end_octave, double hurst) {
  double sum = 0;
  const double gain = std::pow(0.5, hurst);
  double wavelength = base_wavelength_m * std::pow(0.5, first_octave);
  double amplitude = std::pow(gain, first_octave);
  for (int i = first_octave; i < end_octave && i < 64; ++i) {
    const double c = kRotations.c[i], s = kRotations.s[i];
    const double u = (c * x_m - s * y_m) / wavelength, v = (s * x_m + c * y_m) / wavelength;
    sum += amplitude * GradientNoise(seed + 7919ULL * static_cast<std::uint64_t>(i), u + 17.3 * i, v - 5.1 * i);
    wavelength *= 0.5;
    amplitude *= gain;
  }
  return sum;
}

double Fbm(std::uint64_t seed, double x_m, double y_m, double base_wavelength_m, int octaves, double hurst) {
  return FbmOctaves(seed, x_m, y_m, base_wavelength_m, 0, octaves, hurst);
}

WorleyResult Worley(std::uint64_t seed, double x, double y) {
  const auto ix = static_cast<std::int64_t>(std::floor(x)), iy = static_cast<std::int64_t>(std::floor(y));
  WorleyResult r;
  r.f1 = r.f2 = 1e9;
  for (std::int64_t j = iy - 1; j <= iy + 1; ++j) {
    for (std::int64_t i = ix - 1; i <= ix + 1; ++i) {
      const std::uint64_t h = HashCombine(seed, i, j, 77);
      const double px = static_cast<double>(i) + HashToUnit(h);
      const double py = static_cast<double>(j) + HashToUnit(Hash64(h));
      const double d = std::hypot(px - x, py - y);
      if (d < r.f1) {
        r.f2 = r.f1;
        r.f1 = d;
        r.cell_hash = h;
      } else if (d < r.f2) {
        r.f2 = d;
      }
    }
  }
  return r;
}

}  // namespace rovernav::sim
