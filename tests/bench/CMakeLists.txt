# Google Benchmark programs, off the default build (-DROVERNAV_BENCHMARKS=ON).
# Each tests/bench/<name>_bench.cpp becomes the executable <name>_bench, linked to every module.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source IN LISTS bench_sources)
  get_filename_component(name ${source} NAME_WE)
  # With the tests' synthetic stereo renderer compiled in: bench builds may leave the tests out.
  add_executable(${name} ${source} ${CMAKE_SOURCE_DIR}/tests/common/synthetic_stereo.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  foreach(module IN LISTS ROVERNAV_MODULES)
    if(TARGET rovernav_${module})
      target_link_libraries(${name} PRIVATE rovernav_${module})
    endif()
  endforeach()
  if(TARGET rovernav_fpga_model)
    target_link_libraries(${name} PRIVATE rovernav_fpga_model)
  endif()
  target_compile_definitions(${name} PRIVATE ROVERNAV_SHARED_DATA="${CMAKE_SOURCE_DIR}/../shared/data")
endforeach()
# store_bench starts a throwaway PostgreSQL server as the tests do.
if(TARGET store_bench)
  target_sources(store_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/common/postgres_server.cpp
                                     ${CMAKE_SOURCE_DIR}/tests/common/test_traverse.cpp)
endif()
# batch_bench runs whole commands, one of them on a single-node Slurm cluster of its own.
if(TARGET batch_bench)
  target_sources(batch_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/common/slurm_cluster.cpp
                                     ${CMAKE_SOURCE_DIR}/tests/common/postgres_server.cpp)
  if(TARGET rovernav)
    target_compile_definitions(batch_bench PRIVATE ROVERNAV_BINARY="$<TARGET_FILE:rovernav>")
    add_dependencies(batch_bench rovernav)
  endif()
endif()
