rovernav_test(eval_test SOURCES sim_truth_test.cpp recall_bins_test.cpp rock_mask_score_test.cpp scorers_test.cpp
  DEPS rovernav_eval rovernav_geometry rovernav_test_common nlohmann_json::nlohmann_json)
