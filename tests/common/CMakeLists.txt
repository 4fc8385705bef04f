# Helpers shared by test suites: small traverses, store fingerprints, running the binary, the
# simulated scenes ctest shares between test processes.
add_library(rovernav_test_common STATIC test_traverse.cpp rock_masks.cpp shared_scene.cpp cahvor_traverse.cpp
            postgres_server.cpp slurm_cluster.cpp)
target_include_directories(rovernav_test_common PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(rovernav_test_common PUBLIC rovernav_io rovernav_store ${OpenCV_LIBS})
target_link_libraries(rovernav_test_common PRIVATE rovernav_core nlohmann_json::nlohmann_json)
rovernav_use_pch(rovernav_test_common module)
get_property(scene_commands GLOBAL PROPERTY ROVERNAV_TEST_SCENE_COMMANDS)
list(JOIN scene_commands "|" scene_commands)
target_compile_definitions(rovernav_test_common PRIVATE ROVERNAV_TEST_SCENES="${ROVERNAV_TEST_SCENES}"
                           ROVERNAV_TEST_SCENE_COMMANDS="${scene_commands}")

# The synthetic stereo renderer of the stereo, VO and hazard tests (synthetic_stereo.h).
if(TARGET rovernav_geometry)
  add_library(rovernav_test_stereo STATIC synthetic_stereo.cpp)
  target_include_directories(rovernav_test_stereo PUBLIC ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(rovernav_test_stereo PUBLIC rovernav_geometry opencv_core opencv_imgproc)
  rovernav_use_pch(rovernav_test_stereo module)
endif()
