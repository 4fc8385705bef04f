rovernav_test(cli_test SOURCES cli_test.cpp DEPS rovernav_store rovernav_test_common nlohmann_json::nlohmann_json
  SCENES tiny_no_orbital tiny_seed3 COSTS ConfigCliTest=21)
target_sources(cli_test PRIVATE hazard_cli_test.cpp errors_cli_test.cpp eval_cli_test.cpp config_cli_test.cpp)
target_link_libraries(cli_test PRIVATE rovernav_geometry GDAL::GDAL)
rovernav_test_uses_std_regex(cli_test)
rovernav_test(roi_cli_test SOURCES roi_cli_test.cpp DEPS rovernav_test_common nlohmann_json::nlohmann_json
  SCENES tiny_seed3)
rovernav_test(report_test SOURCES report_test.cpp DEPS rovernav_test_common nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  COSTS ReportCliTest=24)
rovernav_test_uses_std_regex(report_test)
rovernav_test(export_gis_cli_test SOURCES export_gis_cli_test.cpp
  DEPS rovernav_core rovernav_test_common nlohmann_json::nlohmann_json GDAL::GDAL SCENES tiny_no_navcam)
rovernav_test(batch_test SOURCES batch_test.cpp DEPS rovernav_store rovernav_test_common nlohmann_json::nlohmann_json
  SCENES tiny_sols COSTS BatchTest=80)
