rovernav_module(core
  SOURCES sha256.cpp progress.cpp file_util.cpp config_json.cpp
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS OpenSSL::Crypto)
# The git commit of the checkout at configure time, recorded with every stage run (issue 26).
execute_process(COMMAND git -C ${CMAKE_SOURCE_DIR} describe --always --dirty --abbrev=12
  OUTPUT_VARIABLE ROVERNAV_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_status)
if(NOT git_status EQUAL 0 OR ROVERNAV_GIT_COMMIT STREQUAL "")
  set(ROVERNAV_GIT_COMMIT unknown)
endif()
configure_file(build_info.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp @ONLY)
target_sources(rovernav_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
