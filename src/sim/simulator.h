#pragma once
// `rovernav simulate`: writes a traverse (ingest format, docs/formats.md), the orbital GeoTIFFs
// and the ground truth of one seeded Mars-analog scene (docs/simulator.md lists every file).
#include <filesystem>
#include <string>

#include "geometry/stereo_rig.h"
#include "sim/sim_options.h"

namespace rovernav::sim {

struct SimulationSummary {
  int frames = 0;              // stereo frames per rig
  int images = 0;              // PNG images written (left + right, all rigs)
  double length_m = 0;         // driven distance
  int rocks = 0;               // rocks listed in truth/rocks.csv
  int rocks_visible = 0;       // of which seen by a rover camera
  int outcrops = 0;
  int ortho_width = 0, ortho_height = 0;
  double seconds = 0;          // wall time
  std::string Brief() const;
};

// The stereo rig a RigOptions describes (cameras parallel, pitched down): ideal pinholes, or for
// camera_model "cahvor" / "cahvore" the eyes' models in the body frame (left_model, right_model)
// with their linearized pinhole pair, as ingest reads the manifest (cahv_rectify.h's CahvStereoRig).
StereoRig MakeRig(const RigOptions& rig);

// Throws InputError for invalid options or an unwritable directory. `threads` workers render
// and generate terrain; the output does not depend on it. progress: print to stderr.
SimulationSummary Simulate(const SimOptions& options, const std::filesystem::path& out_dir, int threads = 2,
                           bool progress = false);

}  // namespace rovernav::sim
