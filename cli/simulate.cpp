// rovernav simulate: a seeded Mars-analog scene with ground truth (docs/simulator.md).
#include <cstdio>
#include <filesystem>
#include <optional>

#include "commands.h"
#include "core/error.h"
#include "core/file_util.h"
#include "sim/realism.h"
#include "sim/simulator.h"

namespace rovernav::cli {

Command RegisterSimulateCommand(CLI::App& root, const GlobalOptions& /*global*/) {
  struct Options {
    std::string preset = "rocky";
    std::uint64_t seed = 1;
    std::string out_dir;
    std::string options_file;
    std::string realism_dir;
    bool report_only = false;
    std::optional<double> length_m, frame_spacing_m, speckle, sun_azimuth_deg, sun_elevation_deg, rock_k, glare,
        blur_sigma_px, exposure_ratio_right;
    std::vector<double> misregistration_m;
    bool no_locam = false, no_navcam = false, hazcam = false, no_orbital = false, no_depth = false,
         dump_options = false;
    int threads = 2;
    std::optional<int> frames_per_sol;
  };
  auto o = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand(
      "simulate", "Render a seeded Mars-analog traverse (stereo frames), orbital GeoTIFFs and ground truth");
  app->add_option("--preset", o->preset, "rocky, flat, atacama, tenerife, katwijk or tiny")->capture_default_str();
  app->add_option("--seed", o->seed, "Scene seed (same arguments give identical bytes)")->capture_default_str();
  app->add_option("--out", o->out_dir, "Output directory (traverse/, orbital/, truth/)");
  app->add_option("--options", o->options_file, "JSON file overriding preset fields (see --dump-options)");
  app->add_option("--length-m", o->length_m, "Driven distance, metres");
  app->add_option("--frame-spacing-m", o->frame_spacing_m, "A stereo frame every this many metres");
  app->add_option("--frames-per-sol", o->frames_per_sol, "Frames per sol: sols 1, 2, ... in path order (default: all on sol 1)");
  app->add_option("--misregistration-m", o->misregistration_m, "Orbital map offset DX,DY (east, north), metres")
      ->delimiter(',')
      ->expected(2);
  app->add_option("--speckle", o->speckle, "Orthoimage multiplicative speckle sigma");
  app->add_option("--sun-azimuth-deg", o->sun_azimuth_deg, "Sun azimuth, clockwise from north");
  app->add_option("--sun-elevation-deg", o->sun_elevation_deg, "Sun elevation");
  app->add_option("--rock-k", o->rock_k, "Golombek-Rapp total rock fractional area k");
  app->add_option("--glare", o->glare, "Veiling glare, fraction of full scale");
  app->add_option("--blur-sigma-px", o->blur_sigma_px, "Optics blur (Gaussian sigma, pixels)");
  app->add_option("--exposure-ratio-right", o->exposure_ratio_right, "Right/left exposure ratio");
  app->add_flag("--no-locam", o->no_locam, "Do not render the LocCam rig");
  app->add_flag("--no-navcam", o->no_navcam, "Do not render the NavCam rig");
  app->add_flag("--hazcam", o->hazcam, "Also render the front Hazcam rig (CAHVORE fisheye, off in every preset)");
  app->add_flag("--no-orbital", o->no_orbital, "Do not write the orbital GeoTIFFs");
  app->add_flag("--no-depth", o->no_depth, "Do not write truth depth maps");
  app->add_flag("--dump-options", o->dump_options, "Print the resolved options as JSON and exit");
  app->add_option("--realism-report", o->realism_dir,
                  "After simulating, print image statistics of the left frames next to the real Navcam images "
                  "under this directory (docs/simulator.md, e.g. ../shared/data/mars-rover)");
  app->add_flag("--report-only", o->report_only, "With --realism-report: measure an existing --out DIR, do not simulate");
  app->add_option("--threads", o->threads, "Worker threads (output does not depend on it)")->capture_default_str();
  return {app, [o] {
            sim::SimOptions options = sim::Preset(o->preset);
            if (!o->options_file.empty()) options = sim::OptionsFromJson(ReadFileText(o->options_file), options);
            options.seed = o->seed;
            if (o->length_m) options.path.length_m = *o->length_m;
            if (o->frame_spacing_m) options.path.frame_spacing_m = *o->frame_spacing_m;
            if (o->frames_per_sol) options.path.frames_per_sol = *o->frames_per_sol;
            if (o->misregistration_m.size() == 2)
              options.orbital.misregistration_m = {o->misregistration_m[0], o->misregistration_m[1]};
            if (o->speckle) options.orbital.speckle_sigma = *o->speckle;
            if (o->sun_azimuth_deg) options.sun.azimuth_deg = *o->sun_azimuth_deg;
            if (o->sun_elevation_deg) options.sun.elevation_deg = *o->sun_elevation_deg;
            if (o->rock_k) options.rocks.k = *o->rock_k;
            if (o->glare) options.imaging.glare = *o->glare;
            if (o->blur_sigma_px) options.imaging.blur_sigma_px = *o->blur_sigma_px;
            if (o->exposure_ratio_right) options.imaging.exposure_ratio_right = *o->exposure_ratio_right;
            if (o->no_locam) options.locam.enabled = false;
            if (o->no_navcam) options.navcam.enabled = false;
            if (o->hazcam) options.hazcam.enabled = true;
            if (o->no_orbital) options.orbital.enabled = false;
            if (o->no_depth) options.write_depth = false;
            if (o->dump_options) {
              std::fputs(sim::OptionsToJson(options).c_str(), stdout);
              return 0;
            }
            if (o->out_dir.empty()) throw InputError("simulate: --out DIR is required");
            namespace fs = std::filesystem;
            const fs::path real(o->realism_dir);
            if (o->report_only && o->realism_dir.empty()) throw InputError("simulate: --report-only needs --realism-report DIR");
            // Checked before simulating, so a typo does not cost a whole render.
            std::vector<fs::path> real_edr, real_png;
            if (!o->realism_dir.empty()) {
              real_edr = sim::FindImages(real, ".IMG");
              real_png = sim::FindImages(real / "m2020-navcam-raw", ".png");
              if (real_edr.empty() && real_png.empty()) {
                throw InputError(o->realism_dir + ": no real Navcam images (*.IMG, m2020-navcam-raw/*.png) under it");
              }
            }
            if (o->report_only) {
              if (!fs::is_directory(fs::path(o->out_dir) / "traverse")) {
                throw InputError(o->out_dir + ": no traverse/ folder to measure (simulate into it first)");
              }
            } else {
              const sim::SimulationSummary summary = sim::Simulate(options, o->out_dir, o->threads, true);
              std::printf("simulated %s seed %llu into %s: %s\n", options.preset.c_str(),
                          static_cast<unsigned long long>(options.seed), o->out_dir.c_str(), summary.Brief().c_str());
            }
            if (!o->realism_dir.empty()) {
              const fs::path traverse = fs::path(o->out_dir) / "traverse";
              std::fputs(sim::RealismTable({{"real MSL Navcam (PDS EDR)", real_edr},
                                            {"real M2020 Navcam (PNG)", real_png},
                                            {"sim " + options.preset + " NavCam", sim::FindImages(traverse / options.navcam.name, "_L.png")},
                                            {"sim " + options.preset + " LocCam", sim::FindImages(traverse / options.locam.name, "_L.png")}})
                             .c_str(),
                         stdout);
            }
            return 0;
          }};
}

}  // namespace rovernav::cli
