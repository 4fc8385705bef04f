# Geometry: transforms, camera models (pinhole, CAHV/CAHVOR/CAHVORE and their linearization),
# mission site frames, triangulation, Horn, ICP, RANSAC (header-only ransac.h), geodesy, CRSs.
# opencv_core is public for the rectification's cv::remap maps (cahv_rectify.h).
rovernav_module(geometry
  SOURCES transform.cpp camera.cpp cahv.cpp cahv_rectify.cpp site_frames.cpp stereo_rig.cpp
          absolute_orientation.cpp icp.cpp geodesy.cpp crs.cpp geo_transform.cpp rectified_stereo.cpp
  PUBLIC_DEPS Eigen3::Eigen opencv_core
  PRIVATE_DEPS rovernav_core GeographicLib::GeographicLib GDAL::GDAL flann::flann_cpp)
