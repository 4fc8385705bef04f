#pragma once
// The typed configuration (core/config.h) of 002_cc4ba08b552528cf.txt's ROI detection and k-NN
// classification options.
#include "core/config.h"
#include "roi/blob_detector.h"
#include "roi/knn_classifier.h"
#include "roi/roi_features.h"
#include "roi/rover_detector.h"
#include "roi/saliency.h"

namespace rovernav::roi {

// pixel_scale_m is not a key: the tile gives it (orbital), and rover images use min_blob_area_px.
void Visit(config::Visitor& v, BlobDetectorOptions& o);
void Visit(config::Visitor& v, SaliencyOptions& o);
void Visit(config::Visitor& v, RoverDetectorOptions& o);
void Visit(config::Visitor& v, FeatureOptions& o);
void Visit(config::Visitor& v, TrainOptions& o);

}  // namespace rovernav::roi
