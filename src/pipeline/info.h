#pragma once
// What a store holds, for `rovernav info`.
#include <string>
#include <vector>

#include "store/store.h"

namespace rovernav::pipeline {

struct RigFrameCount {
  std::string rig;
  int frames = 0;
  bool primary = false;  // the rig stages default to
  std::string profile;   // its sensor profile; empty: none
};

// Frames whose exposures are of one instrument with one kind of camera model (frame_cameras).
struct CameraFrameCount {
  std::string instrument;  // a product's INSTRUMENT_ID, or a manifest rig's name
  std::string model_type;  // pinhole, CAHV, CAHVOR, CAHVORE
  int frames = 0;
};

struct TraverseSummary {
  std::string name;
  std::string site;
  std::string rover;
  int frames = 0;
  int frames_expected = 0;
  std::vector<int> sols;
  std::vector<RigFrameCount> frames_per_rig;
  std::vector<CameraFrameCount> frames_per_camera;
  double first_timestamp_s = 0, last_timestamp_s = 0;
};

struct StoreSummary {
  std::string path;
  int schema_version = 0;
  std::vector<store::SiteRecord> sites;
  std::vector<TraverseSummary> traverses;
  std::vector<store::TileRecord> tiles;
};

StoreSummary SummarizeStore(store::Store& store);
std::string FormatStoreSummary(const StoreSummary& summary);

}  // namespace rovernav::pipeline
