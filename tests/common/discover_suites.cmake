# Writes OUT: one ctest test per GoogleTest suite of BINARY (its --gtest_list_tests), run as
# `BINARY --gtest_filter=Suite.*` in WORKING_DIRECTORY with TIMEOUT and the FIXTURES (comma
# separated) required; COSTS (comma separated Suite=SECONDS) sets those suites' ctest COST. Run
# after each build of a suite (cmake/RovernavModule.cmake's rovernav_test); ctest reads OUT
# through the directory's TEST_INCLUDE_FILES.
#
# A suite is one process, as when the binary is run by hand: its SetUpTestSuite (a simulated
# scene, an ingested store) runs once instead of once per test, and each test no longer pays a
# sanitizer process start of its own (docs/development.md).
execute_process(COMMAND "${BINARY}" --gtest_list_tests
                OUTPUT_VARIABLE listing ERROR_VARIABLE errors RESULT_VARIABLE status TIMEOUT 120)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${BINARY} --gtest_list_tests failed (${status}): ${errors}")
endif()
string(REPLACE "\n" ";" lines "${listing}")
set(content "")
string(REPLACE "," ";" fixtures "${FIXTURES}")
string(REPLACE "," ";" costs "${COSTS}")
foreach(line IN LISTS lines)
  # Suite lines start in column 0 and end in '.', before an optional "  # TypeParam = ..." comment.
  if(line MATCHES "^([^ #][^ ]*)\\.( .*)?$")
    set(suite "${CMAKE_MATCH_1}")
    string(APPEND content "add_test([=[${suite}]=] [=[${BINARY}]=] [=[--gtest_filter=${suite}.*]=])\n")
    string(APPEND content "set_tests_properties([=[${suite}]=] PROPERTIES WORKING_DIRECTORY [=[${WORKING_DIRECTORY}]=] "
                          "TIMEOUT ${TIMEOUT}")
    if(fixtures)
      string(APPEND content " FIXTURES_REQUIRED [=[${fixtures}]=]")
    endif()
    foreach(cost IN LISTS costs)
      if(cost MATCHES "^${suite}=([0-9.]+)$")
        string(APPEND content " COST ${CMAKE_MATCH_1}")
      endif()
    endforeach()
    string(APPEND content ")\n")
  endif()
endforeach()
file(WRITE "${OUT}" "${content}")
