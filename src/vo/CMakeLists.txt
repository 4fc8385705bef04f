# Stereo visual odometry (000_a9c6031ef00979ae.txt section 3.2, Figure 2): stereo and temporal
# matching with circular consistency, RANSAC + Horn, reprojection refinement, keyframes.
rovernav_module(vo
  SOURCES motion_estimation.cpp stereo_odometry.cpp kitti_check.cpp
  PUBLIC_DEPS rovernav_features rovernav_io rovernav_geometry rovernav_core Eigen3::Eigen opencv_core
  PRIVATE_DEPS opencv_imgcodecs opencv_imgproc)
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_vo PRIVATE options_json.cpp)
