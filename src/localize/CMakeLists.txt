# Localization on an orbital tile (issue 9; seed 002 section 5): association of rover landmarks
# with orbital ROIs, verification and decision, Ceres refinement with marginal covariances.
rovernav_module(localize
  SOURCES association.cpp refinement.cpp localizer.cpp
  PUBLIC_DEPS rovernav_geometry Eigen3::Eigen Ceres::ceres
  PRIVATE_DEPS rovernav_core)
