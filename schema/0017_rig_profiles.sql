-- 0017: the one rig rule and sensor profiles (issue 26 items 2 and 5).
-- A rig carries the sensor profile it was ingested with: its name (datasets/profiles/NAME.json)
-- and the JSON as shipped then, so that a store keeps meaning what it meant when a later build
-- changes the shipped file. NULL: no profile (the built-in defaults).
ALTER TABLE camera_rigs ADD COLUMN profile TEXT;
ALTER TABLE camera_rigs ADD COLUMN profile_json TEXT;
-- The rig every stage defaults to: named by the manifest's primary_rig, else its first rig.
-- NULL in stores made before 0017: the traverse's rig with the lowest id among its frames.
ALTER TABLE traverses ADD COLUMN primary_rig TEXT;
