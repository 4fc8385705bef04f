rovernav_test(pipeline_test SOURCES ingest_test.cpp vo_stage_test.cpp map_stage_test.cpp localize_stage_test.cpp provenance_test.cpp
  DEPS rovernav_pipeline rovernav_sim rovernav_test_common GDAL::GDAL nlohmann_json::nlohmann_json rovernav_localize_synthetic
  SCENES tiny)
target_sources(pipeline_test PRIVATE hazard_stage_test.cpp cahv_rig_stage_test.cpp)
rovernav_test(roi_stage_test SOURCES roi_stage_test.cpp
  DEPS rovernav_pipeline rovernav_sim rovernav_test_common GDAL::GDAL nlohmann_json::nlohmann_json
  SCENES tiny)
target_sources(roi_stage_test PRIVATE rock_mask_eval_test.cpp)
rovernav_test(gis_export_test SOURCES gis_export_test.cpp
  DEPS rovernav_pipeline rovernav_sim rovernav_test_common rovernav_geometry GDAL::GDAL nlohmann_json::nlohmann_json
  SCENES tiny)
# Typed configuration of the stage commands (issue 26).
rovernav_test(stage_config_test SOURCES stage_config_test.cpp DEPS rovernav_pipeline rovernav_vo nlohmann_json::nlohmann_json)
