rovernav_test(store_test SOURCES store_test.cpp DEPS rovernav_store rovernav_test_common)
# Through the binary: one-line store errors, sql's refusals, concurrent runs, full and read-only disks.
rovernav_test(store_cli_test SOURCES store_cli_test.cpp DEPS rovernav_store rovernav_test_common SCENES tiny tiny_sols
  COSTS StageFailureTest=55 StoreCliTest=45)
# The concurrency test at 20 rounds (5 in the suite's run): `ctest -L long`, outside CI's 10 minutes.
if(TARGET rovernav)
  add_test(NAME store_concurrency_long
           COMMAND store_cli_test --gtest_filter=StoreCliTest.TwoWritersAndFourReadersAtOnceEndAsASerialRun)
  set_tests_properties(store_concurrency_long PROPERTIES ENVIRONMENT "ROVERNAV_CONCURRENT_ROUNDS=20" LABELS long
                       TIMEOUT 3600 WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
# The PostgreSQL back end against a PostGIS server each suite starts (tests/common/postgres_server.h).
rovernav_test(postgres_test SOURCES postgres_test.cpp DEPS rovernav_store rovernav_test_common SCENES tiny tiny_sols
  COSTS PostgresCliTest=60)
