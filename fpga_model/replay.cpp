#include "fpga_model/replay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/robust_stats.h"

namespace rovernav::fpga {

double Budget::For(Mode mode) const {
  switch (mode) {
    case Mode::kLocalization: return localization_s;
    case Mode::kMapping: return mapping_s;
    case Mode::kHazard: return hazard_s;
  }
  return localization_s;
}

std::string Budget::Validate() const {
  if (!(localization_s > 0 && mapping_s > 0 && hazard_s > 0)) return "budgets must be positive";
  return "";
}

std::vector<StepPrediction> ReplaySteps(const std::vector<Workload>& workloads, const Target& target,
                                        const Partition& partition, const Budget& budget) {
  if (std::string problem = budget.Validate(); !problem.empty()) throw InputError(problem);
  std::vector<StepPrediction> out;
  out.reserve(workloads.size());
  for (size_t i = 0; i < workloads.size(); ++i) {
    StepPrediction step;
    step.index = static_cast<int>(i);
    try {
      step.prediction = Predict(workloads[i], target, partition);
    } catch (const InputError& e) {
      throw InputError("step " + std::to_string(i) + ": " + e.what());
    }
    step.budget_s = budget.For(workloads[i].mode);
    step.margin_s = step.budget_s - step.prediction.step_s;
    step.over_budget = step.margin_s < 0;
    out.push_back(std::move(step));
  }
  return out;
}

ReplaySummary Summarize(const std::vector<StepPrediction>& steps) {
  ReplaySummary s;
  s.steps = static_cast<int>(steps.size());
  if (steps.empty()) return s;
  std::vector<double> times;
  times.reserve(steps.size());
  s.min_margin_s = steps.front().margin_s;
  double total = 0;
  for (const StepPrediction& step : steps) {
    times.push_back(step.prediction.step_s);
    total += step.prediction.step_s;
    s.max_step_s = std::max(s.max_step_s, step.prediction.step_s);
    s.min_margin_s = std::min(s.min_margin_s, step.margin_s);
    s.over_budget += step.over_budget ? 1 : 0;
    for (int k = 0; k < kStageCount; ++k) s.stage_total_s[k] += step.prediction.stages.seconds[k];
  }
  s.mean_step_s = total / s.steps;
  s.p95_step_s = QuantileInPlace(times, 0.95, QuantileRank::kCeilOfN);
  const auto dominant = std::max_element(s.stage_total_s.begin(), s.stage_total_s.end());
  s.dominant_stage = static_cast<Stage>(dominant - s.stage_total_s.begin());
  s.dominant_share = total > 0 ? *dominant / total : 0.0;
  return s;
}

std::string ReplaySummary::BriefReport() const {
  char line[256];
  std::snprintf(line, sizeof line, "%d steps, max %.3f s, p95 %.3f s, %d over budget, dominated by %s (%.0f%%)",
                steps, max_step_s, p95_step_s, over_budget, StageName(dominant_stage), 100.0 * dominant_share);
  return line;
}

nlohmann::json ToJson(const ReplaySummary& s) {
  nlohmann::json totals = nlohmann::json::object();
  for (int k = 0; k < kStageCount; ++k)
    if (s.stage_total_s[k] > 0) totals[std::string(StageName(static_cast<Stage>(k))) + "_s"] = s.stage_total_s[k];
  return {{"steps", s.steps},
          {"max_step_s", s.max_step_s},
          {"p95_step_s", s.p95_step_s},
          {"mean_step_s", s.mean_step_s},
          {"over_budget", s.over_budget},
          {"min_margin_s", s.min_margin_s},
          {"dominant_stage", StageName(s.dominant_stage)},
          {"dominant_share", s.dominant_share},
          {"stage_total", totals}};
}

nlohmann::json ToJson(const StepPrediction& step) {
  nlohmann::json j = ToJson(step.prediction);
  j["index"] = step.index;
  j["budget_s"] = step.budget_s;
  j["margin_s"] = step.margin_s;
  j["over_budget"] = step.over_budget;
  return j;
}

SweepSpec SweepSpec::Parse(const std::string& text) {
  SweepSpec spec;
  const size_t eq = text.find('=');
  if (eq == std::string::npos) throw InputError("sweep '" + text + "': expected NAME=FROM:TO:STEP");
  spec.name = text.substr(0, eq);
  if (spec.name == "features") spec.parameter = SweepParameter::kFeatures;
  else if (spec.name == "planes") spec.parameter = SweepParameter::kPlanes;
  else if (spec.name == "clock_mhz" || spec.name == "clock") spec.parameter = SweepParameter::kClockMhz;
  else if (spec.name == "link_mbps" || spec.name == "link") spec.parameter = SweepParameter::kLinkMbps;
  else throw InputError("sweep '" + text + "': parameter must be features, planes, clock_mhz or link_mbps");
  char tail = 0;
  if (std::sscanf(text.c_str() + eq + 1, "%lf:%lf:%lf%c", &spec.from, &spec.to, &spec.step, &tail) != 3)
    throw InputError("sweep '" + text + "': expected NAME=FROM:TO:STEP with three numbers");
  if (!(spec.step > 0) || !(spec.to >= spec.from) || !(spec.from > 0))
    throw InputError("sweep '" + text + "': need 0 < FROM <= TO and STEP > 0");
  if ((spec.to - spec.from) / spec.step > 10000) throw InputError("sweep '" + text + "': more than 10000 points");
  return spec;
}

namespace {

Workload WithFeatures(const Workload& base, double per_image) {
  if (base.mode != Mode::kLocalization) throw InputError("sweep features applies to localization workloads");
  Workload w = base;
  const double base_n = double(base.corners_after_selection) / base.images;
  const double ratio = per_image / base_n;
  const int64_t n = std::llround(per_image);
  w.corners_after_selection = n * base.images;
  w.descriptors = std::llround(double(base.descriptors) * ratio);
  w.corners_before_selection = std::llround(double(base.corners_before_selection) * ratio);
  for (int64_t& pairs : w.pairs_per_matching_step) pairs = std::llround(double(pairs) * ratio * ratio);
  w.triangulated_points = std::llround(double(base.triangulated_points) * ratio);
  return w;
}

}  // namespace

std::vector<SweepPoint> SweepBudget(const Workload& base, const Target& target, const Partition& partition,
                                    const Budget& budget, const SweepSpec& spec) {
  std::vector<SweepPoint> out;
  const int count = static_cast<int>(std::floor((spec.to - spec.from) / spec.step + 1e-9)) + 1;
  for (int i = 0; i < count; ++i) {
    const double value = spec.from + i * spec.step;
    Workload w = base;
    Target t = target;
    switch (spec.parameter) {
      case SweepParameter::kFeatures: w = WithFeatures(base, value); break;
      case SweepParameter::kPlanes: {
        if (base.mode != Mode::kMapping) throw InputError("sweep planes applies to mapping workloads");
        w.pixel_planes = std::llround(double(base.pairs) * double(base.LevelPixels()) * value);
        break;
      }
      case SweepParameter::kClockMhz:
        if (!t.HasFpga()) throw InputError("sweep clock_mhz needs a target with an FPGA");
        t.fpga_clock_mhz = value;
        break;
      case SweepParameter::kLinkMbps: t.link_mbps = value; break;
    }
    SweepPoint point;
    point.value = value;
    point.prediction = Predict(w, t, partition);
    point.budget_s = budget.For(w.mode);
    point.margin_s = point.budget_s - point.prediction.step_s;
    out.push_back(point);
  }
  return out;
}

}  // namespace rovernav::fpga
