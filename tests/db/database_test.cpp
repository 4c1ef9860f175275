// The database layer on real SQLite files: migrations, pragmas, read-only access, measurements.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "../common/fixtures.hpp"
#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/measurements.hpp"
#include "soilsweep/db/schema.hpp"
#include "../common/processes.hpp"

namespace soilsweep::test {
namespace {

std::string pragma(db::Database& d, const std::string& name) {
  auto st = d.prepare("PRAGMA " + name);
  EXPECT_TRUE(st.step());
  return st.text(0);
}

TEST(Database, OpensWithWalFullSyncForeignKeysAndCurrentSchema) {
  TempDir dir("db");
  auto d = db::Database::open(dir / "a.db");
  EXPECT_EQ(pragma(d, "journal_mode"), "wal");
  EXPECT_EQ(pragma(d, "synchronous"), "2");  // FULL
  EXPECT_EQ(pragma(d, "foreign_keys"), "1");
  EXPECT_EQ(d.user_version(), db::schema_version());
  // Foreign keys are enforced: a sweep_jobs row needs its sweep and job.
  EXPECT_THROW(d.exec("INSERT INTO sweep_jobs (sweep_id, job_id, ordinal, axis_values) VALUES (99, 99, 0, '')"),
               db::Error);
}

TEST(Database, MigrationRunsOnceAndANewerFileIsRefused) {
  TempDir dir("db");
  const std::string p = dir / "a.db";
  {
    auto d = db::Database::open(p);
    d.exec("INSERT INTO measurements (name, imported_at) VALUES ('m', 1)");
  }
  {
    auto d = db::Database::open(p);  // no second migration: the row is still there
    auto st = d.prepare("SELECT COUNT(*) FROM measurements");
    st.step();
    EXPECT_EQ(st.i64(0), 1);
    d.exec("PRAGMA user_version = " + std::to_string(db::schema_version() + 1));
  }
  try {
    db::Database::open(p);
    FAIL() << "a newer schema must be refused";
  } catch (const db::Error& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this soilsweep"), std::string::npos) << e.what();
  }
}

TEST(Database, ReadOnlyConnectionNeverWrites) {
  TempDir dir("db");
  const std::string p = dir / "a.db";
  { auto d = db::Database::open(p); }
  auto ro = db::Database::open(p, {db::OpenMode::ReadOnly});
  EXPECT_THROW(ro.exec("INSERT INTO measurements (name, imported_at) VALUES ('m', 1)"), db::Error);
  EXPECT_THROW(db::Database::open(dir / "missing.db", {db::OpenMode::ReadOnly}), db::Error);
}

TEST(Database, SubmitIsOneTransaction) {
  TempDir dir("db");
  auto d = db::Database::open(dir / "a.db");
  db::SweepRow sw{"s", "text", "s.textproto", "resolved"};
  std::vector<db::NewJob> jobs;
  for (const char* key : {"k0", "k1", "k2"}) {
    // Spec text and error are short constant strings (GCC 12 warns falsely on std::string(1, c) + inlining).
    static const std::string kSpec = "x", kErr = "e";
    jobs.push_back(db::NewJob{std::string(key), 0, 0, 0, 0, 0, kSpec, kErr, {}});
  }
  jobs[2].job_key = "k0";  // shared key inside one sweep: one job, linked once
  const auto c = db::submit_sweep(d, sw, jobs, 1.0);
  EXPECT_EQ(c.total, 3);
  EXPECT_EQ(c.queued_new, 2);
  EXPECT_EQ(c.pending, 1);
  EXPECT_EQ(db::jobs_in_state(d, db::JobState::Queued).size(), 2u);
  // A conflicting resubmission leaves nothing behind.
  sw.resolved_text = "other";
  jobs[0].job_key = "k-new";
  EXPECT_THROW(db::submit_sweep(d, sw, jobs, 2.0), db::Error);
  EXPECT_FALSE(db::find_job(d, std::string("k-new")));
}

TEST(Database, SweepCountsWithoutANameListsEverySweep) {
  // The default name is a string_view without data: it must mean "all sweeps", not SQL NULL (which
  // matched nothing).
  TempDir dir("db");
  auto d = db::Database::open(dir / "a.db");
  static const std::string kSpec = "x", kErr = "e";
  for (const char* name : {"a", "b"}) {
    db::SweepRow sw{name, "text", std::string(name) + ".textproto", std::string("resolved ") + name};
    db::submit_sweep(d, sw, {db::NewJob{std::string("key-") + name, 0, 0, 0, 0, 0, kSpec, kErr, {}}}, 1.0);
  }
  const auto all = db::sweep_counts(d);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].name, "a");
  EXPECT_EQ(all[1].name, "b");
  EXPECT_EQ(db::sweep_counts(d, std::string()).size(), 2u);
  ASSERT_EQ(db::sweep_counts(d, "b").size(), 1u);
  EXPECT_EQ(db::sweep_counts(d, "b")[0].total, 1);
}

TEST(Database, MeasurementsKeepPointsAndProvenance) {
  TempDir dir("db");
  auto d = db::Database::open(dir / "a.db");
  db::Measurement m;
  m.name = "lhs1 trial 1";
  m.source_path = "lhs1.csv";
  m.provenance = "# frankiezoo/bevameter";
  m.plate_diameter_m = 0.04;
  m.points = {{0.001, 1000, 1.2}, {0.002, 2500, std::nullopt}};
  const auto id = db::insert_measurement(d, m);
  const auto back = db::find_measurement(d, id);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->provenance, m.provenance);
  ASSERT_EQ(back->points.size(), 2u);
  EXPECT_DOUBLE_EQ(back->points[1].pressure_pa, 2500);
  EXPECT_FALSE(back->points[1].force_n);
  EXPECT_EQ(*back->plate_diameter_m, 0.04);
}

}  // namespace
}  // namespace soilsweep::test
