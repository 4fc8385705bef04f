// Evaluation harness of localization on synthetic 1 km traverses (issue 9 targets): prints, per
// preset and seed, the decision, horizontal RMS/max/final error against the truth, the same for VO
// alone (anchored on the true start), the number of ties and the solve time.
//   localize_eval [seeds=20] [path_m=1000] [--wrong-tile] [--lost]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "localize/localizer.h"
#include "localize/synthetic_traverse.h"

using namespace rovernav::localize;

int main(int argc, char** argv) {
  int seeds = argc > 1 ? std::atoi(argv[1]) : 20;
  double path_m = argc > 2 ? std::atof(argv[2]) : 1000;
  bool wrong_tile = false, lost = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--wrong-tile")) wrong_tile = true;
    if (!std::strcmp(argv[i], "--lost")) lost = true;
  }
  struct Preset {
    const char* name;
    double density, mean_extra, outcrop;
  };
  // rocky: dense rocks; atacama: sparse, smaller rocks, more outcrop.
  const Preset presets[] = {{"rocky", 0.02, 0.4, 0.1}, {"atacama", 0.008, 0.3, 0.2}};
  for (const Preset& p : presets) {
    int localized = 0, wrong = 0;
    double worst_rms = 0, worst_max = 0, worst_solve = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      testing::SyntheticOptions o;
      o.path_length_m = path_m;
      o.rock_density_per_m2 = p.density;
      o.mean_extra_size_m = p.mean_extra;
      o.outcrop_fraction = p.outcrop;
      o.wrong_tile = wrong_tile;
      o.seed = static_cast<std::uint64_t>(seed);
      const auto s = testing::MakeSyntheticTraverse(o);
      LocalizeOptions lo;
      lo.lost = lost;
      lo.seed = static_cast<std::uint64_t>(seed);
      const auto t0 = std::chrono::steady_clock::now();
      const LocalizationResult r = Localize(s.input, lo);
      const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto vo = testing::HorizontalErrors(testing::VoOnlyAnchored(s.input, s.truth_T_map_body.front()), s.truth_T_map_body);
      const auto e = testing::HorizontalErrors(r.T_map_body, s.truth_T_map_body);
      if (r.localized) {
        ++localized;
        if (e.max_m > 1.0) ++wrong;
        worst_rms = std::max(worst_rms, e.rms_m);
        worst_max = std::max(worst_max, e.max_m);
      }
      worst_solve = std::max(worst_solve, r.solve_s);
      std::printf("%-8s seed %2d %-13s rms %.3f max %.3f final %.3f | vo_only rms %.2f final %.2f | landmarks %zu rois %zu "
                  "ties %zu | assoc %.2f s solve %.2f s (cov %.2f) total %.2f s | %s\n",
                  p.name, seed, r.decision.c_str(), e.rms_m, e.max_m, e.final_m, vo.rms_m, vo.final_m,
                  s.input.landmarks.size(), s.input.rois.size(), r.ties.size(), r.association_s, r.solve_s,
                  r.covariance_s, total_s, r.reason.c_str());
      std::fflush(stdout);
    }
    std::printf("%-8s SUMMARY localized %d/%d, localized with max error > 1 m: %d, worst rms %.3f, worst max %.3f, "
                "worst solve_s %.2f\n",
                p.name, localized, seeds, wrong, worst_rms, worst_max, worst_solve);
  }
  return 0;
}
