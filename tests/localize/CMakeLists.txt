add_library(rovernav_localize_synthetic STATIC synthetic_traverse.cpp)
target_link_libraries(rovernav_localize_synthetic PUBLIC rovernav_localize)
target_include_directories(rovernav_localize_synthetic PUBLIC ${CMAKE_SOURCE_DIR}/tests)

rovernav_test(localize_test OPTIMIZED
  SOURCES cost_functions_test.cpp localizer_test.cpp
  DEPS rovernav_localize rovernav_localize_synthetic
  COSTS LocalizerTest=33)

# The 1 km evaluation harness (not a test: it prints figures). Run: build/tests/localize/localize_eval
add_executable(localize_eval localize_eval.cpp)
if(ROVERNAV_SANITIZE)
  # No test runs it: scripts/test's build leaves it to `cmake --build ... --target localize_eval`.
  set_target_properties(localize_eval PROPERTIES EXCLUDE_FROM_ALL ON)
endif()
target_link_libraries(localize_eval PRIVATE rovernav_localize_synthetic)
