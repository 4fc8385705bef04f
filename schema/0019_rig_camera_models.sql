-- 0019: rigs of CAHV-family cameras (issue 27 item 2). A rig whose eyes a traverse manifest gives
-- as CAHV, CAHVOR or CAHVORE models keeps them here as labelled, in the body frame
-- ({"model": "CAHVORE", "width": .., "height": .., "C": [..], ..., "T": 3, "P": ..}); its pinhole
-- columns hold the linearized, rectified pair the stages run on (geometry/cahv_rectify.h).
-- NULL for a pinhole rig.
ALTER TABLE camera_rigs ADD COLUMN left_model_json TEXT;
ALTER TABLE camera_rigs ADD COLUMN right_model_json TEXT;

-- frame_cameras (0015) shows such a rig's frames with their models, not the derived pinhole.
DROP VIEW frame_cameras;
CREATE VIEW frame_cameras AS
  SELECT frame_id, eye, instrument, model_type, model_json FROM frame_products
  UNION ALL
  SELECT f.frame_id, 'left', r.name,
         CASE WHEN r.left_model_json IS NULL THEN 'pinhole' ELSE json_extract(r.left_model_json, '$.model') END,
         CASE WHEN r.left_model_json IS NULL
              THEN json_object('width', r.left_width, 'height', r.left_height, 'fx', r.left_fx_px,
                               'fy', r.left_fy_px, 'cx', r.left_cx_px, 'cy', r.left_cy_px)
              ELSE json_remove(r.left_model_json, '$.model', '$.width', '$.height') END
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id)
  UNION ALL
  SELECT f.frame_id, 'right', r.name,
         CASE WHEN r.right_model_json IS NULL THEN 'pinhole' ELSE json_extract(r.right_model_json, '$.model') END,
         CASE WHEN r.right_model_json IS NULL
              THEN json_object('width', r.right_width, 'height', r.right_height, 'fx', r.right_fx_px,
                               'fy', r.right_fy_px, 'cx', r.right_cx_px, 'cy', r.right_cy_px)
              ELSE json_remove(r.right_model_json, '$.model', '$.width', '$.height') END
    FROM frames f JOIN camera_rigs r USING (rig_id)
   WHERE NOT EXISTS (SELECT 1 FROM frame_products p WHERE p.frame_id = f.frame_id);
