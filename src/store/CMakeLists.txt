# The store: the only module that includes sqlite3.h. Migrations from schema/ are embedded.
file(GLOB schema_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/schema/*.sql)
set(embedded_schema ${CMAKE_CURRENT_BINARY_DIR}/embedded_schema.cpp)
add_custom_command(
  OUTPUT ${embedded_schema}
  COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${CMAKE_SOURCE_DIR}/schema -DOUTPUT=${embedded_schema}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
  DEPENDS ${schema_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
  COMMENT "Embedding schema migrations")

rovernav_module(store
  SOURCES database.cpp writer_lock.cpp blob.cpp migrations.cpp store.cpp query.cpp vo_table.cpp map_table.cpp localize_table.cpp ${embedded_schema}
  PUBLIC_DEPS rovernav_geometry
  PRIVATE_DEPS rovernav_core SQLite::SQLite3)
target_sources(rovernav_store PRIVATE hazard_table.cpp)
target_sources(rovernav_store PRIVATE roi_table.cpp)  # schema/0006_roi.sql
target_sources(rovernav_store PRIVATE stage_run_table.cpp)  # schema/0016_stage_runs.sql
