-- 0016: provenance of every run of a stage command (issue 26): the resolved configuration as JSON
-- (the keys of docs/config.md), its SHA-256, and the rovernav version and git commit that ran it.
-- A run is a row when it stored results: resuming a stage's results under another configuration
-- is refused (the first differing key is named) unless --restart recomputes them.
CREATE TABLE stage_runs (
  run_id           INTEGER PRIMARY KEY,
  stage            TEXT NOT NULL CHECK (stage IN ('vo', 'map', 'hazard', 'roi_orbital', 'roi_rover', 'localize')),
  traverse_id      INTEGER REFERENCES traverses(traverse_id),  -- NULL for roi_orbital
  rig_id           INTEGER REFERENCES camera_rigs(rig_id),            -- NULL for roi_orbital
  tile_id          INTEGER REFERENCES orbital_tiles(tile_id),  -- roi_orbital and localize
  config_json      TEXT NOT NULL,   -- the resolved configuration, as `rovernav STAGE --dump-config` prints it
  config_sha256    TEXT NOT NULL,   -- of config_json's bytes
  restart          INTEGER NOT NULL CHECK (restart IN (0, 1)),
  rovernav_version TEXT NOT NULL,
  git_commit       TEXT NOT NULL,   -- at configure time; 'unknown' outside a git checkout
  created_at       TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%SZ', 'now'))
);
CREATE INDEX stage_runs_by_target ON stage_runs (stage, traverse_id, rig_id, tile_id);
