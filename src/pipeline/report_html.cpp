#include "pipeline/report_html.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/config_json.h"
#include "pipeline/stage_config.h"

namespace rovernav::pipeline {
namespace {

constexpr const char* kStyle = R"(
body { font-family: "DejaVu Sans", sans-serif; max-width: 1160px; margin: 16px auto; padding: 0 16px; color: #111; font-size: 15px; line-height: 1.4; }
h1 { font-size: 26px; margin: 8px 0 12px; }
h2 { font-size: 20px; margin: 28px 0 8px; border-bottom: 1px solid #ccc; padding-bottom: 4px; }
h3 { font-size: 17px; margin: 18px 0 6px; }
table { border-collapse: collapse; margin: 6px 0 14px; font-size: 14px; max-width: 100%; }
td { overflow-wrap: anywhere; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; color: #444; padding: 2px 0 4px; }
figure { margin: 8px 0 18px; }
figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { color: #333; font-size: 14px; margin-top: 4px; }
.callout { padding: 10px 14px; border-left: 6px solid; margin: 12px 0; font-size: 16px; }
.callout.ok { border-color: #009e73; background: #e9f7f2; }
.callout.warn { border-color: #d55e00; background: #fdf0e6; }
.callout.none { border-color: #999; background: #f4f4f4; }
.absent { color: #444; font-style: italic; }
code { font-size: 13px; }
footer { color: #666; font-size: 13px; margin: 30px 0 10px; }
)";

// Marks the body once every image has loaded with a size: data-images="loaded N/N" or "broken K/N".
constexpr const char* kImageCheck = R"(<script>
window.addEventListener("load", function () {
  var images = document.images, ok = 0;
  for (var i = 0; i < images.length; ++i) if (images[i].complete && images[i].naturalWidth > 0) ++ok;
  document.body.setAttribute("data-images", (ok === images.length ? "loaded " : "broken ") + ok + "/" + images.length);
});
</script>)";

bool LooksNumeric(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == 'e')) return false;
  return std::isdigit(static_cast<unsigned char>(s.back())) != 0;
}

// A JSON object as "key: value" lines, nested keys joined by dots.
void Flatten(const nlohmann::json& j, const std::string& prefix, std::string* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    return;
  }
  std::string value = j.is_string() ? j.get<std::string>() : j.dump();
  if (value.size() > 120) value = value.substr(0, 117) + "...";
  *out += prefix + ": " + value + "\n";
}

std::string ConfigText(const std::string& json_text) {
  try {
    const nlohmann::json j = nlohmann::json::parse(json_text);
    std::string out;
    Flatten(j, "", &out);
    return out.empty() ? json_text : out;
  } catch (const nlohmann::json::exception&) {
    return json_text;
  }
}

// The configuration this build's stage command runs with no --config, as stage_runs stores it.
nlohmann::json DefaultStageConfig(const std::string& stage) {
  if (stage == "vo") return config::ToJson(VoRunOptions{});
  if (stage == "map") return config::ToJson(MapRunOptions{});
  if (stage == "hazard") return config::ToJson(HazardRunOptions{});
  if (stage == "roi_orbital") return {{"orbital", config::ToJson(OrbitalRoiRunOptions{})}};
  if (stage == "roi_rover") return {{"rover", config::ToJson(RoverRoiRunOptions{})}};
  if (stage == "localize") return config::ToJson(LocalizeRunOptions{});
  return nlohmann::json::object();
}

// "key: value" lines of the keys where a run's configuration differs from the defaults.
void ConfigDifferences(const nlohmann::json& run, const nlohmann::json& defaults, const std::string& prefix,
                       std::string* out) {
  if (run.is_object() && defaults.is_object()) {
    for (auto it = run.begin(); it != run.end(); ++it) {
      const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
      ConfigDifferences(it.value(), defaults.contains(it.key()) ? defaults.at(it.key()) : nlohmann::json(), key, out);
    }
    return;
  }
  if (run != defaults) Flatten(run, prefix, out);
}

}  // namespace

std::string HtmlEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

void Html::Header(const std::string& title, const std::vector<std::pair<std::string, std::string>>& summary) {
  out_ << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
       << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" << HtmlEscape(title)
       << "</title>\n<style>" << kStyle << "</style>\n" << kImageCheck << "\n</head>\n<body>\n<h1>" << HtmlEscape(title)
       << "</h1>\n<table>\n";
  for (const auto& [key, value] : summary) out_ << "<tr><th>" << HtmlEscape(key) << "</th><td>" << HtmlEscape(value) << "</td></tr>\n";
  out_ << "</table>\n";
}

void Html::Callout(const std::string& kind, const std::string& text) {
  out_ << "<div class=\"callout " << kind << "\" id=\"localization-status\">" << HtmlEscape(text) << "</div>\n";
}

void Html::Heading(const std::string& title) { out_ << "<h2>" << HtmlEscape(title) << "</h2>\n"; }

void Html::Figure(const std::string& title, const std::string& file, int width_px, int height_px, const std::string& caption,
                  const std::string& alt) {
  out_ << "<h2>" << HtmlEscape(title) << "</h2>\n<figure>\n<img src=\"" << HtmlEscape(file) << "\" width=\"" << width_px
       << "\" height=\"" << height_px << "\" alt=\"" << HtmlEscape(alt) << "\">\n<figcaption>" << HtmlEscape(caption)
       << "</figcaption>\n</figure>\n";
}

void Html::Absent(const std::string& title, const std::string& sentence) {
  out_ << "<h2>" << HtmlEscape(title) << "</h2>\n<p class=\"absent\">" << HtmlEscape(sentence) << "</p>\n";
}

void Html::Table(const std::string& title, const HtmlTable& table) {
  if (!title.empty()) out_ << "<h3>" << HtmlEscape(title) << "</h3>\n";
  if (table.header.empty() && table.rows.empty()) {  // nothing stored: the caption says so
    out_ << "<p class=\"absent\">" << HtmlEscape(table.caption) << "</p>\n";
    return;
  }
  out_ << "<table>\n";
  if (!table.caption.empty()) out_ << "<caption>" << HtmlEscape(table.caption) << "</caption>\n";
  out_ << "<tr>";
  for (const std::string& h : table.header) out_ << "<th>" << HtmlEscape(h) << "</th>";
  out_ << "</tr>\n";
  for (const auto& row : table.rows) {
    out_ << "<tr>";
    for (const std::string& cell : row) {
      if (cell.find('\n') != std::string::npos) {
        out_ << "<td><code>";
        std::string escaped = HtmlEscape(cell);
        for (std::size_t p; (p = escaped.find('\n')) != std::string::npos;) escaped.replace(p, 1, "<br>");
        out_ << escaped << "</code></td>";
      } else {
        out_ << (LooksNumeric(cell) ? "<td class=\"num\">" : "<td>") << HtmlEscape(cell) << "</td>";
      }
    }
    out_ << "</tr>\n";
  }
  out_ << "</table>\n";
}

void Html::Footer(const std::string& text) { out_ << "<footer>" << HtmlEscape(text) << "</footer>\n</body>\n</html>\n"; }

void RunTablesOf(store::Store& store, const store::TraverseRecord& traverse, Html& html) {
  const std::int64_t t = traverse.id.value;
  auto absent = [&](const std::string& title, const std::string& sentence) {
    html.Table(title, {sentence, {}, {}});
  };
  {  // VO per rig
    HtmlTable table{"One rovernav vo run per rig; the store keeps per-frame results, not the options used.",
                    {"rig", "frames", "keyframes", "motion valid", "mean inliers", "mean reprojection RMS (px)"}, {}};
    auto s = store.db().Cached(
        "SELECT c.name, count(*), sum(v.is_keyframe), sum(v.motion_valid), avg(v.inliers), avg(v.rms_reprojection_px) "
        "FROM vo_frames v JOIN frames f ON f.frame_id = v.frame_id JOIN camera_rigs c ON c.rig_id = f.rig_id "
        "WHERE f.traverse_id = ? GROUP BY c.name ORDER BY c.name");
    s->Bind(1, t);
    while (s->Step())
      table.rows.push_back({s->Text(0), std::to_string(s->Int(1)), std::to_string(s->Int(2)), std::to_string(s->Int(3)),
                            Fixed(s->Double(4), 1), Fixed(s->Double(5), 3)});
    if (table.rows.empty()) {
      absent("Visual odometry", "No VO run is stored (rovernav vo).");
    } else {
      html.Table("Visual odometry", table);
    }
  }
  {  // mapping: the per-frame sweep configuration
    HtmlTable table{"rovernav map: frames by sweep configuration.",
                    {"rig", "plane family", "planes", "pyramid level", "window (px)", "pose source", "frames", "mean seconds"}, {}};
    auto s = store.db().Cached(
        "SELECT c.name, m.plane_family, m.num_planes, m.pyramid_level, m.window_px, m.pose_source, count(*), avg(m.seconds) "
        "FROM map_frames m JOIN frames f ON f.frame_id = m.frame_id JOIN camera_rigs c ON c.rig_id = f.rig_id "
        "WHERE f.traverse_id = ? GROUP BY 1, 2, 3, 4, 5, 6 ORDER BY 1");
    s->Bind(1, t);
    while (s->Step())
      table.rows.push_back({s->Text(0), s->Text(1), std::to_string(s->Int(2)), std::to_string(s->Int(3)), std::to_string(s->Int(4)),
                            s->Text(5), std::to_string(s->Int(6)), Fixed(s->Double(7), 2)});
    if (table.rows.empty()) {
      absent("Mapping", "No mapping run is stored (rovernav map).");
    } else {
      html.Table("Mapping", table);
    }
  }
  {  // hazard
    HtmlTable table{"rovernav hazard: frames by grid configuration.",
                    {"rig", "pose source", "depths", "cell (m)", "grid (cells)", "hazard height (m)", "occupancy threshold",
                     "FOV depth (m)", "frames", "candidates"}, {}};
    auto s = store.db().Cached(
        "SELECT c.name, h.pose_source, h.depth_source, h.resolution_m, h.width_cells || ' x ' || h.height_cells, "
        "h.height_threshold_m, h.occupancy_threshold, h.fov_depth_m, count(*), sum(h.candidates) "
        "FROM hazard_frames h JOIN frames f ON f.frame_id = h.frame_id JOIN camera_rigs c ON c.rig_id = f.rig_id "
        "WHERE f.traverse_id = ? GROUP BY 1, 2, 3, 4, 5, 6, 7, 8 ORDER BY 1");
    s->Bind(1, t);
    while (s->Step())
      table.rows.push_back({s->Text(0), s->Text(1), s->Text(2), Fixed(s->Double(3), 2), s->Text(4), Fixed(s->Double(5), 2),
                            Fixed(s->Double(6), 2), Fixed(s->Double(7), 1), std::to_string(s->Int(8)), std::to_string(s->Int(9))});
    if (table.rows.empty()) {
      absent("Hazard detection", "No hazard run is stored (rovernav hazard).");
    } else {
      html.Table("Hazard detection", table);
    }
  }
  {  // provenance (schema 0016): every stage run of this traverse, and the orbital ROI runs of its tiles
    HtmlTable table{"Every recorded run of a stage, oldest first: its configuration's SHA-256 (the first 12 hex digits; "
                    "rovernav info lists the same), the build that ran it, and the keys where its configuration differs "
                    "from this build's defaults (docs/config.md).",
                    {"run", "stage", "rig", "tile", "created", "configuration", "rovernav", "differs from the defaults"}, {}};
    auto s = store.db().Cached(
        "SELECT s.run_id, s.stage, coalesce(c.name, '-'), coalesce(CAST(s.tile_id AS TEXT), '-'), s.created_at, s.config_sha256, "
        "s.rovernav_version || ' (' || s.git_commit || ')', s.config_json, s.restart "
        "FROM stage_runs s LEFT JOIN camera_rigs c ON c.rig_id = s.rig_id "
        "WHERE s.traverse_id = ? OR (s.traverse_id IS NULL AND s.stage = 'roi_orbital') ORDER BY s.run_id");
    s->Bind(1, t);
    while (s->Step()) {
      std::string differences;
      try {
        ConfigDifferences(nlohmann::json::parse(s->Text(7)), DefaultStageConfig(s->Text(1)), "", &differences);
      } catch (const nlohmann::json::exception&) {
        differences = "(the stored configuration is not JSON)";
      }
      if (differences.empty()) differences = "none";
      table.rows.push_back({std::to_string(s->Int(0)), s->Text(1) + (s->Int(8) ? " (restart)" : ""), s->Text(2), s->Text(3),
                            s->Text(4), s->Text(5).substr(0, 12), s->Text(6), differences});
    }
    if (table.rows.empty()) {
      absent("Stage runs", "No stage run is recorded for this traverse (runs are recorded since schema 0016).");
    } else {
      html.Table("Stage runs and their configurations", table);
    }
  }
  {  // ROI models (store-wide)
    HtmlTable table{"Trained ROI classifiers in the store.",
                    {"id", "side", "name", "features", "k", "leave-one-out accuracy", "trained", "provenance"}, {}};
    auto s = store.db().Cached(
        "SELECT model_id, side, name, feature_set, k, loo_accuracy, created_at, provenance FROM roi_models ORDER BY model_id");
    while (s->Step())
      table.rows.push_back({std::to_string(s->Int(0)), s->Text(1), s->Text(2), s->Text(3), std::to_string(s->Int(4)),
                            Fixed(s->Double(5), 3), s->Text(6), ConfigText(s->Text(7))});
    if (table.rows.empty()) {
      absent("ROI models", "No ROI model is stored (rovernav roi --train-from).");
    } else {
      html.Table("ROI models", table);
    }
  }
  {  // localization
    HtmlTable table{"rovernav localize runs, newest last, with the options each used.",
                    {"run", "created", "tile", "decision", "reason", "ties", "association (s)", "solve (s)", "options"}, {}};
    auto s = store.db().Cached(
        "SELECT run_id, created_at, tile_id, decision, reason, n_ties, association_s, solve_s, options "
        "FROM localization_runs WHERE traverse_id = ? ORDER BY run_id");
    s->Bind(1, t);
    while (s->Step())
      table.rows.push_back({std::to_string(s->Int(0)), s->Text(1), std::to_string(s->Int(2)), s->Text(3), s->Text(4),
                            std::to_string(s->Int(5)), Fixed(s->Double(6), 2), Fixed(s->Double(7), 2), ConfigText(s->Text(8))});
    if (table.rows.empty()) {
      absent("Localization", "No localization run is stored (rovernav localize --tile ID).");
    } else {
      html.Table("Localization", table);
    }
  }
  {  // replay
    HtmlTable table{"rovernav replay --sol runs.",
                    {"replay", "created", "sol", "target", "partition", "steps", "max step (s)", "p95 step (s)", "over budget",
                     "dominant stage"}, {}};
    auto s = store.db().Cached(
        "SELECT replay_id, created_at, sol, target, partition_json, steps, max_step_s, p95_step_s, over_budget, dominant_stage "
        "FROM replay_runs WHERE traverse_id = ? ORDER BY replay_id");
    s->Bind(1, t);
    while (s->Step())
      table.rows.push_back({std::to_string(s->Int(0)), s->Text(1), std::to_string(s->Int(2)), s->Text(3), s->Text(4),
                            std::to_string(s->Int(5)), Fixed(s->Double(6), 3), Fixed(s->Double(7), 3), std::to_string(s->Int(8)),
                            s->Text(9)});
    if (table.rows.empty()) {
      absent("Replay", "No replay is stored (rovernav replay --sol N).");
    } else {
      html.Table("Replay", table);
    }
  }
}

}  // namespace rovernav::pipeline
