#include "pipeline/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_util.h"
#include "core/version.h"
#include "fpga_model/replay.h"
#include "pipeline/figures.h"
#include "pipeline/hazard_stage.h"
#include "pipeline/localize_geo.h"
#include "pipeline/report_html.h"
#include "store/localize_table.h"
#include "store/roi_table.h"

namespace rovernav::pipeline {
namespace {

namespace fs = std::filesystem;

fs::path PrepareOutDir(const std::string& out) {
  if (out.empty()) throw InputError("report: --out is empty");
  const fs::path dir = fs::path(out).lexically_normal();
  const fs::path parent = dir.has_parent_path() && dir.filename() != "" ? dir.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) throw InputError(out + ": exists and is not a folder");
  if (!fs::is_directory(parent.empty() ? fs::path(".") : parent, ec)) {
    throw InputError(out + ": the parent folder " + parent.string() + " does not exist");
  }
  fs::create_directory(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(out + ": cannot create the report folder");
  return dir;
}

// The rig whose VO poses the report draws: the localization run's, else the one with most VO rows.
std::optional<store::RigRecord> VoRig(store::Store& store, const store::TraverseRecord& traverse,
                                      const std::optional<store::LocalizationRunRecord>& run) {
  if (run) return store.GetRig(run->rig_id);
  auto s = store.db().Cached(
      "SELECT f.rig_id, count(*) AS n FROM vo_frames v JOIN frames f ON f.frame_id = v.frame_id "
      "WHERE f.traverse_id = ? GROUP BY f.rig_id ORDER BY n DESC, f.rig_id LIMIT 1");
  s->Bind(1, traverse.id.value);
  if (s->Step()) return store.GetRig(store::RigId{s->Int(0)});
  auto rigs = store.ListRigs(traverse.rover_id);
  if (rigs.empty()) return std::nullopt;
  return rigs.front();
}

struct Tracks {
  TrajectoryTracks xy;
  std::vector<store::FrameId> truth_frames;                 // frame of each truth point
  std::map<std::int64_t, Eigen::Vector2d> truth_of_frame, vo_of_frame, prior_of_frame;
  std::vector<std::int64_t> localized_frames;
};

Tracks ReadTracks(store::Store& store, const store::TraverseRecord& traverse, const store::RigRecord& rig,
                  const std::optional<store::LocalizationRunRecord>& run) {
  Tracks t;
  for (const store::FrameInfo& f : store.ListFrames(traverse.id, rig.id)) {
    if (f.T_site_body_truth) {
      t.xy.truth.push_back(f.T_site_body_truth->translation().head<2>());
      t.truth_frames.push_back(f.id);
      t.truth_of_frame[f.id.value] = t.xy.truth.back();
    }
    if (f.T_site_body_prior) {
      t.xy.prior.push_back(f.T_site_body_prior->translation().head<2>());
      t.prior_of_frame[f.id.value] = t.xy.prior.back();
    }
  }
  auto s = store.db().Cached(
      "SELECT v.frame_id, v.x_m, v.y_m FROM vo_frames v JOIN frames f ON f.frame_id = v.frame_id "
      "WHERE f.traverse_id = ? AND f.rig_id = ? ORDER BY f.timestamp_s");
  s->Bind(1, traverse.id.value).Bind(2, rig.id.value);
  while (s->Step()) {
    t.xy.vo.emplace_back(s->Double(1), s->Double(2));
    t.vo_of_frame[s->Int(0)] = t.xy.vo.back();
  }
  if (run && run->decision == "localized") {
    for (const store::LocalizedPoseRecord& p : store::ListLocalizedPoses(store, run->run_id)) {
      t.xy.localized.push_back(p.T_map_body.translation().head<2>());
      t.xy.localized_covariance.push_back(p.position_covariance.topLeftCorner<2, 2>());
      t.localized_frames.push_back(p.frame_id.value);
    }
  }
  return t;
}

std::optional<store::TileRecord> UnderlayTile(store::Store& store, const std::optional<store::LocalizationRunRecord>& run) {
  if (run) return store.GetTile(run->tile_id);
  for (const store::TileRecord& tile : store.ListTiles())
    if (tile.kind == "image") return tile;
  return std::nullopt;
}

class ReportWriter {
 public:
  ReportWriter(store::Store& store, const ReportOptions& options)
      : store_(store), options_(options), traverse_(store.ResolveTraverse(options.traverse)),
        run_(store::FindLocalizationRun(store, traverse_.id)), dir_(PrepareOutDir(options.out_dir)) {}

