# Stereo obstacle detector and Bayesian occupancy grid (001_e93c7ad28761889e.txt, sections 2.1-2.3):
# HSV adaptive-threshold segmentation, NCC box matching, FAST + SIFT + ratio test, height and
# confidences, log-odds grid.
rovernav_module(hazard
  SOURCES segmentation.cpp obstacle_detector.cpp box_matching.cpp corner_points.cpp dense_points.cpp
          ground_clusters.cpp candidates.cpp occupancy_grid.cpp
  PUBLIC_DEPS rovernav_geometry rovernav_core ${OpenCV_LIBS})
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_hazard PRIVATE options_json.cpp)
