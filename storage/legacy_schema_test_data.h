// Test data: the schema steps as they were before one numbering served both engines
// (SQLite 1..10, PostgreSQL 1..8, PostgreSQL's 1 being SQLite's 1..4 at once), copied
// verbatim, to build databases as older servers left them. Never edit.
#pragma once

#include <vector>

namespace luxpose::storage::legacy {

inline const std::vector<const char*>& LegacySqliteMigrations() {
  static const std::vector<const char*> migrations = {
      R"sql(
CREATE TABLE cameras (
  id TEXT PRIMARY KEY,
  cell_id TEXT NOT NULL,
  description TEXT NOT NULL,
  boundaries_lux TEXT NOT NULL,
  min_samples_per_range INTEGER NOT NULL,
  created_at INTEGER NOT NULL,
  -- The last version number handed out: numbers are never reused.
  last_version INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX cameras_by_cell ON cameras(cell_id, id);

CREATE TABLE runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  note TEXT NOT NULL,
  source_file TEXT NOT NULL,
  created_at INTEGER NOT NULL,
  sample_count INTEGER NOT NULL,
  lux_min REAL NOT NULL,
  lux_max REAL NOT NULL,
  measured_z_min_mm REAL NOT NULL,
  measured_z_max_mm REAL NOT NULL
);
CREATE INDEX runs_by_camera ON runs(camera_id, id);

CREATE TABLE samples (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  row INTEGER NOT NULL,
  stop INTEGER,
  measured_x_mm REAL NOT NULL,
  measured_y_mm REAL NOT NULL,
  measured_z_mm REAL NOT NULL,
  lux REAL NOT NULL,
  true_x_mm REAL NOT NULL,
  true_y_mm REAL NOT NULL,
  true_z_mm REAL NOT NULL,
  PRIMARY KEY (run_id, row)
) WITHOUT ROWID;

CREATE TABLE model_versions (
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  version INTEGER NOT NULL,
  trained_at INTEGER NOT NULL,
  run_ids TEXT NOT NULL,
  boundaries_lux TEXT NOT NULL,
  sample_count INTEGER NOT NULL,
  server_build TEXT NOT NULL,
  holdout_scheme TEXT NOT NULL,
  holdout_folds INTEGER NOT NULL,
  PRIMARY KEY (camera_id, version)
);

-- One row per light range, plus range_index -1 for the simple model.
CREATE TABLE range_models (
  camera_id TEXT NOT NULL,
  version INTEGER NOT NULL,
  range_index INTEGER NOT NULL,
  lux_lo REAL NOT NULL,
  lux_hi REAL,
  samples INTEGER NOT NULL,
  skipped_reason TEXT NOT NULL,
  intercept REAL, coef_x REAL, coef_y REAL, coef_z REAL, coef_lux REAL,
  dropped_features TEXT,
  lux_min REAL, lux_max REAL, measured_z_min_mm REAL, measured_z_max_mm REAL,
  fit_samples INTEGER, r2 REAL, mae_mm REAL, rmse_mm REAL, reduction_pct REAL,
  PRIMARY KEY (camera_id, version, range_index),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
    ON DELETE CASCADE
) WITHOUT ROWID;

-- Named figures of a version: raw, ranged, holdout_raw, holdout_simple, holdout_ranged.
CREATE TABLE version_figures (
  camera_id TEXT NOT NULL,
  version INTEGER NOT NULL,
  kind TEXT NOT NULL,
  samples INTEGER NOT NULL,
  r2 REAL, mae_mm REAL NOT NULL, rmse_mm REAL NOT NULL, reduction_pct REAL NOT NULL,
  PRIMARY KEY (camera_id, version, kind),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
    ON DELETE CASCADE
) WITHOUT ROWID;

CREATE TRIGGER model_versions_immutable BEFORE UPDATE ON model_versions
  BEGIN SELECT RAISE(ABORT, 'model versions are immutable'); END;
CREATE TRIGGER range_models_immutable BEFORE UPDATE ON range_models
  BEGIN SELECT RAISE(ABORT, 'model versions are immutable'); END;
CREATE TRIGGER version_figures_immutable BEFORE UPDATE ON version_figures
  BEGIN SELECT RAISE(ABORT, 'model versions are immutable'); END;
)sql",
      // 2: cameras that send frames (intrinsics and marker), and how each sample measured
      // from frames was found.
      R"sql(
ALTER TABLE cameras ADD COLUMN fx REAL;
ALTER TABLE cameras ADD COLUMN fy REAL;
ALTER TABLE cameras ADD COLUMN cx REAL;
ALTER TABLE cameras ADD COLUMN cy REAL;
ALTER TABLE cameras ADD COLUMN k1 REAL;
ALTER TABLE cameras ADD COLUMN k2 REAL;
ALTER TABLE cameras ADD COLUMN p1 REAL;
ALTER TABLE cameras ADD COLUMN p2 REAL;
ALTER TABLE cameras ADD COLUMN k3 REAL;
ALTER TABLE cameras ADD COLUMN image_width INTEGER;
ALTER TABLE cameras ADD COLUMN image_height INTEGER;
ALTER TABLE cameras ADD COLUMN marker_dictionary TEXT;
ALTER TABLE cameras ADD COLUMN marker_ids TEXT;
ALTER TABLE cameras ADD COLUMN marker_mm REAL;

ALTER TABLE samples ADD COLUMN frames INTEGER;
ALTER TABLE samples ADD COLUMN frames_used INTEGER;
ALTER TABLE samples ADD COLUMN frames_found INTEGER;
ALTER TABLE samples ADD COLUMN x_spread_mm REAL;
ALTER TABLE samples ADD COLUMN y_spread_mm REAL;
ALTER TABLE samples ADD COLUMN z_spread_mm REAL;
ALTER TABLE samples ADD COLUMN reprojection_px REAL;
ALTER TABLE samples ADD COLUMN ambiguity REAL;
)sql",
      // 3: aliases (production, staging, ...) with the history that rollback walks, and
      // the origin of imported versions.
      R"sql(
CREATE TABLE aliases (
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  version INTEGER NOT NULL,
  moved_at INTEGER NOT NULL,
  PRIMARY KEY (camera_id, name),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
);
-- Every move of an alias, in order. Rollback marks the latest live move rolled back and
-- returns the alias to the move before it, so repeated rollbacks walk back in time.
CREATE TABLE alias_moves (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  version INTEGER NOT NULL,
  moved_at INTEGER NOT NULL,
  rolled_back INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX alias_moves_by_alias ON alias_moves(camera_id, name, id);

ALTER TABLE model_versions ADD COLUMN origin_camera_id TEXT;
ALTER TABLE model_versions ADD COLUMN origin_version INTEGER;
ALTER TABLE model_versions ADD COLUMN origin_server_build TEXT;
ALTER TABLE model_versions ADD COLUMN origin_trained_at INTEGER;
ALTER TABLE model_versions ADD COLUMN imported_at INTEGER;
)sql",
      // 4: runs stored as they stream in. A run is written batch by batch with
      // complete = 0 and only becomes visible when its last batch is in; incomplete
      // runs (an upload that failed or a server that died) are deleted on open.
      R"sql(
ALTER TABLE runs ADD COLUMN complete INTEGER NOT NULL DEFAULT 1;
)sql",
      // 5: what a version chose and how sure it is: its method, features, candidates,
      // x and y corrections and interval calibration, as one JSON document (NULL for
      // versions from before: the camera's fixed ranges, linear features, no interval).
      R"sql(
