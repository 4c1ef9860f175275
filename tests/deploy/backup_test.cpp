// `soilsweep backup` (a real process) while another connection writes to the WAL database without
// pause: every copy passes its integrity check, holds only whole transactions, never goes backwards,
// and the writer never sees "database is locked".
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <thread>

#include "deploy_util.hpp"

namespace soilsweep::test {
namespace {

constexpr int kRowsPerTxn = 25;

struct Db {
  explicit Db(const std::string& path, int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) {
    if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) ADD_FAILURE() << sqlite3_errmsg(db);
    sqlite3_busy_timeout(db, 10000);
  }
  ~Db() { sqlite3_close_v2(db); }
  int exec(const std::string& sql) { return sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr); }
  long long value(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    long long v = -1;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      v = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
    return v;
  }
  std::string text(const std::string& sql) {
    sqlite3_stmt* st = nullptr;
    std::string v;
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
      v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return v;
  }
  sqlite3* db = nullptr;
};

TEST(BackupCommand, ConsistentCopiesWhileAWriterCommits) {
  TempDir dir;
  const std::string path = dir / "soils.db";
  {
    Db init(path);
    ASSERT_EQ(init.exec("PRAGMA journal_mode=WAL; CREATE TABLE r (txn INTEGER, i INTEGER, payload BLOB);"), SQLITE_OK);
  }
  std::atomic<bool> stop{false};
  std::atomic<int> txns{0}, errors{0};
  std::thread writer([&] {
    Db w(path);
    w.exec("PRAGMA synchronous=FULL");
    for (int t = 0; !stop; ++t) {
      std::string sql = "BEGIN IMMEDIATE;";
      for (int i = 0; i < kRowsPerTxn; ++i)
        sql += "INSERT INTO r VALUES (" + std::to_string(t) + "," + std::to_string(i) + ", randomblob(2000));";
      sql += "COMMIT;";
      if (w.exec(sql) != SQLITE_OK) {
        ++errors;
        w.exec("ROLLBACK");
      } else {
        ++txns;
      }
    }
  });
  ASSERT_TRUE(eventually([&] { return txns >= 20; }, std::chrono::seconds(20)));
  long long last_rows = 0;
  for (int k = 0; k < 5; ++k) {
    const std::string out = dir / ("b" + std::to_string(k) + ".db");
    std::string log;
    ASSERT_EQ(run(kBin + " backup --db " + path + " --out " + out, &log), 0) << log;
    EXPECT_NE(log.find("integrity ok"), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(out + "-wal")) << "backup is not a standalone file";
    Db b(out, SQLITE_OPEN_READONLY);
    EXPECT_EQ(b.text("PRAGMA integrity_check"), "ok");
    const long long rows = b.value("SELECT count(*) FROM r");
    EXPECT_EQ(rows % kRowsPerTxn, 0) << "a backup holds part of a transaction";
    EXPECT_EQ(b.value("SELECT count(*) FROM (SELECT txn FROM r GROUP BY txn HAVING count(*) != " +
                      std::to_string(kRowsPerTxn) + ")"),
              0);
    EXPECT_EQ(b.value("SELECT count(DISTINCT txn) FROM r"), b.value("SELECT max(txn) + 1 FROM r"))
        << "a backup misses an earlier transaction";
    EXPECT_GE(rows, last_rows);
    EXPECT_GT(rows, 0);
    last_rows = rows;
  }
  const int before = txns;
  ASSERT_TRUE(eventually([&] { return txns > before; }, std::chrono::seconds(10))) << "writer stalled";
  stop = true;
  writer.join();
  EXPECT_EQ(errors.load(), 0) << "the writer was blocked by a backup";
}

TEST(BackupCommand, UserErrorsAreOneLineAndKeepTheDatabase) {
  TempDir dir;
  std::string out;
  EXPECT_NE(run(kBin + " backup --db " + (dir / "missing.db") + " --out " + (dir / "b.db"), &out), 0);
  EXPECT_NE(out.find("missing.db: no such database file"), std::string::npos) << out;
  const std::string path = dir / "soils.db";
  {
    Db init(path);
    init.exec("PRAGMA journal_mode=WAL; CREATE TABLE t (x); INSERT INTO t VALUES (42);");
  }
  EXPECT_NE(run(kBin + " backup --db " + path + " --out " + path, &out), 0);
  EXPECT_NE(out.find("is the database itself"), std::string::npos) << out;
  EXPECT_NE(run(kBin + " backup --db " + path + " --out " + (dir / "no/such/dir/b.db"), &out), 0);
  Db check(path, SQLITE_OPEN_READONLY);
  EXPECT_EQ(check.value("SELECT x FROM t"), 42);
}

}  // namespace
}  // namespace soilsweep::test
