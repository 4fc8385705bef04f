rovernav_test(cli_test SOURCES cli_test.cpp DEPS rovernav_store rovernav_test_common nlohmann_json::nlohmann_json)
rovernav_test(roi_cli_test SOURCES roi_cli_test.cpp DEPS rovernav_test_common nlohmann_json::nlohmann_json)
