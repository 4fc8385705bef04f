# Geometry: transforms, camera models, triangulation, Horn, ICP, RANSAC (header-only ransac.h), geodesy, CRSs.
rovernav_module(geometry
  SOURCES transform.cpp camera.cpp stereo_rig.cpp absolute_orientation.cpp icp.cpp geodesy.cpp crs.cpp
  PUBLIC_DEPS rovernav_core Eigen3::Eigen
  PRIVATE_DEPS GeographicLib::GeographicLib GDAL::GDAL flann::flann_cpp)
