#pragma once
// Fixture of the stage tests: the simulator's `tiny` scene (seed 2), rendered once per suite, and
// ingested into a fresh in-memory store for every test.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/test_traverse.h"
#include "pipeline/ingest.h"
#include "sim/sim_options.h"
#include "sim/simulator.h"
#include "store/store.h"

namespace rovernav::testing {

class TinySceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string suite = ::testing::UnitTest::GetInstance()->current_test_suite()->name();
    dir_ = new std::filesystem::path(MakeScratchDir(suite));
    sim::Simulate(sim::Preset("tiny"), *dir_ / "scene", 2, false);
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    store_ = std::make_unique<store::Store>(":memory:");
    pipeline::IngestOptions ingest;
    ingest.show_progress = false;
    pipeline::IngestTraverse(*store_, scene_dir() / "traverse", ingest);
  }

  static std::filesystem::path scene_dir() { return *dir_ / "scene"; }
  static std::filesystem::path truth_dir() { return scene_dir() / "truth"; }
  std::vector<store::FrameInfo> Frames(const std::string& rig) {
    const auto traverse = store_->ResolveTraverse("");
    return store_->ListFrames(traverse.id, store_->FindRig(traverse.rover_id, rig)->id);
  }

  static inline std::filesystem::path* dir_ = nullptr;
  std::unique_ptr<store::Store> store_;
};

}  // namespace rovernav::testing
