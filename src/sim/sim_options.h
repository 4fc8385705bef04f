#pragma once
// Everything that defines a simulated scene and traverse. A preset (Preset()) fills these with
// the terrains the seeds measured on; JSON round-trips them (datasets/presets/*.json).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace rovernav::sim {

struct SiteOptions {
  std::string name = "Jezero";
  std::string body = "Mars";     // "Mars" (3396190 m sphere) or "Earth" (WGS84)
  double lat_deg = 18.4447;      // site-frame origin
  double lon_deg = 77.4508;
  double height_m = -2500.0;     // origin height above the body's sphere/ellipsoid
  std::string crs = "equirectangular";  // orbital CRS: "equirectangular" (Mars) or "utm" (Earth)
};

struct TerrainOptions {
  double grid_m = 0.02;               // heightfield post spacing of the rover-scale terrain
  double tile_m = 8.0;                // terrain tile edge (tiles are generated lazily, cached)
  double relief_amplitude_m = 0.5;    // fBm amplitude at relief_wavelength_m
  double relief_wavelength_m = 64.0;  // longest fBm wavelength
  double hurst = 0.8;                 // fBm Hurst exponent (amplitude ~ wavelength^hurst)
  double crater_density_per_km2 = 300;  // craters with diameter >= crater_min_diameter_m
  double crater_min_diameter_m = 2.0;
  double crater_max_diameter_m = 24.0;
  double soil_albedo = 0.24;          // mean Lambert albedo of sand/soil
  double soil_albedo_variation = 0.25;  // relative amplitude of decimetre-to-metre albedo patches
  double gravel_fraction = 0.2;       // 0..1 density of pebbles in the fine texture
  double gravel_contrast = 0.2;       // relative albedo contrast of pebbles
  double ripple_amplitude_m = 0.0;    // aeolian ripple height (0: none)
  double ripple_wavelength_m = 0.6;
};

// Golombek & Rapp (1997) cumulative fractional area F(D) = k exp(-q(k) D), q = 1.79 + 0.152 / k.
struct RockOptions {
  double k = 0.08;                 // total fractional area covered by rocks
  double min_diameter_m = 0.06;    // smaller ones are left to the gravel texture
  double max_diameter_m = 2.0;
  double height_ratio_min = 0.25;   // visible height / diameter (the model's mean is ~0.5)
  double height_ratio_max = 0.6;
  double albedo_min = 0.12;        // rock Lambert albedo range
  double albedo_max = 0.30;
  double shape_noise = 0.15;       // amplitude of the outline's low harmonics (0: ellipses)
};

struct OutcropOptions {
  double area_fraction = 0.03;     // expected fraction of the ground covered by slabs
  double radius_min_m = 1.5;
  double radius_max_m = 6.0;
  double thickness_min_m = 0.05;   // slab top above the surrounding soil
  double thickness_max_m = 0.25;
  double albedo = 0.32;            // slab albedo (lighter than soil on Mars)
  bool salar = false;              // bright, thin, cracked salt crust (Atacama)
};

struct SunOptions {
  double azimuth_deg = 135.0;    // clockwise from north
  double elevation_deg = 35.0;
  double ambient = 0.18;         // diffuse sky fraction of the illumination
};

struct RigOptions {
  std::string name;
  bool enabled = true;
  int width = 512;
  int height = 384;
  double hfov_deg = 66.0;        // edge to edge across the image's width (field angle for CAHV eyes)
  double baseline_m = 0.12;
  std::array<double, 3> position_body_m{0.3, 0.06, 0.5};  // left camera in the body frame
  double pitch_down_deg = 20.0;
  // "pinhole" (ideal, the manifest's intrinsics), "cahvor" (Gennery 2001 radial distortion) or
  // "cahvore" (Gennery 2006, a fisheye): docs/simulator.md, "Camera models".
  std::string camera_model = "pinhole";
  // R (r0, r1, r2) of CAHVOR and CAHVORE, about O = A. The default is MSL's left Navcam
  // (NLB_516721703EDR_F0540992CCAM15900M1, tests/geometry/cahv_test_models.h).
  std::array<double, 3> cahv_r{0.0, 0.000118317, 0.0063923};
  int cahvore_type = 3;            // T: 1 perspective, 2 fisheye, 3 general (linearity P)
  double cahvore_linearity = 0.37; // P of type 3 (MSL's Hazcams: 0.37)
  // A CAHV-family eye is rendered through pinhole views sampled at least this many times per
  // output pixel along each axis (then resampled bilinearly): 2 keeps the pinhole rigs' sharpness.
  double render_oversample = 2.0;
  std::string profile;  // the sensor profile the manifest names (datasets/profiles/NAME.json); empty: none
};

