# Evaluation against truth: the scorers of `rovernav eval` and the readers of the simulator's truth
# folder (rocks, labels, truth poses, depth maps). Scorers take the store's record structs as data;
# pipeline/evaluate reads the store and calls them (docs/architecture.md).
rovernav_module(eval
  SOURCES vo_eval.cpp map_eval.cpp hazard_eval.cpp localize_eval.cpp roi_eval.cpp rock_mask_score.cpp
          sim_truth.cpp truth_depth.cpp
  PUBLIC_DEPS rovernav_geometry rovernav_store rovernav_hazard ${OpenCV_LIBS}
  PRIVATE_DEPS rovernav_core rovernav_io rovernav_roi rovernav_sim nlohmann_json::nlohmann_json)
