-- 0006: regions of interest (seed 002) and the rover landmarks built from them.
-- This file is the contract between `rovernav roi` (writes) and `rovernav localize` (reads):
-- columns may be added by later migrations, never renamed.

-- A trained ROI classifier (seed 002 section 3.2 / 4.2): PCA basis, training vectors and the chosen
-- k and feature set, with where the training labels came from.
CREATE TABLE roi_models (
  model_id    INTEGER PRIMARY KEY,
  side        TEXT NOT NULL CHECK (side IN ('orbital', 'rover')),
  name        TEXT NOT NULL,
  feature_set TEXT NOT NULL,        -- e.g. 'grey+gabor+entropy'
  k           INTEGER NOT NULL CHECK (k >= 1),
  loo_accuracy REAL NOT NULL,       -- leave-one-out accuracy of the chosen k and features
  provenance  TEXT NOT NULL,        -- JSON: training source (simulator dir, seed, preset), counts per class
  model       BLOB NOT NULL,        -- serialized model (format owned by src/roi)
  created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now')),
  UNIQUE (side, name)
);

-- ROIs found on an orbital orthoimage tile (seed 002 section 3). Ground-classified detections are kept
-- with class 'ground' so that the share rejected can be measured; consumers filter on class.
CREATE TABLE orbital_rois (
  roi_id       INTEGER PRIMARY KEY,
  tile_id      INTEGER NOT NULL REFERENCES orbital_tiles(tile_id),
  model_id     INTEGER REFERENCES roi_models(model_id),
  class        TEXT NOT NULL CHECK (class IN ('rock', 'outcrop', 'ground')),
  class_score  REAL NOT NULL,       -- share of the k neighbours voting for the class
  box_x_px INTEGER NOT NULL, box_y_px INTEGER NOT NULL, box_w_px INTEGER NOT NULL, box_h_px INTEGER NOT NULL,
  polygon_px   BLOB NOT NULL,       -- array blob float64 [N, 2]: pixel (col, row) outline
  area_px      INTEGER NOT NULL,
  centroid_col_px REAL NOT NULL, centroid_row_px REAL NOT NULL,
  centroid_e_m REAL NOT NULL, centroid_n_m REAL NOT NULL,   -- in the tile's CRS
  lat_deg      REAL NOT NULL, lon_deg REAL NOT NULL,         -- on the tile's body
  size_m       REAL NOT NULL,       -- equivalent diameter sqrt(4 area / pi) in metres
  elevation_m  REAL                 -- from the tile's DEM when one is linked, else NULL
);
CREATE INDEX orbital_rois_by_tile ON orbital_rois(tile_id, class);

-- ROIs found on rover frames (seed 002 section 4), one row per detection per frame.
CREATE TABLE rover_rois (
  rover_roi_id INTEGER PRIMARY KEY,
  frame_id     INTEGER NOT NULL REFERENCES frames(frame_id),
  model_id     INTEGER REFERENCES roi_models(model_id),
  class        TEXT NOT NULL CHECK (class IN ('rock', 'outcrop', 'ground')),
  class_score  REAL NOT NULL,
  box_x_px INTEGER NOT NULL, box_y_px INTEGER NOT NULL, box_w_px INTEGER NOT NULL, box_h_px INTEGER NOT NULL,
  area_px      INTEGER NOT NULL,
  x_cam_m REAL, y_cam_m REAL, z_cam_m REAL,   -- stereo centroid in the left camera frame, NULL if no depth
  x_site_m REAL, y_site_m REAL, z_site_m REAL, -- placed with the frame's pose (pose_source of the landmark run)
  size_m       REAL,
  landmark_id  INTEGER REFERENCES landmarks(landmark_id)
);
CREATE INDEX rover_rois_by_frame ON rover_rois(frame_id);

-- Rover landmarks: rover ROIs merged across frames (seed 002 section 4.3), in the site frame
-- (x east, y north, z up, metres) as placed by the poses named in pose_source.
CREATE TABLE landmarks (
  landmark_id  INTEGER PRIMARY KEY,
  traverse_id  INTEGER NOT NULL REFERENCES traverses(traverse_id),
  class        TEXT NOT NULL CHECK (class IN ('rock', 'outcrop')),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  covariance   BLOB NOT NULL,       -- array blob float64 [3, 3], site frame, m^2
  size_m       REAL NOT NULL,       -- equivalent diameter
  n_obs        INTEGER NOT NULL CHECK (n_obs >= 1),
  first_frame_id INTEGER NOT NULL REFERENCES frames(frame_id),
  last_frame_id  INTEGER NOT NULL REFERENCES frames(frame_id),
  pose_source  TEXT NOT NULL        -- vo, prior or truth
);
CREATE INDEX landmarks_by_traverse ON landmarks(traverse_id);
