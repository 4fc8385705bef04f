add_library(rovernav_localize_synthetic STATIC synthetic_traverse.cpp)
target_link_libraries(rovernav_localize_synthetic PUBLIC rovernav_localize)
target_include_directories(rovernav_localize_synthetic PUBLIC ${CMAKE_SOURCE_DIR}/tests)

rovernav_test(localize_test OPTIMIZED
  SOURCES cost_functions_test.cpp localizer_test.cpp
  DEPS rovernav_localize rovernav_localize_synthetic)

# The 1 km evaluation harness (not a test: it prints figures). Run: build/tests/localize/localize_eval
add_executable(localize_eval localize_eval.cpp)
target_link_libraries(localize_eval PRIVATE rovernav_localize_synthetic)
