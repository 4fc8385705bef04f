# The store: the only module that includes sqlite3.h and the libpqxx headers. Migrations of both
# dialects are embedded: schema/*.sql (SQLite) and schema/postgresql/*.sql (PostgreSQL).
find_package(PkgConfig REQUIRED)
pkg_check_modules(PQXX REQUIRED IMPORTED_TARGET libpqxx)
set(embedded_sources "")
foreach(dialect sqlite postgresql)
  if(dialect STREQUAL "sqlite")
    set(dir ${CMAKE_SOURCE_DIR}/schema)
    set(function BuiltinMigrations)
  else()
    set(dir ${CMAKE_SOURCE_DIR}/schema/postgresql)
    set(function BuiltinPostgresMigrations)
  endif()
  file(GLOB schema_files CONFIGURE_DEPENDS ${dir}/*.sql)
  set(embedded_schema ${CMAKE_CURRENT_BINARY_DIR}/embedded_schema_${dialect}.cpp)
  add_custom_command(
    OUTPUT ${embedded_schema}
    COMMAND ${CMAKE_COMMAND} -DSCHEMA_DIR=${dir} -DFUNCTION=${function} -DOUTPUT=${embedded_schema}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
    DEPENDS ${schema_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schema.cmake
    COMMENT "Embedding the ${dialect} schema migrations")
  list(APPEND embedded_sources ${embedded_schema})
endforeach()

rovernav_module(store
  SOURCES database.cpp sqlite_backend.cpp postgres_backend.cpp writer_lock.cpp blob.cpp migrations.cpp store.cpp query.cpp
          vo_table.cpp map_table.cpp localize_table.cpp ${embedded_sources}
  PUBLIC_DEPS rovernav_geometry
  PRIVATE_DEPS rovernav_core SQLite::SQLite3 PkgConfig::PQXX)
target_sources(rovernav_store PRIVATE hazard_table.cpp)
target_sources(rovernav_store PRIVATE roi_table.cpp)  # schema/0006_roi.sql
target_sources(rovernav_store PRIVATE stage_run_table.cpp)  # schema/0016_stage_runs.sql