  Report Write() {
    report_.traverse = traverse_.name;
    if (run_) {
      report_.decision = run_->decision;
      report_.reason = run_->reason;
    }
    html_.Header("rovernav report: " + traverse_.name, Summary());
    LocalizationStatus();
    const std::optional<store::RigRecord> rig = VoRig(store_, traverse_, run_);
    Tracks tracks;
    if (rig) tracks = ReadTracks(store_, traverse_, *rig, run_);
    TrajectorySection(tracks, rig);
    ErrorSection(tracks);
    TieSection();
    HazardSection();
    ReplaySection();
    LandmarkTable();
    RunTables();
    html_.Footer(std::string("rovernav ") + kVersion + ", store " + store_.db().path());
    report_.index_path = fs::absolute(dir_ / "index.html").lexically_normal().string();
    WriteFileAtomic(report_.index_path, html_.str());
    return report_;
  }

 private:
  std::vector<std::pair<std::string, std::string>> Summary() {
    const store::SiteRecord site = store_.GetSite(traverse_.site_id);
    std::vector<std::pair<std::string, std::string>> rows = {
        {"traverse", traverse_.name},
        {"site", site.name + " on " + site.body + ", origin lat " + Fixed(site.origin_lat_deg, 6) + " deg, lon " +
                     Fixed(site.origin_lon_deg, 6) + " deg"},
        {"frames", std::to_string(store_.CountFrames(traverse_.id)) + " stored (" + std::to_string(traverse_.frames_expected) +
                       " in the manifest)"}};
    for (const store::RigRecord& rig : store_.ListRigs(traverse_.rover_id)) {
      rows.push_back({"rig " + rig.rig.name, std::to_string(store_.ListFrames(traverse_.id, rig.id).size()) + " frames"});
    }
    int tiles = 0;
    for (const store::TileRecord& t : store_.ListTiles()) tiles += t.kind == "image";
    rows.push_back({"orbital image tiles", std::to_string(tiles)});
    return rows;
  }

  void LocalizationStatus() {
    if (!run_) {
      html_.Callout("none", "No localization run is stored for this traverse: the trajectory shows VO, the prior and "
                            "the truth only (rovernav localize --tile ID makes one).");
    } else if (run_->decision == "localized") {
      html_.Callout("ok", "Localized on tile " + std::to_string(run_->tile_id.value) + " (run " + std::to_string(run_->run_id) +
                              ", " + std::to_string(run_->n_ties) + " ties): " + run_->reason);
    } else {
      html_.Callout("warn", "Not localized (run " + std::to_string(run_->run_id) + "). The run's reason: " + run_->reason);
    }
  }

  void AddFigure(const std::string& title, const std::string& file, const plot::Figure& figure, const std::string& caption) {
    figure.Save((dir_ / file).string());
    // The alt text names what the legends list, e.g. "Trajectory over the orbital tile: truth,
    // visual odometry, localized, 3-sigma ellipses".
    std::string alt = title;
    const char* separator = ": ";
    for (int i = 0; i < figure.axes_count(); ++i)
      for (const std::string& label : figure.axes(i).LegendLabels()) {
        alt += separator + label;
        separator = ", ";
      }
    html_.Figure(title, file, figure.width_px(), figure.height_px(), caption, alt);
    report_.sections.push_back({title, file, ""});
  }
  void AddAbsent(const std::string& title, const std::string& sentence) {
    html_.Absent(title, sentence);
    report_.sections.push_back({title, "", sentence});
  }

  void TrajectorySection(const Tracks& t, const std::optional<store::RigRecord>& rig) {
    const std::string title = "Trajectory over the orbital tile";
    if (t.xy.truth.empty() && t.xy.vo.empty() && t.xy.prior.empty() && t.xy.localized.empty()) {
      AddAbsent(title, "The store holds no pose of this traverse (no VO, prior, truth or localization).");
      return;
    }
    TrajectoryFigureOptions o;
    o.title = "Trajectory of " + traverse_.name + (rig ? " (rig " + rig->rig.name + ")" : "");
    if (run_ && run_->decision != "localized") o.note = "not localized: " + run_->reason;
    const Eigen::Vector4d bounds = TrackBounds(t.xy, 1.0);
    std::string caption;
    if (const auto tile = UnderlayTile(store_, run_)) {
      std::string why;
      try {
        const GeoContext geo(store_.GetSite(traverse_.site_id), *tile);
        o.underlay = TileUnderlay(geo, *tile, bounds, 1000, &why);
      } catch (const Error& e) {
        why = std::string("cannot place the tile: ") + e.what();
      }
      caption = o.underlay ? "Orthoimage: tile " + std::to_string(tile->id.value) + " (" + fs::path(tile->path).filename().string() +
                                 ", " + Fixed(tile->pixel_scale_m, 2) + " m/px)."
                           : "Tile " + std::to_string(tile->id.value) + ": " + why + ".";
    } else {
      caption = "The store holds no orbital image tile, so the tracks are drawn on white.";
    }
    if (t.xy.truth.empty()) caption += " The store holds no truth for this traverse.";
    AddFigure(title, "trajectory.svg", TrajectoryFigure(t.xy, o), caption);
  }

