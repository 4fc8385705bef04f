#include "features/options_json.h"

namespace rovernav::features {

using config::AtLeast;
using config::Above;
using config::Between;

void Visit(config::Visitor& v, HarrisOptions& o) {
  v.Choice("arithmetic", o.arithmetic, {{HarrisArithmetic::kFixed, "fixed"}, {HarrisArithmetic::kFloat, "float"}},
           "fixed: the FPGA datapath (000 section 4.2); float: floating point");
  v.Number("k", o.k, "", {0, 0.25, true, true}, "cornerness det - k trace^2");
  v.Number("threshold", o.threshold, "(grey level/px)^4", AtLeast(0), "minimum cornerness");
  v.Integer("nms_radius_px", o.nms_radius_px, "px", Between(1, 8), "a corner is the maximum of its (2r+1)^2 window");
  v.Integer("border_px", o.border_px, "px", AtLeast(5), "no corners this close to the image edge (>= 4 + nms_radius_px)");
  v.Flag("subpixel", o.subpixel, "parabola fit of the cornerness around the maximum");
}

void Visit(config::Visitor& v, CornerSelectionOptions& o) {
  v.Choice("method", o.method,
           {{CornerSelectionMethod::kGridBinning, "grid"},
            {CornerSelectionMethod::kAnms, "anms"},
            {CornerSelectionMethod::kAdaptiveThreshold, "threshold"}},
           "corner collection: grid binning, ANMS, or the strongest above an adaptive threshold");
  v.Integer("max_corners", o.max_corners, "", AtLeast(1), "corners kept per image");
  v.Number("anms_robustness", o.anms_robustness, "", {0, 1, true, false}, "ANMS c_robust");
  v.Integer("grid_cell_px", o.grid_cell_px, "px", AtLeast(4), "grid binning cell side");
}

void Visit(config::Visitor& v, UprightSiftOptions& o) {
  v.Number("cell_size_px", o.cell_size_px, "px", Between(1, 16), "side of one of the 4x4 descriptor cells");
  v.Number("clip", o.clip, "", {0, 1, true, false}, "Lowe's clipping of the unit vector's entries");
  v.Number("presmooth_sigma", o.presmooth_sigma, "px", Between(0, 5), "Gaussian blur before the gradients (0: none)");
}

void Visit(config::Visitor& v, MatcherOptions& o) {
  v.Choice("type", o.type, {{MatcherType::kBruteForce, "brute_force"}, {MatcherType::kFlann, "flann"}},
           "brute force (exact, gated) or FLANN (whole image)");
  v.Number("ratio", o.ratio, "", {0, 1, true, false}, "Lowe's ratio test on sqrt(chi2)");
  v.Integer("flann_trees", o.flann_trees, "", AtLeast(1), "FLANN randomised KD-trees");
  v.Integer("flann_checks", o.flann_checks, "", AtLeast(1), "FLANN leaves visited per query");
  v.Integer("flann_seed", o.flann_seed, "", Between(0, 4294967295.0), "FLANN's tree randomisation");
}

}  // namespace rovernav::features
