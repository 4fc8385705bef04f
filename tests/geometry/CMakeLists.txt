rovernav_test(geometry_test
  SOURCES transform_test.cpp camera_test.cpp stereo_rig_test.cpp absolute_orientation_test.cpp icp_test.cpp
          ransac_test.cpp geodesy_test.cpp crs_test.cpp geo_transform_test.cpp
  DEPS rovernav_geometry opencv_core opencv_calib3d GDAL::GDAL)
# The mission camera models (CAHV, CAHVOR, CAHVORE), their linearization and the mission site frames.
rovernav_test(cahv_test OPTIMIZED
  SOURCES cahv_test.cpp cahv_rectify_test.cpp site_frames_test.cpp
  DEPS rovernav_geometry opencv_core opencv_imgproc)