  void ErrorSection(const Tracks& t) {
    const std::string title = "Position error against distance";
    if (t.xy.truth.size() < 2) {
      AddAbsent(title, "The store holds no truth poses for this traverse, so errors cannot be measured.");
      return;
    }
    std::map<std::int64_t, double> distance;
    double d = 0;
    for (std::size_t i = 0; i < t.truth_frames.size(); ++i) {
      if (i > 0) d += (t.xy.truth[i] - t.xy.truth[i - 1]).norm();
      distance[t.truth_frames[i].value] = d;
    }
    auto series = [&](const std::string& label, plot::Colour colour, const std::map<std::int64_t, Eigen::Vector2d>& of_frame) {
      ErrorSeries s{label, colour, {}, {}};
      for (const auto& [frame, p] : of_frame) {
        const auto it = distance.find(frame);
        if (it == distance.end()) continue;
        s.distance_m.push_back(it->second);
        s.error_m.push_back((p - t.truth_of_frame.at(frame)).norm());
      }
      // in distance order
      std::vector<std::size_t> order(s.distance_m.size());
      for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
      std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return s.distance_m[a] < s.distance_m[b]; });
      ErrorSeries sorted{label, colour, {}, {}};
      for (std::size_t i : order) {
        sorted.distance_m.push_back(s.distance_m[i]);
        sorted.error_m.push_back(s.error_m[i]);
      }
      return sorted;
    };
    std::map<std::int64_t, Eigen::Vector2d> localized;
    for (std::size_t i = 0; i < t.localized_frames.size(); ++i) localized[t.localized_frames[i]] = t.xy.localized[i];
    const std::vector<ErrorSeries> all = {series("visual odometry", plot::kSkyBlue, t.vo_of_frame),
                                          series("prior (wheel odometry)", plot::kOrange, t.prior_of_frame),
                                          series("localized", plot::kVermillion, localized)};
    AddFigure(title, "position_error.svg", PositionErrorFigure(all, "Horizontal position error against distance travelled"),
              "Distance travelled along the true path (" + Fixed(d, 2) + " m in all); error = horizontal distance to the truth of the same frame.");
  }

  void TieSection() {
    const std::string title = "Tie residuals";
    if (!run_) {
      AddAbsent(title, "No localization run is stored, so there are no landmark-to-orbital-ROI ties.");
      return;
    }
    const auto ties = store::ListLocalizationTies(store_, run_->run_id);
    if (ties.empty()) {
      AddAbsent(title, "Localization run " + std::to_string(run_->run_id) + " kept no ties (" + run_->decision + ": " +
                           run_->reason + ").");
      return;
    }
    std::vector<Eigen::Vector2d> r;
    for (const auto& tie : ties) r.emplace_back(tie.residual_e_m, tie.residual_n_m);
    AddFigure(title, "tie_residuals.svg",
              TieResidualFigure(r, "Tie residuals of run " + std::to_string(run_->run_id) + " (" + std::to_string(ties.size()) + " ties)"),
              "Refined landmark minus its orbital ROI, east and north, after the final solve.");
  }

  void HazardSection() {
    const std::string title = "Hazard map";
    auto s = store_.db().Cached(
        "SELECT f.rig_id, count(*) FROM hazard_frames h JOIN frames f ON f.frame_id = h.frame_id WHERE f.traverse_id = ? "
        "GROUP BY f.rig_id ORDER BY count(*) DESC LIMIT 1");
    s->Bind(1, traverse_.id.value);
    if (!s->Step()) {
      AddAbsent(title, "The store holds no hazard run for this traverse (rovernav hazard makes one).");
      return;
    }
    const store::RigRecord rig = store_.GetRig(store::RigId{s->Int(0)});
    const StoredHazardRun run = ListHazardRun(store_, traverse_, rig);
    const hazard::OccupancyGrid grid = LoadFinalGrid(store_, traverse_, rig);
    std::vector<Eigen::Vector2d> path;
    for (const Rigid3d& T : run.T_site_body) path.push_back(T.translation().head<2>());
    AddFigure(title, "hazard_map.svg",
              HazardMapFigure(grid, path, "Occupancy grid after " + std::to_string(run.frames.size()) + " " + rig.rig.name + " frames"),
              "Depths from " + DescribeDepthSource(run.depth_source) + ".");
  }

