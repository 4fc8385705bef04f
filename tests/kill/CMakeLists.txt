# The kill harness (issue 31 item 4; tests/kill/kill_harness_test.cpp): SIGKILL at seeded random
# moments of each long stage, through the binary. kill_harness (2 kills per stage) runs with the
# suite; kill_harness_long (20 per stage, LABELS long) is left out of scripts/test's run for CI's
# time budget and run by scripts/kill-harness.
if(NOT TARGET rovernav)
  return()
endif()
add_executable(kill_harness_test kill_harness_test.cpp)
target_link_libraries(kill_harness_test PRIVATE rovernav_store rovernav_test_common GTest::gtest GTest::gtest_main)
target_include_directories(kill_harness_test PRIVATE ${CMAKE_SOURCE_DIR}/tests)
rovernav_use_pch(kill_harness_test module)
target_compile_definitions(kill_harness_test PRIVATE ROVERNAV_BINARY="$<TARGET_FILE:rovernav>")
add_test(NAME kill_harness COMMAND kill_harness_test)
# COST: the longest test of the suite, started first (tests/CMakeLists.txt, rovernav_test COSTS).
set_tests_properties(kill_harness PROPERTIES ENVIRONMENT "ROVERNAV_KILLS_PER_STAGE=2" FIXTURES_REQUIRED scene_tiny
                     TIMEOUT 900 COST 60)
add_test(NAME kill_harness_long COMMAND kill_harness_test)
set_tests_properties(kill_harness_long PROPERTIES ENVIRONMENT "ROVERNAV_KILLS_PER_STAGE=20" FIXTURES_REQUIRED scene_tiny
                     LABELS long TIMEOUT 7200)