ALTER TABLE model_versions ADD COLUMN details TEXT;
)sql",
      // 6: a client-chosen key per upload: a repeated key returns the first run. Set
      // when the run completes; NULLs (no key) never collide.
      R"sql(
ALTER TABLE runs ADD COLUMN idempotency_key TEXT;
CREATE UNIQUE INDEX runs_by_idempotency_key ON runs(camera_id, idempotency_key);
)sql",
      // 7: frames of a stop left out of its median as outliers (NULL: stored before).
      R"sql(
ALTER TABLE samples ADD COLUMN frames_outliers INTEGER;
)sql",
      // 8: every distortion term and the lens model (NULL: the five in k1..k3).
      R"sql(
ALTER TABLE cameras ADD COLUMN distortion TEXT;
ALTER TABLE cameras ADD COLUMN distortion_model TEXT;
)sql",
      // 9: verifications, measurements whose true position is known, each with what
      // every live version answered (refusal NULL: it answered). Versions by number:
      // a deleted version keeps the record of what it answered.
      R"sql(
CREATE TABLE verifications (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  measured_at_us INTEGER NOT NULL,
  received_at INTEGER NOT NULL,
  measured_x_mm REAL NOT NULL,
  measured_y_mm REAL NOT NULL,
  measured_z_mm REAL NOT NULL,
  lux REAL NOT NULL,
  true_x_mm REAL,
  true_y_mm REAL,
  true_z_mm REAL NOT NULL
);
CREATE INDEX verifications_by_camera ON verifications(camera_id, measured_at_us, id);
CREATE TABLE verification_answers (
  verification_id INTEGER NOT NULL REFERENCES verifications(id) ON DELETE CASCADE,
  alias TEXT NOT NULL,
  version INTEGER NOT NULL,
  refusal TEXT,
  x_mm REAL, y_mm REAL, z_mm REAL, z_lo_mm REAL, z_hi_mm REAL,
  extrapolated INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (verification_id, alias)
);
)sql",
      // 10: every camera's extrinsics (robot_T_camera) as a history: each set or clear
      // is a row; the camera's extrinsics are its latest row not rolled back (none when
      // that row is a clear, or no row is left).
      R"sql(
