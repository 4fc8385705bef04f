-- 0010: localization of a traverse on an orbital tile (`rovernav localize`, issue 9). Reads the
-- tables of 0002 (vo_frames) and 0006 (orbital_rois, landmarks, rover_rois). The map frame is the
-- site's ENU frame (x east, y north, z up, metres) as the orbital tile places things.

-- One row per `rovernav localize` run, localized or not: what went in, with which options, what
-- Ceres did, the decision and the evidence for it.
CREATE TABLE localization_runs (
  run_id       INTEGER PRIMARY KEY,
  traverse_id  INTEGER NOT NULL REFERENCES traverses(traverse_id),
  rig_id       INTEGER NOT NULL REFERENCES camera_rigs(rig_id),
  tile_id      INTEGER NOT NULL REFERENCES orbital_tiles(tile_id),
  decision     TEXT NOT NULL CHECK (decision IN ('localized', 'not_localized')),
  reason       TEXT NOT NULL,
  options      TEXT NOT NULL,       -- JSON: the LocalizeOptions used
  inputs       TEXT NOT NULL,       -- JSON: counts, landmark pose sources, mapping/hazard outputs present and used
  evidence     TEXT NOT NULL,       -- JSON: per window ties, runner-up, chance, verified/confirmed; anchor; tie RMS
  ceres_summary TEXT NOT NULL,      -- Ceres BriefReport of the last solve ('' when none ran)
  yaw_deg      REAL,                -- T_map_site (NULL when not localized)
  tx_m REAL, ty_m REAL, tz_m REAL,
  alignment_covariance BLOB,        -- array blob float64 [4, 4] over (yaw_rad, tx, ty, tz)
  n_ties       INTEGER NOT NULL,
  association_s REAL NOT NULL,
  solve_s      REAL NOT NULL,       -- Ceres solves and covariance
  created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
);
CREATE INDEX localization_runs_by_traverse ON localization_runs(traverse_id, run_id);

-- Localized keyframe poses (only for runs that localized): T_map_body, the marginal covariance of
-- the position, and the same position as geodetic coordinates and in the tile's CRS.
CREATE TABLE localized_poses (
  run_id    INTEGER NOT NULL REFERENCES localization_runs(run_id),
  frame_id  INTEGER NOT NULL REFERENCES frames(frame_id),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,
  position_covariance BLOB NOT NULL, -- array blob float64 [3, 3], map frame, m^2
  sigma_m   REAL NOT NULL,          -- horizontal 1-sigma semi-major axis
  yaw_deg   REAL NOT NULL,          -- heading from east, counterclockwise
  yaw_sigma_deg REAL NOT NULL,
  lat_deg REAL NOT NULL, lon_deg REAL NOT NULL, height_m REAL NOT NULL,  -- on the site's body
  easting_m REAL NOT NULL, northing_m REAL NOT NULL,                     -- in the tile's CRS
  PRIMARY KEY (run_id, frame_id)
);

-- Localized landmark positions (only for runs that localized).
CREATE TABLE landmark_positions (
  run_id      INTEGER NOT NULL REFERENCES localization_runs(run_id),
  landmark_id INTEGER NOT NULL REFERENCES landmarks(landmark_id),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  covariance  BLOB NOT NULL,        -- array blob float64 [3, 3], map frame, m^2
  sigma_m     REAL NOT NULL,        -- horizontal 1-sigma semi-major axis
  lat_deg REAL NOT NULL, lon_deg REAL NOT NULL, height_m REAL NOT NULL,
  easting_m REAL NOT NULL, northing_m REAL NOT NULL,
  PRIMARY KEY (run_id, landmark_id)
);

-- Landmark-to-ROI ties of the final solve, with their residuals (refined landmark - ROI).
CREATE TABLE localization_ties (
  run_id      INTEGER NOT NULL REFERENCES localization_runs(run_id),
  landmark_id INTEGER NOT NULL REFERENCES landmarks(landmark_id),
  roi_id      INTEGER NOT NULL REFERENCES orbital_rois(roi_id),
  residual_e_m REAL NOT NULL, residual_n_m REAL NOT NULL,
  residual_up_m REAL,               -- NULL when the ROI has no DEM elevation
  PRIMARY KEY (run_id, landmark_id)
);

-- The latest localized run of each traverse.
CREATE VIEW latest_localization AS
  SELECT r.* FROM localization_runs r
  WHERE r.decision = 'localized'
    AND r.run_id = (SELECT MAX(r2.run_id) FROM localization_runs r2
                    WHERE r2.traverse_id = r.traverse_id AND r2.decision = 'localized');

-- Landmarks on the planet, from the latest localized run of their traverse (docs/store.md).
CREATE VIEW landmarks_geo AS
  SELECT p.landmark_id, t.name AS traverse, l.class, p.lat_deg, p.lon_deg, p.height_m,
         l.size_m AS diameter_m, p.sigma_m, l.n_obs, ti.roi_id AS orbital_roi_id,
         p.easting_m, p.northing_m, p.run_id
  FROM landmark_positions p
  JOIN latest_localization r ON r.run_id = p.run_id
  JOIN landmarks l ON l.landmark_id = p.landmark_id
  JOIN traverses t ON t.traverse_id = l.traverse_id
  LEFT JOIN localization_ties ti ON ti.run_id = p.run_id AND ti.landmark_id = p.landmark_id;

-- Keyframe poses on the planet, from the latest localized run of their traverse.
CREATE VIEW poses_geo AS
  SELECT p.frame_id, f.sol, f.timestamp_s, p.lat_deg, p.lon_deg, p.height_m, p.yaw_deg, p.sigma_m,
         p.easting_m, p.northing_m, t.name AS traverse, p.run_id
  FROM localized_poses p
  JOIN latest_localization r ON r.run_id = p.run_id
  JOIN frames f ON f.frame_id = p.frame_id
  JOIN traverses t ON t.traverse_id = f.traverse_id;
