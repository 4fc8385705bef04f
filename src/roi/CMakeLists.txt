# ROI detection and classification (002_cc4ba08b552528cf.txt sections 3-4): orbital blob detection
# (two-sigma filter, multiscale Hessian, local entropy), features, PCA + k-NN with leave-one-out
# selection; rover detection (Hessian, entropy, graph-based saliency, V-disparity) and landmarks.
rovernav_module(roi
  SOURCES blob_detector.cpp roi_features.cpp knn_classifier.cpp saliency.cpp rover_detector.cpp rock_outline.cpp landmarks.cpp
  PUBLIC_DEPS rovernav_geometry rovernav_core ${OpenCV_LIBS}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# Typed configuration (issue 26): the Options structs as JSON keys (core/config.h, which
# options_json.h includes: core is public).
target_sources(rovernav_roi PRIVATE options_json.cpp)
