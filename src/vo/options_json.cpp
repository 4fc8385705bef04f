#include "vo/options_json.h"

#include "features/options_json.h"

namespace rovernav::vo {

using config::Above;
using config::AtLeast;
using config::Between;

void Visit(config::Visitor& v, MotionOptions& o) {
  v.Number("ransac_threshold_px", o.ransac_threshold_px, "px", Above(0),
           "RANSAC inlier: reprojection error in both current images below this");
  v.Integer("ransac_max_iterations", o.ransac_max_iterations, "", AtLeast(1), "RANSAC samples at most");
  v.Number("ransac_confidence", o.ransac_confidence, "", {0, 1, true, true}, "RANSAC stops at this confidence");
  v.Integer("seed", o.seed, "", AtLeast(0), "seed of the RANSAC sampling");
  v.Integer("refine_iterations", o.refine_iterations, "", AtLeast(0), "Gauss-Newton iterations per refinement pass");
  v.Number("huber_px", o.huber_px, "px", Above(0), "robust weight beyond this residual");
  v.Number("inlier_threshold_px", o.inlier_threshold_px, "px", Above(0),
           "inliers re-selected after refinement with this threshold");
  v.Integer("min_inliers", o.min_inliers, "", AtLeast(3), "fewer inliers: the motion is rejected");
}

void Visit(config::Visitor& v, StereoOdometryOptions& o) {
  v.Section("harris", "Harris corners (000 section 3.2, 4.2)", [&] { features::Visit(v, o.harris); });
  v.Section("selection", "corner collection", [&] { features::Visit(v, o.selection); });
  v.Section("sift", "upright SIFT descriptor", [&] { features::Visit(v, o.sift); });
  v.Section("matcher", "chi-squared descriptor matching", [&] { features::Visit(v, o.matcher); });
  v.Number("epipolar_band_px", o.epipolar_band_px, "px", Above(0),
           "stereo candidates within this distance of the epipolar line");
  v.Number("min_disparity_px", o.min_disparity_px, "px", AtLeast(0), "farther stereo points are dropped");
  v.Number("max_disparity_px", o.max_disparity_px, "px", Above(0), "nearest points the stereo matcher looks for");
  v.Number("max_triangulation_error_px", o.max_triangulation_error_px, "px", Above(0),
           "mean reprojection error of a stereo point at most");
  v.Number("max_depth_m", o.max_depth_m, "m", Above(0), "farther stereo points are dropped");
  v.Number("temporal_radius_px", o.temporal_radius_px, "px", Above(0),
           "temporal search window around the predicted position");
  v.Number("temporal_radius_no_prior_px", o.temporal_radius_no_prior_px, "px", Above(0),
           "... when no motion prior exists (start, after a loss)");
  v.Section("motion", "RANSAC + Horn motion and its refinement", [&] { Visit(v, o.motion); });
  v.Number("keyframe_min_flow_px", o.keyframe_min_flow_px, "px", AtLeast(0),
           "median inlier image motion below this: the keyframe stays");
}

}  // namespace rovernav::vo