CREATE TABLE camera_extrinsics (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  cleared INTEGER NOT NULL DEFAULT 0,
  r00 REAL, r01 REAL, r02 REAL, r10 REAL, r11 REAL, r12 REAL, r20 REAL, r21 REAL, r22 REAL,
  tx_mm REAL, ty_mm REAL, tz_mm REAL, scale REAL,
  source TEXT NOT NULL,
  pairs INTEGER NOT NULL DEFAULT 0,
  rms_mm REAL, max_residual_mm REAL,
  residuals_mm TEXT,
  set_by TEXT NOT NULL,
  set_at INTEGER NOT NULL,
  rolled_back INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX camera_extrinsics_by_camera ON camera_extrinsics(camera_id, id);
)sql",
  };
  return migrations;
}

// The same schema for PostgreSQL, which starts at SQLite's schema 4 in one step: 64-bit
// integers, double precision, identity ids, and the immutability triggers in PL/pgSQL.
// Schema versions live in luxpose_schema (made by the backend).
inline const std::vector<const char*>& LegacyPostgresMigrations() {
  static const std::vector<const char*> migrations = {
      R"sql(
CREATE TABLE cameras (
  id TEXT PRIMARY KEY,
  cell_id TEXT NOT NULL,
  description TEXT NOT NULL,
  boundaries_lux TEXT NOT NULL,
  min_samples_per_range BIGINT NOT NULL,
  created_at BIGINT NOT NULL,
  last_version BIGINT NOT NULL DEFAULT 0,
  fx DOUBLE PRECISION, fy DOUBLE PRECISION, cx DOUBLE PRECISION, cy DOUBLE PRECISION,
  k1 DOUBLE PRECISION, k2 DOUBLE PRECISION, p1 DOUBLE PRECISION, p2 DOUBLE PRECISION,
  k3 DOUBLE PRECISION, image_width BIGINT, image_height BIGINT,
  marker_dictionary TEXT, marker_ids TEXT, marker_mm DOUBLE PRECISION
);
CREATE INDEX cameras_by_cell ON cameras(cell_id, id);

CREATE TABLE runs (
  id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  note TEXT NOT NULL,
  source_file TEXT NOT NULL,
  created_at BIGINT NOT NULL,
  sample_count BIGINT NOT NULL,
  lux_min DOUBLE PRECISION NOT NULL,
  lux_max DOUBLE PRECISION NOT NULL,
  measured_z_min_mm DOUBLE PRECISION NOT NULL,
  measured_z_max_mm DOUBLE PRECISION NOT NULL,
  complete BIGINT NOT NULL DEFAULT 1
);
CREATE INDEX runs_by_camera ON runs(camera_id, id);

CREATE TABLE samples (
  run_id BIGINT NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  row BIGINT NOT NULL,
  stop BIGINT,
  measured_x_mm DOUBLE PRECISION NOT NULL,
  measured_y_mm DOUBLE PRECISION NOT NULL,
  measured_z_mm DOUBLE PRECISION NOT NULL,
  lux DOUBLE PRECISION NOT NULL,
  true_x_mm DOUBLE PRECISION NOT NULL,
  true_y_mm DOUBLE PRECISION NOT NULL,
  true_z_mm DOUBLE PRECISION NOT NULL,
  frames BIGINT, frames_used BIGINT, frames_found BIGINT,
  x_spread_mm DOUBLE PRECISION, y_spread_mm DOUBLE PRECISION,
  z_spread_mm DOUBLE PRECISION, reprojection_px DOUBLE PRECISION,
  ambiguity DOUBLE PRECISION,
  PRIMARY KEY (run_id, row)
);

CREATE TABLE model_versions (
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  version BIGINT NOT NULL,
  trained_at BIGINT NOT NULL,
  run_ids TEXT NOT NULL,
  boundaries_lux TEXT NOT NULL,
  sample_count BIGINT NOT NULL,
  server_build TEXT NOT NULL,
  holdout_scheme TEXT NOT NULL,
  holdout_folds BIGINT NOT NULL,
  origin_camera_id TEXT,
  origin_version BIGINT,
  origin_server_build TEXT,
  origin_trained_at BIGINT,
  imported_at BIGINT,
  PRIMARY KEY (camera_id, version)
);

CREATE TABLE range_models (
  camera_id TEXT NOT NULL,
  version BIGINT NOT NULL,
  range_index BIGINT NOT NULL,
  lux_lo DOUBLE PRECISION NOT NULL,
  lux_hi DOUBLE PRECISION,
  samples BIGINT NOT NULL,
  skipped_reason TEXT NOT NULL,
  intercept DOUBLE PRECISION, coef_x DOUBLE PRECISION, coef_y DOUBLE PRECISION,
  coef_z DOUBLE PRECISION, coef_lux DOUBLE PRECISION,
  dropped_features TEXT,
  lux_min DOUBLE PRECISION, lux_max DOUBLE PRECISION,
  measured_z_min_mm DOUBLE PRECISION, measured_z_max_mm DOUBLE PRECISION,
  fit_samples BIGINT, r2 DOUBLE PRECISION, mae_mm DOUBLE PRECISION,
  rmse_mm DOUBLE PRECISION, reduction_pct DOUBLE PRECISION,
  PRIMARY KEY (camera_id, version, range_index),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
    ON DELETE CASCADE
);

CREATE TABLE version_figures (
  camera_id TEXT NOT NULL,
  version BIGINT NOT NULL,
  kind TEXT NOT NULL,
  samples BIGINT NOT NULL,
  r2 DOUBLE PRECISION, mae_mm DOUBLE PRECISION NOT NULL,
  rmse_mm DOUBLE PRECISION NOT NULL, reduction_pct DOUBLE PRECISION NOT NULL,
  PRIMARY KEY (camera_id, version, kind),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
    ON DELETE CASCADE
);

CREATE FUNCTION luxpose_immutable() RETURNS trigger AS $$
BEGIN
  RAISE EXCEPTION 'model versions are immutable';
END
$$ LANGUAGE plpgsql;
CREATE TRIGGER model_versions_immutable BEFORE UPDATE ON model_versions
  FOR EACH ROW EXECUTE FUNCTION luxpose_immutable();
CREATE TRIGGER range_models_immutable BEFORE UPDATE ON range_models
  FOR EACH ROW EXECUTE FUNCTION luxpose_immutable();
CREATE TRIGGER version_figures_immutable BEFORE UPDATE ON version_figures
  FOR EACH ROW EXECUTE FUNCTION luxpose_immutable();

CREATE TABLE aliases (
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  version BIGINT NOT NULL,
  moved_at BIGINT NOT NULL,
  PRIMARY KEY (camera_id, name),
  FOREIGN KEY (camera_id, version) REFERENCES model_versions(camera_id, version)
);
CREATE TABLE alias_moves (
  id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  version BIGINT NOT NULL,
  moved_at BIGINT NOT NULL,
  rolled_back BIGINT NOT NULL DEFAULT 0
);
CREATE INDEX alias_moves_by_alias ON alias_moves(camera_id, name, id);
)sql",
      // 2: as SQLite's 5.
      R"sql(
ALTER TABLE model_versions ADD COLUMN details TEXT;
)sql",
      // 3: as SQLite's 6.
      R"sql(
