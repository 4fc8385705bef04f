# One file per subcommand (docs/cli.md documents each).
add_executable(rovernav
  main.cpp
  ingest.cpp
  ingest_orbital.cpp
  info.cpp
  sql.cpp
  vo.cpp
  eval_vo.cpp
  map.cpp
  eval_map.cpp
  replay.cpp
  simulate.cpp
  eval_stereo.cpp
  localize.cpp
  eval_localize.cpp
  roi.cpp
  eval_roi.cpp
  eval_rock_masks.cpp
  batch.cpp
)
target_include_directories(rovernav PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rovernav PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json rovernav_core rovernav_store rovernav_eval rovernav_pipeline)
target_link_libraries(rovernav PRIVATE rovernav_sim)
target_link_libraries(rovernav PRIVATE rovernav_fpga_model)
target_link_libraries(rovernav PRIVATE rovernav_stereo)
rovernav_use_pch(rovernav module)
target_sources(rovernav PRIVATE hazard.cpp eval_hazard.cpp export_costmap.cpp export_elevation.cpp)
target_sources(rovernav PRIVATE report.cpp)
target_sources(rovernav PRIVATE export_gpkg.cpp export_mmgis.cpp export_kml.cpp export_model.cpp)
