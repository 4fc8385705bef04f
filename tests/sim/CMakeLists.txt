rovernav_test(sim_test
  SOURCES model_test.cpp render_test.cpp scene_test.cpp cahv_rig_test.cpp
  DEPS rovernav_sim rovernav_io GDAL::GDAL nlohmann_json::nlohmann_json)
