rovernav_test(core_test SOURCES core_test.cpp robust_stats_test.cpp DEPS rovernav_core)
