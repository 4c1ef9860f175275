// The database layer on real SQLite files: migrations, pragmas, read-only access, measurements.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <functional>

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

// Runs fn in a child process that cannot write `dir` (mode 0555; as root, the child also drops to
// nobody, whom the mode binds): its exit code, or -1 if it did not exit normally; 90 / 91 when no such
// child can be made here (setuid refused, e.g. a container without CAP_SETUID; the directory still
// writable): the tests then skip.
int without_write_access(const std::string& dir, const std::function<int()>& fn) {
  std::filesystem::permissions(dir, std::filesystem::perms::owner_read | std::filesystem::perms::owner_exec |
                                        std::filesystem::perms::group_read | std::filesystem::perms::group_exec |
                                        std::filesystem::perms::others_read | std::filesystem::perms::others_exec);
  const pid_t pid = fork();
  if (pid == 0) {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(90);
    if (access(dir.c_str(), W_OK) == 0) _exit(91);  // the directory must not be writable here
    int rc = 92;
    try {
      rc = fn();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "child: %s\n", e.what());
      rc = 93;
    }
    _exit(rc);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
// A copy of a.db (WAL mode, one measurement row) in a directory of its own, readable by everyone.
std::string published_copy(TempDir& dir, const std::string& name, bool with_pending_wal) {
  const std::filesystem::path src = dir / "src", pub = dir / name;
  std::filesystem::create_directories(src);
  std::filesystem::create_directories(pub);
  auto w = db::Database::open((src / "a.db").string());
  w.exec("INSERT INTO measurements (name, imported_at) VALUES ('m', 1)");
  if (with_pending_wal) {
    // as a writer that crashed: the last transaction committed to a.db-wal, not yet checkpointed
    w.exec("PRAGMA wal_autocheckpoint = 0");
    w.exec("INSERT INTO measurements (name, imported_at) VALUES ('m2', 2)");
    std::filesystem::copy_file(src / "a.db-wal", pub / "a.db-wal");
  } else {
    w.exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  std::filesystem::copy_file(src / "a.db", pub / "a.db");
  for (const auto& f : std::filesystem::directory_iterator(pub))
    std::filesystem::permissions(f.path(), std::filesystem::perms::owner_read | std::filesystem::perms::group_read |
                                               std::filesystem::perms::others_read);
  std::filesystem::permissions(dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::others_exec,
                               std::filesystem::perm_options::replace);
  return (pub / "a.db").string();
}

// A WAL database in a directory the reader cannot write (a published catalogue): SQLite cannot create
// its -shm there, so it is read as immutable; before, every query failed with "attempt to write a
// readonly database".
TEST(Database, ReadOnlyOpenReadsAWalDatabaseInADirectoryItCannotWrite) {
  TempDir dir("db");
  const std::string p = published_copy(dir, "pub", false);
  const int rc = without_write_access(std::filesystem::path(p).parent_path().string(), [&] {
    auto ro = db::Database::open(p, {db::OpenMode::ReadOnly});
    auto st = ro.prepare("SELECT COUNT(*) FROM measurements");
    return st.step() && st.i64(0) == 1 ? 0 : 1;
  });
  if (rc == 90 || rc == 91) GTEST_SKIP() << "no reader without write access can be made here (exit " << rc << ")";
  EXPECT_EQ(rc, 0) << "1: wrong row count, 93: open or query threw (see stderr)";
  EXPECT_FALSE(std::filesystem::exists(p + "-shm"));
}

// The same with committed transactions still in the -wal: an immutable read would skip them, so the
// open is refused with a line naming the file and the fix; nothing is written.
TEST(Database, ReadOnlyOpenRefusesAPendingWalItCannotRead) {
  TempDir dir("db");
  const std::string p = published_copy(dir, "pub", true);
  const auto size = std::filesystem::file_size(p + "-wal");
  ASSERT_GT(size, 0u);
  const int rc = without_write_access(std::filesystem::path(p).parent_path().string(), [&] {
    try {
      db::Database::open(p, {db::OpenMode::ReadOnly});
    } catch (const db::Error& e) {
      const std::string m = e.what();
      return m.find(p + "-wal") != std::string::npos && m.find("soilsweep backup") != std::string::npos ? 0 : 2;
    }
    return 1;
  });
  if (rc == 90 || rc == 91) GTEST_SKIP() << "no reader without write access can be made here (exit " << rc << ")";
  EXPECT_EQ(rc, 0) << "1: opened (would read without the -wal's transactions), 2: message without the file or the fix";
  EXPECT_EQ(std::filesystem::file_size(p + "-wal"), size);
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
