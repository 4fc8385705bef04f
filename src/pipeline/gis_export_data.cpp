#include "pipeline/gis_export_data.h"

#include <cpl_error.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.h"
#include "pipeline/gis_export.h"
#include "pipeline/localize_geo.h"
#include "pipeline/localize_stage.h"

namespace rovernav::pipeline::gis {
namespace {

namespace fs = std::filesystem;

Eigen::Matrix3d Covariance3(const std::vector<double>& row_major) {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  if (row_major.size() == 9) c = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(row_major.data());
  return c;
}

// The rig whose keyframes the layers show: the localization run's, else the first rig with VO
// rows (locam first), else locam, else the rover's first rig.
std::optional<store::RigRecord> KeyframeRig(store::Store& store, const store::TraverseRecord& traverse,
                                            const std::optional<store::LocalizationRunRecord>& run) {
  if (run) return store.GetRig(run->rig_id);
  std::vector<store::RigRecord> rigs = store.ListRigs(traverse.rover_id);
  std::stable_partition(rigs.begin(), rigs.end(), [](const store::RigRecord& r) { return r.rig.name == "locam"; });
  for (const store::RigRecord& rig : rigs)
    if (!LocalizationKeyframes(store, traverse, rig).empty()) return rig;
  if (rigs.empty()) return std::nullopt;
  return rigs.front();
}

std::optional<std::int64_t> LatestLocalizedRun(store::Store& store, store::TraverseId traverse,
                                               std::optional<std::int64_t> tile_id) {
  auto s = tile_id ? store.db().Cached(
                         "SELECT MAX(run_id) FROM localization_runs WHERE traverse_id = ? AND decision = 'localized' "
                         "AND tile_id = ?")
                   : store.db().Cached(
                         "SELECT MAX(run_id) FROM localization_runs WHERE traverse_id = ? AND decision = 'localized'");
  s->Bind(1, traverse.value);
  if (tile_id) s->Bind(2, *tile_id);
  if (!s->Step() || s->IsNull(0)) return std::nullopt;
  return s->Int(0);
}

}  // namespace

TraverseData LoadTraverseData(store::Store& store, const std::string& traverse_name, std::optional<std::int64_t> tile_id) {
  TraverseData data;
  data.traverse = store.ResolveTraverse(traverse_name);
  data.site = store.GetSite(data.traverse.site_id);
  data.frame = SiteFrameOf(data.site);
  if (const auto run_id = LatestLocalizedRun(store, data.traverse.id, tile_id)) {
    data.run = store::FindLocalizationRun(store, data.traverse.id, *run_id);
  }
  data.rig = KeyframeRig(store, data.traverse, data.run);

  std::map<std::int64_t, store::FrameInfo> frames;
  for (const store::FrameInfo& f : store.ListFrames(data.traverse.id)) frames.emplace(f.id.value, f);
  // Keyframes: VO's (LocalizationKeyframes), or every frame of the rig when VO has not run.
  std::vector<KeyframeRow> keyframes;
  if (data.rig) {
    keyframes = LocalizationKeyframes(store, data.traverse, *data.rig);
    if (keyframes.empty()) {
      for (const store::FrameInfo& f : store.ListFrames(data.traverse.id, data.rig->id)) keyframes.push_back({f, {}});
    }
  }
  auto add = [&](const std::string& source, const store::FrameInfo& f, const Rigid3d& T,
                 std::optional<Eigen::Matrix3d> covariance) {
    data.poses.push_back({source, f.id.value, f.sol, f.timestamp_s, T, covariance});
  };
  for (const char* source : kPoseSources) {
    const std::string s = source;
    if (s == "vo") {
      for (const KeyframeRow& k : keyframes) {
        if (k.vo.frame_id.value == 0) continue;  // no VO row (keyframes are all frames)
        // Right perturbation (w, v): the position moves by R v in the site frame.
        const Eigen::Matrix3d R = k.vo.T_site_body.linear();
        add(s, k.frame, k.vo.T_site_body,
            Eigen::Matrix3d(R * k.vo.covariance_site_body.bottomRightCorner<3, 3>() * R.transpose()));
      }
    } else if (s == "localized") {
      if (!data.run) continue;
      for (const store::LocalizedPoseRecord& p : store::ListLocalizedPoses(store, data.run->run_id)) {
        const auto f = frames.find(p.frame_id.value);
        if (f != frames.end()) add(s, f->second, p.T_map_body, p.position_covariance);
      }
    } else {
      for (const KeyframeRow& k : keyframes) {
        const auto& T = s == "prior" ? k.frame.T_site_body_prior : k.frame.T_site_body_truth;
        if (T) add(s, k.frame, *T, std::nullopt);
      }
    }
  }

  // Landmarks: the localized position where the run has one, else as placed by their pose source.
  std::map<std::int64_t, store::LandmarkPositionRecord> localized;
  std::map<std::int64_t, std::int64_t> tie_of;
  if (data.run) {
    for (auto& p : store::ListLandmarkPositions(store, data.run->run_id)) localized.emplace(p.landmark_id, p);
    std::map<std::int64_t, store::OrbitalRoiRecord> rois;
    for (auto& r : store::ListOrbitalRois(store, data.run->tile_id)) rois.emplace(r.roi_id, r);
    for (const store::LocalizationTieRecord& t : store::ListLocalizationTies(store, data.run->run_id)) {
      const auto l = localized.find(t.landmark_id);
      const auto r = rois.find(t.roi_id);
      if (l == localized.end() || r == rois.end()) continue;
      tie_of[t.landmark_id] = t.roi_id;
      TieRow row;
      row.tie = t;
      row.landmark_site = l->second.p_map;
      row.roi_lat_deg = r->second.ground_lat_deg.value_or(r->second.lat_deg);
      row.roi_lon_deg = r->second.ground_lon_deg.value_or(r->second.lon_deg);
      data.ties.push_back(row);
    }
  }
  for (const store::LandmarkRecord& l : store::ListLandmarks(store, data.traverse.id)) {
    LandmarkRow row;
    row.landmark_id = l.landmark_id;
    row.roi_class = l.roi_class;
    row.size_m = l.size_m;
    row.n_obs = l.n_obs;
    if (const auto p = localized.find(l.landmark_id); p != localized.end()) {
      row.p_site = p->second.p_map;
      row.covariance_site = p->second.covariance;
      row.position_source = "localized";
    } else {
      row.p_site = Eigen::Vector3d(l.x_m, l.y_m, l.z_m);
      row.covariance_site = Covariance3(l.covariance);
      row.position_source = l.pose_source;
    }
    if (const auto t = tie_of.find(l.landmark_id); t != tie_of.end()) row.orbital_roi_id = t->second;
    data.landmarks.push_back(row);
  }
  return data;
}

std::vector<const PoseRow*> PosesOf(const TraverseData& data, const std::string& source) {
  std::vector<const PoseRow*> rows;
  for (const PoseRow& p : data.poses)
    if (p.source == source) rows.push_back(&p);
  std::stable_sort(rows.begin(), rows.end(), [](const PoseRow* a, const PoseRow* b) { return a->timestamp_s < b->timestamp_s; });
  return rows;
}

double HorizontalSigma(const Eigen::Matrix3d& covariance) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(covariance.topLeftCorner<2, 2>());
  return std::sqrt(std::max(0.0, eigen.eigenvalues().maxCoeff()));
}

