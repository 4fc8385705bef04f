#include "geometry/options_json.h"

namespace rovernav {

using config::Above;
using config::AtLeast;

void Visit(config::Visitor& v, IcpOptions& o) {
  v.Integer("max_iterations", o.max_iterations, "", AtLeast(1), "ICP iterations at most");
  v.Number("max_correspondence_m", o.max_correspondence_m, "m", Above(0), "pairs farther apart are not used");
  v.Number("convergence_m", o.convergence_m, "m", AtLeast(0), "stop when a step moves every point less than this");
  v.Integer("min_correspondences", o.min_correspondences, "", AtLeast(6), "fewer pairs: no result");
  v.Flag("point_to_plane", o.point_to_plane, "point-to-plane with a prior (false: point-to-point, Horn steps, 002's [29])");
  v.Integer("normal_neighbours", o.normal_neighbours, "", AtLeast(3), "target points per normal");
  v.Number("min_planarity", o.min_planarity, "", {0, 1, false, true}, "normals' middle / largest eigenvalue at least");
  v.Number("plane_sigma_m", o.plane_sigma_m, "m", Above(0), "plane distance noise");
  v.Number("prior_sigma_m", o.prior_sigma_m, "m", config::Any(), "prior sigma of the correction, translation (<= 0: no prior)");
  v.Number("prior_sigma_rad", o.prior_sigma_rad, "rad", config::Any(), "the same, rotation");
}

}  // namespace rovernav
