rovernav_test(roi_test SOURCES blob_detector_test.cpp knn_classifier_test.cpp rover_detector_test.cpp roi_features_test.cpp rock_outline_test.cpp
          landmarks_test.cpp
  DEPS rovernav_roi rovernav_geometry)
