-- 0009: stereo obstacle detection (001_e93c7ad28761889e.txt section 2) per frame: the candidate
-- obstacles and the Bayesian occupancy grid after the frame's update. Workload counters go to
-- workload_counters with stage 'hazard'.

-- One row per frame `rovernav hazard` processed: the pose that placed its detections (T_site_body,
-- position + unit quaternion w x y z), the grid parameters, and the grid (Eq. 13) after this
-- frame's update, cropped to the bounding box of the frame's field-of-view triangle (the only
-- cells the frame can change): replaying the crops in `sequence` order rebuilds the grid.
-- Grid cell (iy, ix) of the full grid covers x in [origin_x_m + ix*r, origin_x_m + (ix+1)*r),
-- y in [origin_y_m + iy*r, origin_y_m + (iy+1)*r); the stored crop starts at cell (crop_iy, crop_ix)
-- and its rows run south to north (row 0 = crop_iy).
CREATE TABLE hazard_frames (
  frame_id     INTEGER PRIMARY KEY REFERENCES frames(frame_id),
  pose_source  TEXT NOT NULL,   -- vo, prior or truth
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,
  sequence     INTEGER NOT NULL, -- position of the frame in the run's order (the grid accumulates in it)
  resolution_m REAL NOT NULL,
  origin_x_m   REAL NOT NULL,   -- site (x, y) of the full grid's south-west corner
  origin_y_m   REAL NOT NULL,
  width_cells  INTEGER NOT NULL,
  height_cells INTEGER NOT NULL,
  height_threshold_m REAL NOT NULL,   -- hazard height (Eq. 10 vs Eq. 11)
  occupancy_threshold REAL NOT NULL,  -- cells above this probability form the obstacle map
  fov_depth_m  REAL NOT NULL,   -- depth of the field-of-view triangle
  crop_ix INTEGER NOT NULL, crop_iy INTEGER NOT NULL,
  log_odds     BLOB NOT NULL,   -- float32 [crop_rows, crop_cols], Eq. 8 log-odds; NaN = never observed
  cells_in_fov INTEGER NOT NULL,
  candidates   INTEGER NOT NULL,
  seconds      REAL NOT NULL    -- wall time of detection + grid update
);

-- The candidate obstacles of one frame (section 2.2): the left box, its NCC match in the right
-- image, the site-frame centroid, height (Eq. 4) and confidences (c_md, c_std, c_v, c_h of Eq. 5).
CREATE TABLE hazard_candidates (
  frame_id  INTEGER NOT NULL REFERENCES hazard_frames(frame_id),
  candidate INTEGER NOT NULL,   -- 0.. within the frame
  box_u_px INTEGER NOT NULL, box_v_px INTEGER NOT NULL, box_width_px INTEGER NOT NULL, box_height_px INTEGER NOT NULL,
  right_u_px INTEGER NOT NULL, right_v_px INTEGER NOT NULL,
  ncc REAL NOT NULL,
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,  -- site frame
  radius_m REAL NOT NULL,
  height_m REAL NOT NULL,
  median_depth_m REAL NOT NULL,
  depth_std_m REAL NOT NULL,
  c_md REAL NOT NULL, c_std REAL NOT NULL, c_v REAL NOT NULL, c_h REAL NOT NULL,
  n_points INTEGER NOT NULL,
  PRIMARY KEY (frame_id, candidate)
);
