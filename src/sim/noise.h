#pragma once
// Seeded, stateless noise functions: every value is a pure function of (seed, position), so a
// terrain tile generated in any order, on any thread, gives the same bytes.
#include <cstdint>

namespace rovernav::sim {

// 64-bit integer hash (SplitMix64 finaliser) and helpers.
std::uint64_t Hash64(std::uint64_t x);
std::uint64_t HashCombine(std::uint64_t seed, std::int64_t a, std::int64_t b = 0, std::int64_t c = 0);
// Uniform double in [0, 1) from a hash.
inline double HashToUnit(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// 2D gradient (Perlin) noise, roughly in [-1, 1], unit lattice spacing.
double GradientNoise(std::uint64_t seed, double x, double y);

// Fractional Brownian motion: octaves of gradient noise from base_wavelength_m down by factors of
// two; octave i has amplitude (wavelength_i / base_wavelength)^hurst, so the power spectrum falls
// as f^-(2 hurst + 2) (the self-affine relief of planetary surfaces). Roughly in [-1.5, 1.5].
double Fbm(std::uint64_t seed, double x_m, double y_m, double base_wavelength_m, int octaves, double hurst);
// Octaves [first_octave, end_octave) of the same sum (Fbm = FbmOctaves(..., 0, octaves, ...)).
double FbmOctaves(std::uint64_t seed, double x_m, double y_m, double base_wavelength_m, int first_octave,
                  int end_octave, double hurst);

// Distance to the nearest and second-nearest cell point of a jittered grid (Worley noise), in
// lattice units; f2 - f1 is small on the cracks of a polygonal pattern.
struct WorleyResult {
  double f1 = 0;
  double f2 = 0;
  std::uint64_t cell_hash = 0;  // identifies the nearest cell (per-polygon albedo)
};
WorleyResult Worley(std::uint64_t seed, double x, double y);

}  // namespace rovernav::sim
