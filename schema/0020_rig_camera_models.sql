-- 0020: every rig's camera models as frame_cameras shows them (issue 27 items 2 and 5).
-- left_model_type / right_model_type: 'pinhole', or 'CAHV', 'CAHVOR', 'CAHVORE' for a rig whose
-- eyes a traverse manifest gives as CAHV-family models (in the body frame, as labelled); then the
-- pinhole columns hold their linearized, rectified pair, of the models' image size, which the
-- stages run on (geometry/cahv_rectify.h). *_model_json: the pinhole intrinsics by name, or the
-- vectors by name ({"C": [..], "A": [..], ..., "T": 3, "P": 0.3}) as frame_products holds them.
-- Written with the rig, so the view below calls no SQL function: `rovernav sql` runs views with
-- an untrusted schema, where SQLite refuses json_object().
ALTER TABLE camera_rigs ADD COLUMN left_model_type TEXT;
ALTER TABLE camera_rigs ADD COLUMN left_model_json TEXT;
ALTER TABLE camera_rigs ADD COLUMN right_model_type TEXT;
ALTER TABLE camera_rigs ADD COLUMN right_model_json TEXT;
UPDATE camera_rigs SET
  left_model_type = 'pinhole',
  left_model_json = json_object('width', left_width, 'height', left_height, 'fx', left_fx_px, 'fy', left_fy_px,
                                'cx', left_cx_px, 'cy', left_cy_px),
  right_model_type = 'pinhole',
  right_model_json = json_object('width', right_width, 'height', right_height, 'fx', right_fx_px,
                                 'fy', right_fy_px, 'cx', right_cx_px, 'cy', right_cy_px);

DROP VIEW frame_cameras;
CREATE VIEW frame_cameras AS
  SELECT frame_id, eye, instrument, model_type, model_json FROM frame_products
  UNION ALL
  SELECT f.frame_id, 'left', r.name, r.left_model_type, r.left_model_json
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id)
  UNION ALL
  SELECT f.frame_id, 'right', r.name, r.right_model_type, r.right_model_json
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id);
