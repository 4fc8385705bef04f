-- 0013: where a hazard frame's depths came from: 'stereo' (block matching, every operational run)
-- or 'truth' (`hazard --truth-depth`, the simulator's depth maps: a diagnostic of the detector's
-- ceiling, never an operational result). Runs stored before 0013 used stereo.
ALTER TABLE hazard_frames ADD COLUMN depth_source TEXT NOT NULL DEFAULT 'stereo';
