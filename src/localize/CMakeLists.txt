# Localization on an orbital tile (issue 9; seed 002 section 5): association of rover landmarks
# with orbital ROIs, verification and decision, Ceres refinement with marginal covariances.
rovernav_module(localize
  SOURCES association.cpp refinement.cpp localizer.cpp
  PUBLIC_DEPS rovernav_geometry rovernav_core Eigen3::Eigen Ceres::ceres)
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_localize PRIVATE options_json.cpp)
