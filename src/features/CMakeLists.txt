# Features (000_a9c6031ef00979ae.txt section 3.2, 4.2): Harris (float and FPGA fixed point),
# corner collection (ANMS, adaptive threshold, grid binning), upright SIFT, Chi-squared matchers.
rovernav_module(features
  SOURCES harris.cpp corner_selection.cpp upright_sift.cpp matcher.cpp keypoint_grid.cpp
  PUBLIC_DEPS rovernav_core opencv_core opencv_imgproc
  PRIVATE_DEPS flann::flann_cpp)
target_include_directories(rovernav_features PUBLIC ${OpenCV_INCLUDE_DIRS})
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_features PRIVATE options_json.cpp)
