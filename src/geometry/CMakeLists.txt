# Geometry: transforms, camera models (pinhole, CAHV/CAHVOR/CAHVORE and their linearization),
# mission site frames, triangulation, Horn, ICP, RANSAC (header-only ransac.h), geodesy, CRSs.
# opencv_core is public for the rectification's cv::remap maps (cahv_rectify.h); imgproc warps with them.
rovernav_module(geometry
  SOURCES transform.cpp camera.cpp cahv.cpp cahv_rectify.cpp site_frames.cpp stereo_rig.cpp
          absolute_orientation.cpp icp.cpp geodesy.cpp crs.cpp geo_transform.cpp rectified_stereo.cpp
  PUBLIC_DEPS rovernav_core Eigen3::Eigen opencv_core
  PRIVATE_DEPS GeographicLib::GeographicLib GDAL::GDAL flann::flann_cpp opencv_imgproc)
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_geometry PRIVATE options_json.cpp)
