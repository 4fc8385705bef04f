#include "fpga_model/predict.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "fpga_model/components.h"
#include "fpga_model/paper_constants.h"

namespace rovernav::fpga {

namespace {

struct Costing {
  const Target& target;
  const Partition& partition;
  Prediction& out;
  double clock_hz() const { return target.fpga_clock_mhz * 1e6; }
  double ips() const { return target.cpu_mips * 1e6; }
  bool OnFpga(Stage s) const { return target.HasFpga() && partition.UnitOf(s) == Unit::kFpga; }
  // Sets the stage from whichever of the two costs applies and books the busy time.
  void Put(Stage s, double fpga_cycles, double cpu_instr) {
    const bool hw = OnFpga(s);
    const double seconds = hw ? fpga_cycles / clock_hz() : cpu_instr / ips();
    (hw ? out.fpga_busy_s : out.cpu_busy_s) += seconds;
    out.stages.Set(s, seconds);
  }
  void Cross(Stage producer, Stage consumer, double bytes) {
    if (OnFpga(producer) != OnFpga(consumer)) out.link_bytes += bytes;
  }
  void FinishComm(bool overlapped) {
    out.link_s = LinkSeconds(out.link_bytes, target.link_mbps);
    const double exposed = overlapped ? std::max(0.0, out.link_s - out.fpga_busy_s) : out.link_s;
    out.stages.Set(Stage::kComm, target.HasFpga() ? exposed : 0.0);
  }
};

void Localization(const Workload& w, Costing& c) {
  const int64_t image_bytes = int64_t{w.images} * w.image_width * w.image_height * paper::kBytesPerPixel;
  const int64_t corners_per_image = w.corners_before_selection / w.images;
  c.Put(Stage::kDetection, HarrisCycles(w.pixels_convolved), LeonHarrisInstr(w.pixels_convolved));
  if (w.selection == Selection::kAnms) {
    if (c.OnFpga(Stage::kSelection))
      throw InputError("partition '" + c.partition.name + "': ANMS has no hardware unit (section 4.1 runs it on the LEON)");
    c.Put(Stage::kSelection, 0, LeonAnmsInstr(corners_per_image, w.images));
  } else {
    c.Put(Stage::kSelection, ThresholdCycles(w.corners_before_selection), LeonThresholdInstr(w.corners_before_selection));
  }
  c.Put(Stage::kDescription, SiftCycles(w.descriptors, c.partition.sift_lanes), LeonSiftInstr(w.descriptors));
  c.Put(Stage::kMatching, MatchCycles(w.TotalPairs(), c.partition.match_lanes), LeonMatchInstr(w.TotalPairs()));
  c.Put(Stage::kOutlier, 0, LeonRansacInstr(w.ransac_iterations, w.triangulated_points));
  c.Put(Stage::kMotion, 0, LeonMotionInstr(w.triangulated_points));

  // Figure 3 dataflow. Stripe-wise processing (4.2) keeps no image on the FPGA, so each
  // pixel-reading unit in hardware receives the images again.
  if (c.OnFpga(Stage::kDetection)) c.out.link_bytes += image_bytes;
  if (c.OnFpga(Stage::kDescription)) c.out.link_bytes += image_bytes;
  c.Cross(Stage::kDetection, Stage::kSelection, double(w.corners_before_selection) * paper::kBytesPerCorner);
  c.Cross(Stage::kSelection, Stage::kDescription, double(w.corners_after_selection) * paper::kBytesPerSelectedCorner);
  c.Cross(Stage::kDescription, Stage::kMatching, double(w.descriptors) * paper::kBytesPerDescriptor);
  const double queries = double(w.pairs_per_matching_step.size()) * double(w.corners_after_selection) / w.images;
  c.Cross(Stage::kMatching, Stage::kOutlier, queries * paper::kBytesPerMatch);
  c.Cross(Stage::kOutlier, Stage::kMotion, double(w.triangulated_points) * paper::kBytesPerInlier);
  c.FinishComm(c.partition.overlap_localization);
}

void Mapping(const Workload& w, Costing& c) {
  const int64_t level_pixels = w.LevelPixels();
  c.Put(Stage::kSweep, SweepCycles(w.pixel_planes, c.partition.sweep_lanes), LeonSweepInstr(w.pixel_planes, w.window_px));
  c.Put(Stage::kTransform, 0, LeonTransformInstr(int64_t{w.pairs} * level_pixels));
  if (c.OnFpga(Stage::kSweep)) {
    // Both images of every pair up, one 16-bit depth per pixel back, stripe by stripe.
    c.out.link_bytes += double(w.pairs) * level_pixels * (2.0 * paper::kBytesPerPixel + paper::kBytesPerDepth);
  }
  c.FinishComm(c.partition.overlap_mapping);
}

// The hazard detector (001_e93c7ad28761889e.txt) costed with the SPARTAN units: the pre-filter
// is one convolution pass, template matching a window of photo-consistency terms, FAST corners
// get upright-SIFT descriptors and brute-force matching; the dense path's block matching is a
// fronto-parallel sweep (one plane per disparity, the sweep unit's pixel-planes). Boxes are not costed.
void Hazard(const Workload& w, Costing& c) {
  c.Put(Stage::kDetection, double(w.pixels_filtered), LeonConvolutionPassInstr(w.pixels_filtered));
  c.Put(Stage::kDescription, SiftCycles(w.descriptors, c.partition.sift_lanes), LeonSiftInstr(w.descriptors));
  c.Put(Stage::kMatching,
        SweepCycles(w.template_match_area + w.disparity_ops, c.partition.sweep_lanes) +
            MatchCycles(w.pairs_compared, c.partition.match_lanes),
        LeonWindowTermInstr(w.template_match_area) + LeonSweepInstr(w.disparity_ops, w.disparity_window_px) +
            LeonMatchInstr(w.pairs_compared));
  for (Stage s : {Stage::kDetection, Stage::kDescription, Stage::kMatching})
    if (c.OnFpga(s)) c.out.link_bytes += double(w.pixels_filtered) * paper::kBytesPerPixel;
  c.Cross(Stage::kDetection, Stage::kDescription, double(w.fast_corners) * paper::kBytesPerCorner);
  c.Cross(Stage::kDescription, Stage::kMatching, double(w.descriptors) * paper::kBytesPerDescriptor);
  if (c.OnFpga(Stage::kMatching)) {
    c.out.link_bytes += double(w.fast_corners) * paper::kBytesPerMatch;
    // A 16-bit disparity per pixel of the left image back.
    if (w.disparity_ops > 0) c.out.link_bytes += double(w.pixels_filtered) / w.images * paper::kBytesPerDepth;
  }
  c.FinishComm(c.partition.overlap_localization);
}

void Check(const std::string& what, const std::string& problem) {
  if (!problem.empty()) throw InputError(what + ": " + problem);
}

}  // namespace

Prediction Predict(const Workload& workload, const Target& target, const Partition& partition) {
  Check("workload", workload.Validate());
  Check("target " + target.name, target.Validate());
  Check("partition " + partition.name, partition.Validate());
  Prediction out;
  out.mode = workload.mode;
  Costing costing{target, partition, out};
  switch (workload.mode) {
    case Mode::kLocalization: Localization(workload, costing); break;
    case Mode::kMapping: Mapping(workload, costing); break;
    case Mode::kHazard: Hazard(workload, costing); break;
  }
  for (int s = 0; s < kStageCount; ++s) out.step_s += out.stages.seconds[s];
  out.fps = out.step_s > 0 ? 1.0 / out.step_s : 0.0;
  return out;
}

std::vector<ComponentCost> HwComponents(const Partition& p) {
  std::vector<ComponentCost> out;
  if (p.UnitOf(Stage::kDetection) == Unit::kFpga || p.UnitOf(Stage::kSelection) == Unit::kFpga)
    out.push_back({"harris", double(paper::kHarrisLut6), double(paper::kHarrisRamb18)});
  if (p.UnitOf(Stage::kDescription) == Unit::kFpga)
    out.push_back({"sift", paper::kSiftLut6 * p.sift_lanes, double(paper::kSiftRamb18)});
  if (p.UnitOf(Stage::kMatching) == Unit::kFpga)
    out.push_back({"matching", paper::kMatchLut6 * p.match_lanes, double(paper::kMatchRamb18)});
  if (p.UnitOf(Stage::kSweep) == Unit::kFpga) {
    const double f = p.map_update_fraction;
    out.push_back({"sweep", paper::kSweepLut6 * (1 - f) * p.sweep_lanes, paper::kSweepRamb18 * (1 - f)});
    out.push_back({"map_update", paper::kSweepLut6 * f, paper::kSweepRamb18 * f});
  }
  if (!out.empty()) out.push_back({"infra", double(paper::kInfraLut6), double(paper::kInfraRamb18)});
  return out;
}

ResourceReport Resources(const Target& target, const Partition& partition) {
  Check("partition " + partition.name, partition.Validate());
  ResourceReport report;
  if (!target.HasFpga()) return report;
  std::map<std::string, std::string> placement = Partition::PaperPlacement();
  for (const auto& [component, device] : partition.placement) placement[component] = device;
  for (const FpgaDevice& d : target.fpgas)
    report.devices.push_back({d.name, {}, 0, d.lut6, 0, d.ramb18, true});
  for (const ComponentCost& component : HwComponents(partition)) {
    DeviceUsage* usage = &report.devices.front();
    if (report.devices.size() > 1) {
      auto it = std::find_if(report.devices.begin(), report.devices.end(),
                             [&](const DeviceUsage& u) { return u.device == placement[component.name]; });
      if (it == report.devices.end())
        throw InputError("partition " + partition.name + ": component " + component.name + " placed on '" +
                         placement[component.name] + "', which target " + target.name + " does not have");
      usage = &*it;
    }
    usage->components.push_back(component.name);
    usage->lut6_used += component.lut6;
    usage->ramb18_used += component.ramb18;
  }
  for (DeviceUsage& u : report.devices) {
    u.fits = u.lut6_used <= u.lut6_available && u.ramb18_used <= u.ramb18_available;
    report.lut6_used += u.lut6_used;
    report.lut6_available += u.lut6_available;
    report.ramb18_used += u.ramb18_used;
    report.ramb18_available += u.ramb18_available;
    report.fits = report.fits && u.fits;
  }
  return report;
}

nlohmann::json StagesJson(const StageTimes& stages) {
  nlohmann::json j = nlohmann::json::object();
  for (int s = 0; s < kStageCount; ++s)
    if (stages.present[s]) j[std::string(StageName(static_cast<Stage>(s))) + "_s"] = stages.seconds[s];
  return j;
}

nlohmann::json ToJson(const Prediction& p) {
  return {{"mode", ModeName(p.mode)}, {"stages", StagesJson(p.stages)}, {"step_s", p.step_s},
          {"fps", p.fps},             {"fpga_busy_s", p.fpga_busy_s},   {"cpu_busy_s", p.cpu_busy_s},
          {"link_bytes", p.link_bytes}, {"link_s", p.link_s}};
}

nlohmann::json ToJson(const ResourceReport& r) {
  nlohmann::json devices = nlohmann::json::array();
  for (const DeviceUsage& u : r.devices)
    devices.push_back({{"device", u.device},           {"components", u.components},
                       {"lut6_used", u.lut6_used},     {"lut6_available", u.lut6_available},
                       {"ramb18_used", u.ramb18_used}, {"ramb18_available", u.ramb18_available},
                       {"fits", u.fits}});
  return {{"lut6_used", r.lut6_used},     {"lut6_available", r.lut6_available},
          {"ramb18_used", r.ramb18_used}, {"ramb18_available", r.ramb18_available},
          {"fits", r.fits},               {"devices", devices}};
}

}  // namespace rovernav::fpga
