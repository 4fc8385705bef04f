# The orchestration layer: the only place that reads the store, runs a stage and writes results.
rovernav_module(pipeline
  SOURCES ingest.cpp info.cpp kitti_import.cpp vo_stage.cpp map_stage.cpp replay_stage.cpp sol_range.cpp
          localize_stage.cpp localize_geo.cpp evaluate.cpp
  PUBLIC_DEPS rovernav_core rovernav_geometry rovernav_store rovernav_io rovernav_fpga_model rovernav_eval rovernav_localize
              rovernav_vo
  PRIVATE_DEPS rovernav_stereo rovernav_sim nlohmann_json::nlohmann_json ${OpenCV_LIBS})
# Hazard detection (issue 6): stage, costmap/elevation exports.
target_sources(rovernav_pipeline PRIVATE pose_source.cpp hazard_stage.cpp exports.cpp)
target_link_libraries(rovernav_pipeline PUBLIC rovernav_hazard)
# rovernav roi (002_cc4ba08b552528cf.txt): orbital and rover ROIs, models, landmarks; eval rock-masks.
target_sources(rovernav_pipeline PRIVATE roi_model.cpp roi_stage.cpp roi_rover_stage.cpp
  rock_mask_eval.cpp)
target_link_libraries(rovernav_pipeline PUBLIC rovernav_roi)
# Mission products (issue 27): rovernav ingest --format pds.
target_sources(rovernav_pipeline PRIVATE pds_ingest.cpp)
# Figures of stored results through src/plot, and the HTML report (issue 30).
target_sources(rovernav_pipeline PRIVATE figures.cpp report.cpp report_html.cpp)
target_link_libraries(rovernav_pipeline PUBLIC rovernav_plot)
# rovernav export gpkg | mmgis | kml (issue 30): GDAL/OGR vector exports and MMGIS GeoJSON.
target_sources(rovernav_pipeline PRIVATE gis_export.cpp gis_export_data.cpp gis_export_web.cpp)
target_link_libraries(rovernav_pipeline PRIVATE GDAL::GDAL)
# Typed configuration of the stage commands (issue 26): their keys (stage_config.h includes
# core/config.h, vo_stage.h vo's options), provenance of their runs.
target_sources(rovernav_pipeline PRIVATE stage_config.cpp provenance.cpp)
# rovernav batch (issue 32): a plan's stages as tasks by traverse and sol, on Slurm or local processes.
target_sources(rovernav_pipeline PRIVATE batch.cpp)
# Sensor profiles and shipped ROI models (issue 26 items 2 and 6): datasets/profiles/*.json and
# datasets/models/*.json embedded, so that the binary finds them without a path at run time.
function(rovernav_embed_json dir function header output)
  file(GLOB files CONFIGURE_DEPENDS ${dir}/*.json)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DJSON_DIR=${dir} -DFUNCTION=${function} -DHEADER=${header} -DOUTPUT=${output}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_json.cmake
    DEPENDS ${files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_json.cmake
    COMMENT "Embedding ${dir}/*.json")
endfunction()
rovernav_embed_json(${CMAKE_SOURCE_DIR}/datasets/profiles ShippedProfileTexts pipeline/profiles.h
                    ${CMAKE_CURRENT_BINARY_DIR}/embedded_profiles.cpp)
rovernav_embed_json(${CMAKE_SOURCE_DIR}/datasets/models ShippedModelTexts pipeline/roi_model.h
                    ${CMAKE_CURRENT_BINARY_DIR}/embedded_models.cpp)
target_sources(rovernav_pipeline PRIVATE profiles.cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_profiles.cpp
               ${CMAKE_CURRENT_BINARY_DIR}/embedded_models.cpp)