  void ReplaySection() {
    const std::string title = "Onboard timing of the replayed steps";
    auto s = store_.db().Cached(
        "SELECT replay_id, sol, target FROM replay_runs r WHERE traverse_id = ? AND replay_id = "
        "(SELECT max(replay_id) FROM replay_runs r2 WHERE r2.traverse_id = r.traverse_id AND r2.sol = r.sol) ORDER BY sol");
    s->Bind(1, traverse_.id.value);
    std::vector<std::tuple<std::int64_t, int, std::string>> runs;
    while (s->Step()) runs.emplace_back(s->Int(0), static_cast<int>(s->Int(1)), s->Text(2));
    if (runs.empty()) {
      AddAbsent(title, "The store holds no replay of this traverse (rovernav replay --sol N makes one).");
      return;
    }
    for (const auto& [id, sol, target] : runs) {
      std::vector<fpga::ReplayPlotStep> steps;
      // The replay's order (pipeline/replay_stage: frames by time, then vo, map, hazard).
      auto q = store_.db().Cached(
          "SELECT s.step_s, s.budget_s, s.mode FROM replay_steps s JOIN frames f ON f.frame_id = s.frame_id "
          "WHERE s.replay_id = ? ORDER BY f.timestamp_s, f.rig_id, "
          "CASE s.mode WHEN 'localization' THEN 0 WHEN 'mapping' THEN 1 ELSE 2 END");
      q->Bind(1, id);
      while (q->Step()) steps.push_back({q->Double(0), q->Double(1), q->Text(2)});
      AddFigure(title + ", sol " + std::to_string(sol), "replay_sol" + std::to_string(sol) + ".svg",
                fpga::ReplayFigure(steps, "Sol " + std::to_string(sol) + " on " + target + ": predicted time of each step against its budget"),
                "Replay " + std::to_string(id) + " through the LEON3 + FPGA timing model (docs/fpga_model.md); log axis.");
    }
  }

  void LandmarkTable() {
    const auto landmarks = store::ListLandmarks(store_, traverse_.id);
    std::map<std::int64_t, store::LocalizationTieRecord> ties;
    if (run_) {
      for (const auto& t : store::ListLocalizationTies(store_, run_->run_id)) ties[t.landmark_id] = t;
    }
    const std::string title = "Landmarks";
    if (landmarks.empty()) {
      html_.Absent(title, "The store holds no rover landmarks of this traverse (rovernav roi --traverse NAME makes them).");
      return;
    }
    HtmlTable table;
    table.caption = "First " + std::to_string(std::min<std::size_t>(landmarks.size(), options_.max_landmarks)) + " of " +
                    std::to_string(landmarks.size()) + " landmarks, by id (site frame, metres).";
    table.header = {"id", "class", "x (m)", "y (m)", "z (m)", "diameter (m)", "1-sigma (m)", "observations", "placed by", "tied ROI", "residual (m)"};
    for (std::size_t i = 0; i < landmarks.size() && static_cast<int>(i) < options_.max_landmarks; ++i) {
      const auto& l = landmarks[i];
      const double sigma = l.covariance.size() == 9 ? std::sqrt(std::max(0.0, l.covariance[0] + l.covariance[4])) : NAN;
      const auto tie = ties.find(l.landmark_id);
      table.rows.push_back({std::to_string(l.landmark_id), l.roi_class, Fixed(l.x_m, 2), Fixed(l.y_m, 2), Fixed(l.z_m, 2),
                            Fixed(l.size_m, 2), Fixed(sigma, 3), std::to_string(l.n_obs), l.pose_source,
                            tie == ties.end() ? "-" : std::to_string(tie->second.roi_id),
                            tie == ties.end() ? "-" : Fixed(std::hypot(tie->second.residual_e_m, tie->second.residual_n_m), 3)});
    }
    html_.Table(title, table);
  }

  void RunTables() {
    html_.Heading("Runs and their configurations");
    RunTablesOf(store_, traverse_, html_);
  }

  store::Store& store_;
  ReportOptions options_;
  store::TraverseRecord traverse_;
  std::optional<store::LocalizationRunRecord> run_;
  fs::path dir_;  // after the traverse: an unknown traverse creates no folder
  Html html_;
  Report report_;
};

}  // namespace

Report WriteReport(store::Store& store, const ReportOptions& options) { return ReportWriter(store, options).Write(); }

}  // namespace rovernav::pipeline