ALTER TABLE runs ADD COLUMN idempotency_key TEXT;
CREATE UNIQUE INDEX runs_by_idempotency_key ON runs(camera_id, idempotency_key);
)sql",
      // 4: as SQLite's 7.
      R"sql(
ALTER TABLE samples ADD COLUMN frames_outliers BIGINT;
)sql",
      // 5: as SQLite's 8.
      R"sql(
ALTER TABLE cameras ADD COLUMN distortion TEXT;
ALTER TABLE cameras ADD COLUMN distortion_model TEXT;
)sql",
      // 6: as SQLite's 9.
      R"sql(
CREATE TABLE verifications (
  id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  measured_at_us BIGINT NOT NULL,
  received_at BIGINT NOT NULL,
  measured_x_mm DOUBLE PRECISION NOT NULL,
  measured_y_mm DOUBLE PRECISION NOT NULL,
  measured_z_mm DOUBLE PRECISION NOT NULL,
  lux DOUBLE PRECISION NOT NULL,
  true_x_mm DOUBLE PRECISION,
  true_y_mm DOUBLE PRECISION,
  true_z_mm DOUBLE PRECISION NOT NULL
);
CREATE INDEX verifications_by_camera ON verifications(camera_id, measured_at_us, id);
CREATE TABLE verification_answers (
  verification_id BIGINT NOT NULL REFERENCES verifications(id) ON DELETE CASCADE,
  alias TEXT NOT NULL,
  version BIGINT NOT NULL,
  refusal TEXT,
  x_mm DOUBLE PRECISION, y_mm DOUBLE PRECISION, z_mm DOUBLE PRECISION,
  z_lo_mm DOUBLE PRECISION, z_hi_mm DOUBLE PRECISION,
  extrapolated BIGINT NOT NULL DEFAULT 0,
  PRIMARY KEY (verification_id, alias)
);
)sql",
      // 7: as SQLite's 10, camera extrinsics with their history.
      R"sql(
