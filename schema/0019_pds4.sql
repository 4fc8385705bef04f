-- 0019: PDS4 products (product_kind 'pds4', read from a PDS4 XML label beside its data file) and
-- each exposure's start time as labelled. SQLite cannot widen a CHECK constraint in place, so
-- frame_products is rebuilt (sqlite.org/lang_altertable.html, "Making Other Kinds Of Table
-- Schema Changes"): new table, rows copied, old table dropped, new one renamed, its index and the
-- frame_cameras view that reads it made again as 0015 made them. Nothing references the table.
DROP VIEW frame_cameras;

CREATE TABLE frame_products_0019 (
  frame_id     INTEGER NOT NULL REFERENCES frames(frame_id),
  eye          TEXT NOT NULL CHECK (eye IN ('left', 'right', 'mono')),
  mission      TEXT NOT NULL,
  instrument   TEXT NOT NULL,
  camera       TEXT NOT NULL,
  product_id   TEXT NOT NULL,
  product_kind TEXT NOT NULL CHECK (product_kind IN ('pds3', 'vicar', 'raw_json', 'pds4')),
  label_path   TEXT NOT NULL,
  image_path   TEXT NOT NULL,
  label_bytes  BLOB,               -- a detached label (PDS3 or PDS4) or raw-image JSON as it came
  sclk         TEXT NOT NULL,
  sclk_s       REAL NOT NULL,
  sol          INTEGER NOT NULL,
  site_index   INTEGER,
  drive_index  INTEGER,
  model_type   TEXT NOT NULL CHECK (model_type IN ('CAHV', 'CAHVOR', 'CAHVORE')),
  model_json   TEXT NOT NULL,
  model_reference_frame TEXT,
  model_reference_index TEXT,
  rover_frame  TEXT,
  rover_x_m REAL, rover_y_m REAL, rover_z_m REAL,
  rover_qw REAL, rover_qx REAL, rover_qy REAL, rover_qz REAL,
  rover_reference_frame TEXT,
  rover_reference_index INTEGER,
  width        INTEGER NOT NULL,
  height       INTEGER NOT NULL,
  image_offset_bytes INTEGER,
  sample_bits  INTEGER,
  start_time   TEXT,               -- START_TIME, PDS4 start_date_time, JSON date_taken_utc (UTC); NULL: none
  PRIMARY KEY (frame_id, eye)
);
INSERT INTO frame_products_0019 (
  frame_id, eye, mission, instrument, camera, product_id, product_kind, label_path, image_path, label_bytes,
  sclk, sclk_s, sol, site_index, drive_index, model_type, model_json, model_reference_frame,
  model_reference_index, rover_frame, rover_x_m, rover_y_m, rover_z_m, rover_qw, rover_qx, rover_qy, rover_qz,
  rover_reference_frame, rover_reference_index, width, height, image_offset_bytes, sample_bits)
SELECT
  frame_id, eye, mission, instrument, camera, product_id, product_kind, label_path, image_path, label_bytes,
  sclk, sclk_s, sol, site_index, drive_index, model_type, model_json, model_reference_frame,
  model_reference_index, rover_frame, rover_x_m, rover_y_m, rover_z_m, rover_qw, rover_qx, rover_qy, rover_qz,
  rover_reference_frame, rover_reference_index, width, height, image_offset_bytes, sample_bits
FROM frame_products;
DROP TABLE frame_products;
ALTER TABLE frame_products_0019 RENAME TO frame_products;
CREATE INDEX frame_products_by_sclk ON frame_products(mission, camera, sclk_s);

CREATE VIEW frame_cameras AS
  SELECT frame_id, eye, instrument, model_type, model_json FROM frame_products
  UNION ALL
  SELECT f.frame_id, 'left', r.name, 'pinhole',
         json_object('width', r.left_width, 'height', r.left_height, 'fx', r.left_fx_px, 'fy', r.left_fy_px,
                     'cx', r.left_cx_px, 'cy', r.left_cy_px)
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id)
  UNION ALL
  SELECT f.frame_id, 'right', r.name, 'pinhole',
         json_object('width', r.right_width, 'height', r.right_height, 'fx', r.right_fx_px, 'fy', r.right_fy_px,
                     'cx', r.right_cx_px, 'cy', r.right_cy_px)
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id);