struct ImagingOptions {
  double gain = 1.0;               // DN = 255 * gain * exposure * radiance / reference radiance
  double noise_sigma_dn = 1.2;     // read noise, DN (8-bit)
  double shot_noise = 0.2;         // shot noise sigma = shot_noise * sqrt(DN)
  double blur_sigma_px = 0.55;     // optics blur (Gaussian sigma, pixels)
  double vignetting = 0.25;        // fractional darkening at the image corners
  double glare = 0.0;              // veiling glare toward the sun, fraction of full scale
  double exposure_ratio_right = 1.0;  // right camera exposure / left camera exposure
  double exposure_jitter = 0.02;   // per-frame random exposure change (relative sigma)
  double sky_brightness = 1.3;     // sky radiance relative to a sunlit albedo-0.25 surface
  double max_range_m = 45.0;       // terrain beyond this range is not rendered (sky)
};

struct PathOptions {
  double length_m = 30.0;          // driven distance
  double frame_spacing_m = 0.5;    // a stereo frame every this many metres
  double waypoint_spacing_m = 8.0; // waypoints of the smooth path
  double turn_sigma_deg = 25.0;    // heading change between waypoints
  double initial_heading_deg = 0;  // counterclockwise from east; NaN-free
  double speed_m_s = 0.05;         // for timestamps
  double wheelbase_m = 0.8;        // contact points fore/aft of the body origin
  double track_m = 0.7;            // contact points left/right
  double odometry_slip_mean = 0.03;   // wheel odometry over-reads distance by this fraction
  double odometry_slip_sigma = 0.02;  // per-step slip variation
  double heading_drift_deg_per_m = 0.15;  // gyro bias random walk sigma per sqrt(m)
  double attitude_noise_deg = 0.1;  // IMU roll/pitch noise per frame
  int frames_per_sol = 0;          // frames of a sol (sols 1, 2, ... in path order); 0: every frame on sol 1
};

struct OrbitalOptions {
  bool enabled = true;
  double ortho_m_per_px = 0.25;
  double dem_m_per_px = 1.0;
  double margin_m = 20.0;          // around the traverse's bounding box
  std::array<double, 2> misregistration_m{0, 0};  // map shows the ground displaced by (east, north)
  double speckle_sigma = 0.0;      // multiplicative speckle noise (relative sigma)
  double noise_sigma_dn = 1.0;
};

struct SimOptions {
  std::string preset = "rocky";
  std::uint64_t seed = 1;
  SiteOptions site;
  TerrainOptions terrain;
  RockOptions rocks;
  OutcropOptions outcrops;
  SunOptions sun;
  RigOptions locam;
  RigOptions navcam;
  RigOptions hazcam;               // front Hazcams, CAHVORE; disabled in every preset
  ImagingOptions imaging;
  PathOptions path;
  OrbitalOptions orbital;
  bool write_depth = true;         // truth/depth/*: float32 TIFF per left image
  int tile_cache = 160;            // terrain tiles kept in memory

  std::string Validate() const;    // empty when valid
};

// Names of the built-in presets: rocky, flat, atacama, tenerife, katwijk, tiny.
std::vector<std::string> PresetNames();
// Throws InputError for an unknown name.
SimOptions Preset(const std::string& name);

std::string OptionsToJson(const SimOptions& options);
// Missing fields keep the values of `base`; throws InputError on malformed JSON.
SimOptions OptionsFromJson(const std::string& json_text, const SimOptions& base);

}  // namespace rovernav::sim