double YawFromEastDeg(const Rigid3d& T_site_body) {
  const Eigen::Vector3d forward = T_site_body.linear() * Eigen::Vector3d::UnitX();
  return std::atan2(forward.y(), forward.x()) * 180.0 / M_PI;
}

void CheckOutputFile(const fs::path& path, const std::string& extension) {
  if (path.empty()) throw InputError("--out: no file name given");
  if (path.extension() != extension) throw InputError(path.string() + ": the file name must end in " + extension);
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  if (!fs::is_directory(dir)) throw InputError(path.string() + ": directory " + dir.string() + " does not exist");
  if (fs::is_directory(path)) throw InputError(path.string() + ": is a directory");
}

StagedFiles::~StagedFiles() {
  if (committed_) return;
  std::error_code ec;
  for (const auto& [temporary, final_path] : files_) fs::remove(temporary, ec);
}

std::string StagedFiles::Stage(const fs::path& final_path) {
  fs::path temporary = final_path;
  // Appended, not "." + stem: GCC 12 at -O3 takes operator+(const char*, string&&) for an
  // overlapping copy (a false -Wrestrict, GCC bug 105651).
  std::string name = ".";
  name += final_path.stem().string();
  name += ".partial-" + std::to_string(::getpid());
  name += final_path.extension().string();
  temporary.replace_filename(name);
  std::error_code ec;
  fs::remove(temporary, ec);
  files_.emplace_back(temporary, final_path);
  return temporary.string();
}

void StagedFiles::Commit() {
  for (const auto& [temporary, final_path] : files_) {
    std::error_code ec;
    fs::rename(temporary, final_path, ec);
    if (ec) throw InputError(final_path.string() + ": cannot move the written file into place: " + ec.message());
  }
  committed_ = true;
}

std::string LastGdalMessage() {
  const char* message = CPLGetLastErrorMsg();
  return (message && *message) ? std::string(": ") + message : std::string();
}

}  // namespace rovernav::pipeline::gis
