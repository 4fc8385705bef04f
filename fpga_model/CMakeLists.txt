# The LEON3 + FPGA timing emulator (issue 7; 000_a9c6031ef00979ae.txt sections 4-5).
# Code includes "fpga_model/<file>.h"; depends on core and plot only (docs/development.md).
add_library(rovernav_fpga_model STATIC
  workload.cpp
  device.cpp
  partition.cpp
  components.cpp
  predict.cpp
  replay.cpp
  replay_plot.cpp
)
rovernav_include_root(fpga_model ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(rovernav_fpga_model PUBLIC ${ROVERNAV_INCLUDE_ROOT})
set_property(GLOBAL APPEND PROPERTY ROVERNAV_MODULE_TARGETS rovernav_fpga_model)
set_property(TARGET rovernav_fpga_model PROPERTY ROVERNAV_MODULE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rovernav_fpga_model
  PUBLIC rovernav_plot nlohmann_json::nlohmann_json
  PRIVATE rovernav_core)
