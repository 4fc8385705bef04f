-- 0012: the obstacle map drops groups of fewer cells than this (hazard::GridOptions::min_obstacle_cells,
-- not in 001): a rock taller than the height threshold covers several 10 cm cells, and lone cells
-- above the occupancy threshold are speckle. Runs stored before 0012 keep the paper's map (1).
ALTER TABLE hazard_frames ADD COLUMN min_obstacle_cells INTEGER NOT NULL DEFAULT 1;
