#include "soilsweep/db/schema.hpp"

#include <array>
#include <string>

#include "soilsweep/db/database.hpp"

namespace soilsweep::db {
namespace {

// Migration i takes the schema from version i to i + 1. Append only; never edit a shipped step.
constexpr std::array<const char*, 1> kMigrations = {
    // 0 -> 1: the initial schema.
    R"sql(
CREATE TABLE sweeps (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL UNIQUE,
  source_text   TEXT NOT NULL,          -- the sweep file as submitted
  source_path   TEXT,
  resolved_text TEXT NOT NULL,          -- canonical text of the resolved SweepSpec
  state         TEXT NOT NULL DEFAULT 'active' CHECK (state IN ('active', 'done', 'cancelled')),
  created_at    REAL NOT NULL,          -- unix seconds
  finished_at   REAL
);

CREATE TABLE jobs (
  id               INTEGER PRIMARY KEY,
  job_key          TEXT NOT NULL UNIQUE, -- hash of canonical spec text + seed + engine version
  static_friction  REAL NOT NULL,        -- the four swept values, from the resolved spec
  pull_off_force_n REAL NOT NULL,
  precompression_m REAL NOT NULL,
  diameter_m       REAL NOT NULL,
  seed             INTEGER NOT NULL,
  spec_text        TEXT NOT NULL,        -- canonical text of the resolved SimSpec
  engine_version   TEXT NOT NULL,
  state            TEXT NOT NULL DEFAULT 'queued'
                   CHECK (state IN ('queued', 'leased', 'done', 'failed', 'cancelled')),
  attempts         INTEGER NOT NULL DEFAULT 0,  -- leases issued (hand-backs excluded)
  failures         INTEGER NOT NULL DEFAULT 0,  -- attempts that ended in a reported failure
  worker_id        TEXT,                 -- holder of the current (or last) lease
  lease_token      INTEGER,              -- token of the current (or last) attempt
  lease_expiry     REAL,                 -- unix seconds; re-queued after this without a heartbeat
  last_error       TEXT,
  created_at       REAL NOT NULL,
  started_at       REAL,
  finished_at      REAL
);
CREATE INDEX jobs_state ON jobs (state, id);
CREATE INDEX jobs_values ON jobs (static_friction, pull_off_force_n, precompression_m, diameter_m);

-- Jobs are shared between sweeps that contain the same spec (same job_key).
CREATE TABLE sweep_jobs (
  sweep_id    INTEGER NOT NULL REFERENCES sweeps (id) ON DELETE CASCADE,
  job_id      INTEGER NOT NULL REFERENCES jobs (id),
  ordinal     INTEGER NOT NULL,          -- position in the sweep's expansion
  axis_values TEXT NOT NULL,             -- "path=value;path=value"
  PRIMARY KEY (sweep_id, job_id)
);
CREATE INDEX sweep_jobs_job ON sweep_jobs (job_id);

CREATE TABLE results (
  job_id              INTEGER PRIMARY KEY REFERENCES jobs (id),
  lease_token         INTEGER NOT NULL,  -- the attempt that produced it
  worker_id           TEXT,
  fit_ok              INTEGER NOT NULL,
  fit_message         TEXT,
  k_si                REAL,              -- N/m^(n+2)
  k_ci95_lo_si        REAL,
  k_ci95_hi_si        REAL,
  k_se_si             REAL,
  n                   REAL,
  n_ci95_lo           REAL,
  n_ci95_hi           REAL,
  n_se                REAL,
  r2                  REAL,
  rmse_pa             REAL,
  fit_points          INTEGER,
  fit_z_min_m         REAL,
  fit_z_max_m         REAL,
  porosity            REAL NOT NULL,
  porosity_stderr     REAL,
  porosity_mass_based REAL,
  spheres             INTEGER NOT NULL,
  particles           INTEGER NOT NULL,
  steps               INTEGER NOT NULL,
  dt_s                REAL,
  wall_s              REAL,
  sphere_steps_per_s  REAL,
  bed_mass_kg         REAL,
  engine_version      TEXT NOT NULL,
  result_pb           BLOB NOT NULL,     -- the JobResult as received (Protobuf), for recomputation
  stored_at           REAL NOT NULL
);
CREATE INDEX results_kn ON results (n, k_si);

-- The raw trace of every job, so any fit can be recomputed.
CREATE TABLE curves (
  job_id      INTEGER NOT NULL REFERENCES jobs (id),
  idx         INTEGER NOT NULL,
  t_s         REAL NOT NULL,
  plate_z_m   REAL NOT NULL,
  force_n     REAL NOT NULL,
  pressure_pa REAL NOT NULL,
  sinkage_m   REAL NOT NULL,
  PRIMARY KEY (job_id, idx)
) WITHOUT ROWID;

-- Imported measured curves with their provenance.
CREATE TABLE measurements (
  id               INTEGER PRIMARY KEY,
  name             TEXT NOT NULL,
  source_path      TEXT,
  provenance       TEXT,                 -- the file's '#' comment lines
  trial            TEXT,
  plate_diameter_m REAL,
  imported_at      REAL NOT NULL
);
CREATE TABLE measurement_points (
  measurement_id INTEGER NOT NULL REFERENCES measurements (id) ON DELETE CASCADE,
  idx            INTEGER NOT NULL,
  sinkage_m      REAL NOT NULL,
  pressure_pa    REAL NOT NULL,
  force_n        REAL,
  PRIMARY KEY (measurement_id, idx)
) WITHOUT ROWID;
)sql",
};

}  // namespace

int schema_version() { return static_cast<int>(kMigrations.size()); }

void migrate(Database& db) {
  int v = db.user_version();
  if (v > schema_version()) {
    throw Error(db.path() + ": database schema version " + std::to_string(v) +
                " is newer than this soilsweep (" + std::to_string(schema_version()) + ")");
  }
  while (v < schema_version()) {
    Transaction tx(db);
    // Re-read inside the write lock: another process may have migrated meanwhile.
    v = db.user_version();
    if (v >= schema_version()) break;
    db.exec(kMigrations[static_cast<size_t>(v)]);
    db.exec("PRAGMA user_version = " + std::to_string(v + 1));
    tx.commit();
    ++v;
  }
}

}  // namespace soilsweep::db
