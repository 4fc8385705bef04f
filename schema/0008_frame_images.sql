-- 0008: the image bytes of a frame move to their own table. In `frames` they sat before the pose
-- and metadata columns, so SQLite walked every row's blob overflow pages to answer a metadata
-- query: listing the 402 frames of a 100 m traverse read ~300 MB and took most of a
-- `rovernav replay --sol`.
CREATE TABLE frame_images (
  frame_id    INTEGER PRIMARY KEY REFERENCES frames(frame_id),
  left_image  BLOB NOT NULL,   -- bytes as downlinked (PNG, PGM, TIFF)
  right_image BLOB NOT NULL
);
INSERT INTO frame_images (frame_id, left_image, right_image) SELECT frame_id, left_image, right_image FROM frames;
ALTER TABLE frames DROP COLUMN left_image;
ALTER TABLE frames DROP COLUMN right_image;
