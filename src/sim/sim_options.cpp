#include "sim/sim_options.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "sim/cahv_eye.h"

namespace rovernav::sim {

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SiteOptions, name, body, lat_deg, lon_deg, height_m, crs)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TerrainOptions, grid_m, tile_m, relief_amplitude_m,
                                                relief_wavelength_m, hurst, crater_density_per_km2,
                                                crater_min_diameter_m, crater_max_diameter_m, soil_albedo,
                                                soil_albedo_variation, gravel_fraction, gravel_contrast,
                                                ripple_amplitude_m, ripple_wavelength_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RockOptions, k, min_diameter_m, max_diameter_m, height_ratio_min,
                                                height_ratio_max, albedo_min, albedo_max, shape_noise)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OutcropOptions, area_fraction, radius_min_m, radius_max_m,
                                                thickness_min_m, thickness_max_m, albedo, salar)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SunOptions, azimuth_deg, elevation_deg, ambient)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RigOptions, name, enabled, width, height, hfov_deg, baseline_m,
                                                position_body_m, pitch_down_deg, camera_model, cahv_r, cahvore_type,
                                                cahvore_linearity, render_oversample, profile)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(ImagingOptions, gain, noise_sigma_dn, shot_noise, blur_sigma_px,
                                                vignetting, glare, exposure_ratio_right, exposure_jitter,
                                                sky_brightness, max_range_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(PathOptions, length_m, frame_spacing_m, waypoint_spacing_m,
                                                turn_sigma_deg, initial_heading_deg, speed_m_s, wheelbase_m,
                                                track_m, odometry_slip_mean, odometry_slip_sigma,
                                                heading_drift_deg_per_m, attitude_noise_deg, frames_per_sol)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(OrbitalOptions, enabled, ortho_m_per_px, dem_m_per_px, margin_m,
                                                misregistration_m, speckle_sigma, noise_sigma_dn)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SimOptions, preset, seed, site, terrain, rocks, outcrops, sun,
                                                locam, navcam, hazcam, imaging, path, orbital, write_depth,
                                                tile_cache)

