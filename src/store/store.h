#pragma once
// The Store: typed reads and writes of rovernav's tables over one SQLite database. Opening a
// store read-write applies pending migrations; read-only opens refuse stores of another version.
// Missing rows come back as std::nullopt (Find...) or NotFoundError (Get...).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "store/database.h"
#include "store/records.h"

namespace rovernav::store {

class Store {
 public:
  // ":memory:" for a throwaway store.
  explicit Store(const std::string& path, OpenMode mode = OpenMode::kReadWrite);

  Database& db() { return *db_; }
  int schema_version();

  // sites
  SiteId InsertSite(const SiteRecord& site);
  std::optional<SiteRecord> FindSite(const std::string& name);
  SiteRecord GetSite(SiteId id);
  std::vector<SiteRecord> ListSites();

  // rovers and rigs
  RoverId InsertRover(const std::string& name);
  std::optional<RoverRecord> FindRover(const std::string& name);
  // `profile` names the rig's sensor profile and `profile_json` holds it; both empty: none.
  RigId InsertRig(RoverId rover, const StereoRig& rig, const std::string& profile = "",
                  const std::string& profile_json = "");
  std::optional<RigRecord> FindRig(RoverId rover, const std::string& name);
  RigRecord GetRig(RigId id);
  std::vector<RigRecord> ListRigs(RoverId rover);

  // traverses
  TraverseId InsertTraverse(const TraverseRecord& traverse);
  std::optional<TraverseRecord> FindTraverse(const std::string& name);
  TraverseRecord GetTraverse(TraverseId id);
  std::vector<TraverseRecord> ListTraverses();
  // The traverse named, or the only one when name is empty; InputError otherwise.
  TraverseRecord ResolveTraverse(const std::string& name);
  // The traverse rover's rig of that name; InputError naming the store and traverse otherwise.
  // An empty name is the traverse's primary rig (PrimaryRig): the rig every stage defaults to.
  RigRecord ResolveRig(const TraverseRecord& traverse, const std::string& rig_name);
  // The rig the manifest named primary_rig, else its first rig (schema/0017_rig_profiles.sql).
  RigRecord PrimaryRig(const TraverseRecord& traverse);

  // frames
  FrameId InsertFrame(const FrameRecord& frame);
  std::optional<FrameId> FindFrame(TraverseId traverse, RigId rig, double timestamp_s);
  FrameRecord GetFrame(FrameId id);  // with image bytes
  // Frames of a traverse (optionally one rig), ordered by timestamp, without image bytes.
  std::vector<FrameInfo> ListFrames(TraverseId traverse, std::optional<RigId> rig = std::nullopt);
  int CountFrames(TraverseId traverse);

  // orbital tiles
  TileId InsertTile(const TileRecord& tile);
  std::optional<TileRecord> FindTileBySha256(const std::string& sha256);
  TileRecord GetTile(TileId id);
  std::vector<TileRecord> ListTiles();

 private:
  std::unique_ptr<Database> db_;
};

}  // namespace rovernav::store
