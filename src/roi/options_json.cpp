#include "roi/options_json.h"

namespace rovernav::roi {

using config::Above;
using config::AtLeast;
using config::Between;

void Visit(config::Visitor& v, BlobDetectorOptions& o) {
  v.Integer("two_sigma_window_px", o.two_sigma_window_px, "px", AtLeast(3), "3.1.1 two-sigma filter window (odd)");
  v.Integer("two_sigma_min_count", o.two_sigma_min_count, "", AtLeast(0), "3.1.1 K: neighbours within mu +- 2 sigma");
  v.Numbers("hessian_sigmas_px", o.hessian_sigmas_px, "px", Above(0), "3.1.2 Gaussian derivative scales", 1);
  v.Number("hessian_n_sigma", o.hessian_n_sigma, "", Above(0), "3.1.2 eigenvalues beyond mean +- n sigma are blobs");
  v.Flag("robust_statistics", o.robust_statistics, "median and MAD (false: the paper's mean and standard deviation)");
  v.Integer("entropy_window_px", o.entropy_window_px, "px", AtLeast(3), "Eq. 1 entropy neighbourhood (odd)");
  v.Integer("entropy_bins", o.entropy_bins, "", Between(2, 256), "Eq. 1 intensity levels");
  v.Number("entropy_n_sigma", o.entropy_n_sigma, "", Above(0), "entropy above mean + n sigma is a candidate");
  v.Flag("use_entropy", o.use_entropy, "OR the entropy candidates into the blob mask");
  v.Flag("fill_holes", o.fill_holes, "3.1.3 binary hole filling");
  v.Flag("separate_dark_blobs", o.separate_dark_blobs, "dark Hessian blobs are components of their own (not in the paper)");
  v.Number("min_blob_side_m", o.min_blob_side_m, "m", AtLeast(0), "3.1.3 blobs under this side squared are dropped");
  v.Integer("min_blob_area_px", o.min_blob_area_px, "px^2", AtLeast(0), "> 0 overrides the metric minimum");
  v.Integer("max_blob_area_px", o.max_blob_area_px, "px^2", AtLeast(0), "> 0: larger components are dropped");
  v.Number("split_blob_side_m", o.split_blob_side_m, "m", AtLeast(0),
           "blobs larger than this side squared are split into their fine Hessian cores (0: no split; not in the paper)");
  v.Number("split_core_max_sigma_px", o.split_core_max_sigma_px, "px", Above(0),
           "the Hessian scales up to this sigma make the split's cores");
}

void Visit(config::Visitor& v, SaliencyOptions& o) {
  v.Integer("grid_cols", o.grid_cols, "", Between(4, 64), "4.1.2 coarse map width (graph nodes per row)");
  v.Number("sigma_fraction", o.sigma_fraction, "", Above(0), "Gaussian of distance: sigma = this x the grid's width");
  v.Integer("iterations", o.iterations, "", AtLeast(1), "power iterations per Markov chain");
  v.Number("n_sigma", o.n_sigma, "", Above(0), "salient: above mean + n sigma");
}

void Visit(config::Visitor& v, RoverDetectorOptions& o) {
  v.Section("blobs", "4.1.1 blob detection on the rover image", [&] { Visit(v, o.blobs); });
  v.Section("saliency", "4.1.2 graph-based saliency", [&] { Visit(v, o.saliency); });
  v.Flag("use_saliency", o.use_saliency, "OR the salient regions into the candidates");
  v.Integer("num_disparities", o.num_disparities, "px", AtLeast(0),
            "4.1.3 SGBM disparities, a multiple of 16 (0: from the rig, down to min_depth_m)");
  v.Check("num_disparities", o.num_disparities % 16 == 0 ? "" : "must be a multiple of 16");
  v.Integer("sgbm_block_px", o.sgbm_block_px, "px", AtLeast(1), "SGBM block (odd)");
  v.Number("ground_margin_px", o.ground_margin_px, "px", AtLeast(0), "above the V-disparity ground line by this");
  v.Integer("ransac_iterations", o.ransac_iterations, "", AtLeast(1), "ground line RANSAC iterations");
  v.Integer("seed", o.seed, "", AtLeast(0), "ground line RANSAC seed");
}

void Visit(config::Visitor& v, FeatureOptions& o) {
  v.Integer("patch_px", o.patch_px, "px", AtLeast(4), "3.2.2 every ROI resized to this square");
  v.Number("context", o.context, "", AtLeast(0), "box grown by this share of its size on each side ...");
  v.Integer("min_context_px", o.min_context_px, "px", AtLeast(0), "... and at least this many pixels");
  v.Numbers("gabor_sigmas_px", o.gabor_sigmas_px, "px", Above(0), "3.2.1 Gabor bank scales", 1);
  v.Integer("gabor_orientations", o.gabor_orientations, "", AtLeast(1), "Gabor orientations theta = k pi / n");
  v.Numbers("gabor_phases_rad", o.gabor_phases_rad, "rad", config::Any(), "Gabor phases", 1);
  v.Number("gabor_wavelength_per_sigma", o.gabor_wavelength_per_sigma, "", Above(0), "lambda = this x sigma");
  v.Integer("ring_px", o.ring_px, "px", AtLeast(1), "blob descriptors: ring of background around the blob");
}

void Visit(config::Visitor& v, TrainOptions& o) {
  config::IntegerList(v, "k_candidates", o.k_candidates, "", AtLeast(1), "3.2.3 k tried by leave-one-out", 1);
  std::vector<std::string> weightings;
  for (bool weighted : o.weightings) weightings.push_back(weighted ? "distance" : "majority");
  v.Strings("weightings", weightings, {"majority", "distance"}, "votes tried: majority (the paper), 1 / distance", 1);
  o.weightings.clear();
  for (const std::string& w : weightings) o.weightings.push_back(w == "distance");
  std::vector<std::string> sets;
  for (unsigned s : o.feature_sets) sets.push_back(FeatureSetName(s));
  v.Strings("feature_sets", sets, {}, "feature sets tried, blocks joined by + (grey, rgb, hsv, entropy, gabor, blob)", 1);
  std::string problem;
  std::vector<unsigned> parsed;
  for (const std::string& name : sets) {
    const unsigned s = ParseFeatureSet(name);
    if (s == 0) problem = "'" + name + "' is not a feature set (blocks grey, rgb, hsv, entropy, gabor, blob joined by +)";
    parsed.push_back(s);
  }
  v.Check("feature_sets", problem);
  if (problem.empty()) o.feature_sets = parsed;
  v.Number("retained_variance", o.retained_variance, "", {0, 1, true, false}, "3.2.2 PCA keeps this share of the variance");
  v.Flag("standardize_blob", o.standardize_blob, "blob descriptors scaled one by one to unit variance");
  v.Integer("max_per_class", o.max_per_class, "", AtLeast(2), "training samples kept per class (seeded subsample)");
  v.Integer("seed", o.seed, "", AtLeast(0), "seed of the subsample");
}

}  // namespace rovernav::roi