CREATE TABLE camera_extrinsics (
  id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY,
  camera_id TEXT NOT NULL REFERENCES cameras(id) ON DELETE CASCADE,
  cleared BIGINT NOT NULL DEFAULT 0,
  r00 DOUBLE PRECISION, r01 DOUBLE PRECISION, r02 DOUBLE PRECISION, r10 DOUBLE PRECISION, r11 DOUBLE PRECISION, r12 DOUBLE PRECISION, r20 DOUBLE PRECISION, r21 DOUBLE PRECISION, r22 DOUBLE PRECISION,
  tx_mm DOUBLE PRECISION, ty_mm DOUBLE PRECISION, tz_mm DOUBLE PRECISION, scale DOUBLE PRECISION,
  source TEXT NOT NULL,
  pairs BIGINT NOT NULL DEFAULT 0,
  rms_mm DOUBLE PRECISION, max_residual_mm DOUBLE PRECISION,
  residuals_mm TEXT,
  set_by TEXT NOT NULL,
  set_at BIGINT NOT NULL,
  rolled_back BIGINT NOT NULL DEFAULT 0
);
CREATE INDEX camera_extrinsics_by_camera ON camera_extrinsics(camera_id, id);
)sql",
      // 8: samples without a foreign key to runs: its check, a locking lookup of the run
      // for every row inserted, cost more than half of a run's COPY. A trigger deletes
      // a run's samples with it instead, and the store locks the run (FOR KEY SHARE)
      // while it adds samples, as the check did, so a deletion waits for them.
      R"sql(
ALTER TABLE samples DROP CONSTRAINT IF EXISTS samples_run_id_fkey;
CREATE FUNCTION luxpose_delete_run_samples() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  DELETE FROM samples WHERE run_id = OLD.id;
  RETURN OLD;
END $$;
CREATE TRIGGER runs_delete_samples AFTER DELETE ON runs
  FOR EACH ROW EXECUTE FUNCTION luxpose_delete_run_samples();
)sql",
  };
  return migrations;
}

}  // namespace luxpose::storage::legacy
