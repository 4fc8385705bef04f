rovernav_test(stereo_test
  SOURCES space_sweep_test.cpp plane_warp_test.cpp points_test.cpp middlebury_test.cpp
  DEPS rovernav_stereo rovernav_core rovernav_test_stereo nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# The EvalStereoCli tests run the rovernav binary and skip when it has not been built.
