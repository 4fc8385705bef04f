# Figures (issues 25, 30): one Figure/Axes API drawn by Cairo onto PNG and SVG surfaces alike.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
rovernav_module(plot
  SOURCES figure.cpp axes.cpp ticks.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS rovernav_core PkgConfig::CAIRO)
