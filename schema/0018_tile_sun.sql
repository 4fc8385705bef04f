-- 0018: the sun of orbital tiles (issue 26 item 6: a shipped model serves tiles under any sun).
-- The sun of an orthoimage tile from its metadata (SUN_AZIMUTH, degrees clockwise from north, and
-- SUN_ELEVATION), read at ingest-orbital; NULL when the image has none. `roi --tile` takes it for
-- the shading features and the shadow correction, so a model trained under another sun applies.
ALTER TABLE orbital_tiles ADD COLUMN sun_azimuth_deg REAL;
ALTER TABLE orbital_tiles ADD COLUMN sun_elevation_deg REAL;