namespace {

bool Finite(std::initializer_list<double> values) {
  for (double v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

std::string ValidateRig(const RigOptions& rig) {
  // Checked even for a disabled rig: a misspelt model would otherwise surface only once enabled.
  if (rig.camera_model != "pinhole" && rig.camera_model != "cahvor" && rig.camera_model != "cahvore")
    return "rig " + rig.name + ": camera_model must be pinhole, cahvor or cahvore, got '" + rig.camera_model + "'";
  if (!rig.enabled) return "";
  if (rig.width < 16 || rig.height < 16 || rig.width > 8192 || rig.height > 8192)
    return "rig " + rig.name + ": image size must be 16..8192 px";
  if (!(rig.hfov_deg > 5 && rig.hfov_deg < 150)) return "rig " + rig.name + ": hfov_deg must be in (5, 150)";
  if (!(rig.baseline_m > 0 && rig.baseline_m < 5)) return "rig " + rig.name + ": baseline_m must be in (0, 5)";
  if (!Finite({rig.position_body_m[0], rig.position_body_m[1], rig.position_body_m[2], rig.pitch_down_deg}))
    return "rig " + rig.name + ": position/pitch must be finite";
  if (!(rig.position_body_m[2] > 0.1)) return "rig " + rig.name + ": camera must be > 0.1 m above the ground";
  if (IsCahvFamily(rig)) {
    if (!Finite({rig.cahv_r[0], rig.cahv_r[1], rig.cahv_r[2]})) return "rig " + rig.name + ": cahv_r must be finite";
    if (rig.cahvore_type < 1 || rig.cahvore_type > 3) return "rig " + rig.name + ": cahvore_type must be 1, 2 or 3";
    if (!(rig.cahvore_linearity >= 0 && rig.cahvore_linearity <= 1))
      return "rig " + rig.name + ": cahvore_linearity must be in [0, 1]";
    if (!(rig.render_oversample >= 1 && rig.render_oversample <= 4))
      return "rig " + rig.name + ": render_oversample must be in [1, 4]";
    try {
      EyeModelInCameraFrame(rig);
    } catch (const InputError& e) {
      return "rig " + rig.name + ": " + e.what();
    }
  }
  return "";
}

}  // namespace

std::string SimOptions::Validate() const {
  if (site.body != "Mars" && site.body != "Earth") return "site.body must be Mars or Earth";
  if (!(std::abs(site.lat_deg) < 80) || !std::isfinite(site.lon_deg)) return "site latitude must be in (-80, 80)";
  if (site.crs != "equirectangular" && site.crs != "utm") return "site.crs must be equirectangular or utm";
  if (site.crs == "utm" && site.body != "Earth") return "site.crs utm needs body Earth";
  if (site.crs == "equirectangular" && site.body != "Mars") return "site.crs equirectangular needs body Mars";
  const TerrainOptions& t = terrain;
  if (!(t.grid_m >= 0.005 && t.grid_m <= 0.2)) return "terrain.grid_m must be in [0.005, 0.2]";
  if (!(t.tile_m >= 1 && t.tile_m <= 64) || t.tile_m / t.grid_m > 2048)
    return "terrain.tile_m must be in [1, 64] with at most 2048 posts per tile";
  if (!Finite({t.relief_amplitude_m, t.relief_wavelength_m, t.hurst, t.crater_density_per_km2,
               t.ripple_amplitude_m, t.ripple_wavelength_m}) ||
      t.relief_amplitude_m < 0 || t.relief_wavelength_m <= 0 || t.crater_density_per_km2 < 0)
    return "terrain relief/crater parameters must be finite and non-negative";
  if (!(t.crater_min_diameter_m > 0 && t.crater_max_diameter_m >= t.crater_min_diameter_m &&
        t.crater_max_diameter_m <= 8 * t.tile_m))
    return "terrain crater diameters must satisfy 0 < min <= max <= 8 tile_m";
  if (!(t.soil_albedo > 0 && t.soil_albedo < 1)) return "terrain.soil_albedo must be in (0, 1)";
  if (!(rocks.k >= 0 && rocks.k < 0.6)) return "rocks.k must be in [0, 0.6)";
  if (!(rocks.min_diameter_m > 0 && rocks.max_diameter_m > rocks.min_diameter_m &&
        rocks.max_diameter_m <= terrain.tile_m / 2))
    return "rocks diameters must satisfy 0 < min < max <= tile_m / 2";
  if (!(rocks.height_ratio_min > 0 && rocks.height_ratio_max >= rocks.height_ratio_min &&
        rocks.height_ratio_max <= 1.5))
    return "rocks height ratios must satisfy 0 < min <= max <= 1.5";
  if (!(outcrops.area_fraction >= 0 && outcrops.area_fraction < 0.8)) return "outcrops.area_fraction in [0, 0.8)";
  if (!(outcrops.radius_min_m > 0 && outcrops.radius_max_m >= outcrops.radius_min_m && outcrops.radius_max_m <= 16))
    return "outcrops radii must satisfy 0 < min <= max <= 16";
  if (!(sun.elevation_deg >= 5 && sun.elevation_deg <= 90)) return "sun.elevation_deg must be in [5, 90]";
  if (!(sun.ambient >= 0 && sun.ambient < 1)) return "sun.ambient must be in [0, 1)";
  if (std::string e = ValidateRig(locam); !e.empty()) return e;
  if (std::string e = ValidateRig(navcam); !e.empty()) return e;
  if (std::string e = ValidateRig(hazcam); !e.empty()) return e;
  if (!locam.enabled && !navcam.enabled && !hazcam.enabled) return "at least one rig must be enabled";
  const std::array<const RigOptions*, 3> rigs{&locam, &navcam, &hazcam};
  for (std::size_t i = 0; i < rigs.size(); ++i)
    for (std::size_t j = i + 1; j < rigs.size(); ++j)
      if (rigs[i]->enabled && rigs[j]->enabled && rigs[i]->name == rigs[j]->name) return "rig names must differ";
  if (!(imaging.gain > 0) || imaging.noise_sigma_dn < 0 || imaging.shot_noise < 0 || imaging.blur_sigma_px < 0 ||
      !(imaging.vignetting >= 0 && imaging.vignetting < 1) || imaging.glare < 0 ||
      !(imaging.exposure_ratio_right > 0) || imaging.exposure_jitter < 0 || !(imaging.max_range_m > 2))
    return "imaging parameters out of range";
  if (!(path.length_m >= 0 && path.length_m <= 5000)) return "path.length_m must be in [0, 5000]";
  if (!(path.frame_spacing_m >= 0.05)) return "path.frame_spacing_m must be >= 0.05";
  if (path.frames_per_sol < 0) return "path.frames_per_sol must be >= 0";
  if (!(path.waypoint_spacing_m >= 1)) return "path.waypoint_spacing_m must be >= 1";
  if (!(path.speed_m_s > 0) || !(path.wheelbase_m > 0) || !(path.track_m > 0)) return "path rover geometry must be > 0";
  if (!Finite({path.turn_sigma_deg, path.initial_heading_deg, path.odometry_slip_mean, path.odometry_slip_sigma,
               path.heading_drift_deg_per_m, path.attitude_noise_deg}))
    return "path noise parameters must be finite";
  if (!(orbital.ortho_m_per_px >= 0.05 && orbital.ortho_m_per_px <= 10)) return "orbital.ortho_m_per_px in [0.05, 10]";
  if (!(orbital.dem_m_per_px >= orbital.ortho_m_per_px && orbital.dem_m_per_px <= 50))
    return "orbital.dem_m_per_px must be >= ortho_m_per_px and <= 50";
  if (!(orbital.margin_m >= 0 && orbital.margin_m <= 500)) return "orbital.margin_m in [0, 500]";
  if (!Finite({orbital.misregistration_m[0], orbital.misregistration_m[1]}) || orbital.speckle_sigma < 0 ||
      orbital.noise_sigma_dn < 0)
    return "orbital misregistration/speckle must be finite, speckle >= 0";
  if (tile_cache < 16) return "tile_cache must be >= 16";
  return "";
}

namespace {

SimOptions Base() {
  SimOptions o;
  o.locam.name = "locam";
  o.navcam.name = "navcam";
  o.navcam.width = 1024;
  o.navcam.height = 1024;
  o.navcam.hfov_deg = 45.0;
  o.navcam.baseline_m = 0.42;
  o.navcam.position_body_m = {0.2, 0.21, 1.0};
  o.navcam.pitch_down_deg = 30.0;
  // MSL's front Hazcams (Maki et al. 2012, "The Mars Science Laboratory Engineering Cameras",
  // Space Sci. Rev. 170): a CAHVORE fisheye of ~124 deg square field, 1024 x 1024 (downlinked
  // 2x2 binned as 512 x 512), on the front of the body below the deck, ~0.7-0.8 m above the
  // ground, boresight 45 deg below the horizon, stereo baseline 16.7 cm. Distortion and linearity
  // are those of the MSL rear Hazcam label in tests/geometry/cahv_test_models.h (T = 3, P = 0.37).
  // Disabled: enabling it leaves every other rig's images unchanged.
  o.hazcam.name = "hazcam";
  o.hazcam.enabled = false;
  o.hazcam.camera_model = "cahvore";
  o.hazcam.profile = "hazcam";  // its VO settings (docs/experiments.md, "Mission camera models")
  o.hazcam.width = 512;
  o.hazcam.height = 512;
  o.hazcam.hfov_deg = 120.0;
  o.hazcam.baseline_m = 0.167;
  o.hazcam.position_body_m = {0.45, 0.0835, 0.8};  // ahead of the front wheels, the pair centred
  o.hazcam.pitch_down_deg = 45.0;
  o.hazcam.cahv_r = {4.0e-06, -0.014132, -0.00714};
  o.hazcam.cahvore_type = 3;
  o.hazcam.cahvore_linearity = 0.37;
  return o;
}

void EarthSite(SimOptions& o, const std::string& name, double lat, double lon, double height) {
  o.site.name = name;
  o.site.body = "Earth";
  o.site.lat_deg = lat;
  o.site.lon_deg = lon;
  o.site.height_m = height;
  o.site.crs = "utm";
}

}  // namespace

std::vector<std::string> PresetNames() { return {"rocky", "flat", "atacama", "tenerife", "katwijk", "tiny"}; }

SimOptions Preset(const std::string& name) {
  SimOptions o = Base();
  o.preset = name;
  if (name == "rocky") {
    // 000 Sec. 5.1 "rocky": dense rock field, k ~ 0.12 (between the Viking Lander sites).
    o.rocks.k = 0.12;
    o.terrain.relief_amplitude_m = 0.6;
    o.terrain.gravel_fraction = 0.1;  // Harris density of the real Navcam images (docs/simulator.md)
  } else if (name == "flat") {
    // 000 Sec. 5.1 "flat": smooth plains, few rocks, sand with ripples.
    o.rocks.k = 0.02;
    o.terrain.relief_amplitude_m = 0.25;
    o.terrain.crater_density_per_km2 = 150;
    o.terrain.ripple_amplitude_m = 0.02;
    o.terrain.gravel_fraction = 0.1;
    o.outcrops.area_fraction = 0.01;
  } else if (name == "atacama") {
    // 002: bright salars and scattered large rocks.
    EarthSite(o, "Atacama", -23.4600, -68.2300, 2300.0);
    o.rocks.k = 0.04;
    o.rocks.min_diameter_m = 0.15;
    o.rocks.max_diameter_m = 2.5;
    o.rocks.albedo_min = 0.10;
    o.rocks.albedo_max = 0.22;
    o.terrain.soil_albedo = 0.30;
    o.terrain.relief_amplitude_m = 0.4;
    o.terrain.crater_density_per_km2 = 0;
    o.outcrops.salar = true;
    o.outcrops.area_fraction = 0.12;
    o.outcrops.radius_min_m = 3.0;
    o.outcrops.radius_max_m = 10.0;
    o.outcrops.thickness_min_m = 0.02;
    o.outcrops.thickness_max_m = 0.05;
    o.outcrops.albedo = 0.60;
    o.sun.elevation_deg = 50.0;
    o.sun.azimuth_deg = 20.0;
    o.sun.ambient = 0.12;
    o.imaging.sky_brightness = 0.9;
  } else if (name == "tenerife") {
    // 001: dark volcanic soil, rocks 10-60 cm high against a height threshold.
    EarthSite(o, "Teide", 28.2720, -16.6420, 2150.0);
    o.rocks.k = 0.10;
    o.rocks.min_diameter_m = 0.2;
    o.rocks.max_diameter_m = 1.2;
    o.rocks.height_ratio_min = 0.4;
    o.rocks.height_ratio_max = 0.55;
    o.rocks.albedo_min = 0.07;
    o.rocks.albedo_max = 0.14;
    o.terrain.soil_albedo = 0.13;
    o.terrain.crater_density_per_km2 = 0;
    o.outcrops.albedo = 0.10;
    o.sun.elevation_deg = 45.0;
  } else if (name == "katwijk") {
    // 001's harder dataset: low-contrast rocks on beach sand, glare and blur.
    EarthSite(o, "Katwijk", 52.2000, 4.3900, 5.0);
    o.rocks.k = 0.05;
    o.rocks.min_diameter_m = 0.1;
    o.rocks.max_diameter_m = 0.8;
    o.rocks.albedo_min = 0.26;
    o.rocks.albedo_max = 0.33;
    o.terrain.soil_albedo = 0.32;
    o.terrain.relief_amplitude_m = 0.3;
    o.terrain.crater_density_per_km2 = 0;
    o.terrain.ripple_amplitude_m = 0.015;
    o.outcrops.area_fraction = 0.0;
    o.sun.elevation_deg = 25.0;
    o.sun.azimuth_deg = 200.0;
    o.sun.ambient = 0.3;
    o.imaging.glare = 0.12;
    o.imaging.blur_sigma_px = 1.3;
    o.imaging.sky_brightness = 1.1;
  } else if (name == "tiny") {
    // For tests and the demo: small images, short path, coarse posts; renders in a few seconds.
    o.rocks.k = 0.15;
    o.rocks.min_diameter_m = 0.1;
    o.rocks.max_diameter_m = 1.5;
    o.terrain.grid_m = 0.04;
    o.locam.width = 160;
    o.locam.height = 120;
    o.navcam.width = 128;
    o.navcam.height = 128;
    o.hazcam.width = 128;
    o.hazcam.height = 128;
    o.path.length_m = 2.0;
    o.orbital.margin_m = 6.0;
    o.imaging.max_range_m = 20.0;
    o.tile_cache = 64;
  } else {
    std::ostringstream names;
    for (const std::string& n : PresetNames()) names << " " << n;
    throw InputError("unknown preset '" + name + "' (known:" + names.str() + ")");
  }
  return o;
}

std::string OptionsToJson(const SimOptions& options) { return nlohmann::json(options).dump(2) + "\n"; }

SimOptions OptionsFromJson(const std::string& json_text, const SimOptions& base) {
  try {
    nlohmann::json j = nlohmann::json(base);
    j.merge_patch(nlohmann::json::parse(json_text));
    return j.get<SimOptions>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("simulator options: ") + e.what());
  }
}

}  // namespace rovernav::sim
