rovernav_test(vo_test
  SOURCES motion_estimation_test.cpp stereo_odometry_test.cpp kitti_check_test.cpp
  DEPS rovernav_vo rovernav_test_stereo opencv_imgproc opencv_calib3d
  COSTS KittiCheckTest=21)
