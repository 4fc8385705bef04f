-- 0011: where an orbital rock ROI's rock stands. Under a low sun a rock blob holds the rock and its
-- cast shadow, so its centroid (0006) lies away from the sun; `rovernav roi` moves it back towards
-- the sun by the shift its model measured on its training tile (roi::MeasureShadowShift) and
-- stores the result here. NULL for outcrops, ground, and rocks detected without a shadow correction.
ALTER TABLE orbital_rois ADD COLUMN ground_lat_deg REAL;
ALTER TABLE orbital_rois ADD COLUMN ground_lon_deg REAL;
ALTER TABLE orbital_rois ADD COLUMN shadow_shift_m REAL;  -- metres from the centroid to the ground position
