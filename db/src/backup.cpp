// Online backup (backup.hpp).
//
// Why one step: the database runs in WAL mode, where a reader never blocks the writer. The whole copy
// is one sqlite3_backup_step(-1), i.e. one read transaction, so it sees one snapshot and cannot be
// restarted by the scheduler's commits (a page-by-page backup restarts whenever another connection
// writes, and may never finish during a busy sweep). The copy goes to a temporary file next to the
// destination, is checked (PRAGMA quick_check), switched to a self-contained rollback journal, and
// renamed over the destination.
#include "soilsweep/db/backup.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "soilsweep/db/database.hpp"

namespace soilsweep::db {

namespace {
struct Conn {
  sqlite3* db = nullptr;
  ~Conn() { sqlite3_close_v2(db); }
};

std::string one_value(sqlite3* db, const char* sql) {
  sqlite3_stmt* st = nullptr;
  std::string v;
  if (sqlite3_prepare_v2(db, sql, -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW) {
    const auto* t = sqlite3_column_text(st, 0);
    v = t ? reinterpret_cast<const char*>(t) : "";
  }
  sqlite3_finalize(st);
  return v;
}
}  // namespace

BackupStats backup(const std::string& src_path, const std::string& dst_path, const BackupOptions& opt) {
  namespace fs = std::filesystem;
  if (!fs::is_regular_file(src_path)) throw Error(src_path + ": no such database file");
  std::error_code ec;
  if (fs::exists(dst_path, ec) && fs::equivalent(src_path, dst_path, ec))
    throw Error(dst_path + ": is the database being copied");
  const auto t0 = std::chrono::steady_clock::now();

  Conn src;
  if (sqlite3_open_v2(src_path.c_str(), &src.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
    throw Error(src_path + ": cannot open: " + sqlite3_errmsg(src.db));
  sqlite3_busy_timeout(src.db, opt.busy_timeout_ms);

  const std::string tmp = dst_path + ".tmp." + std::to_string(::getpid());
  fs::remove(tmp, ec);
  auto fail_cleanup = [&](const std::string& msg) {
    fs::remove(tmp, ec);
    return Error(msg);
  };
  BackupStats stats;
  {
    Conn dst;
    if (sqlite3_open_v2(tmp.c_str(), &dst.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
      throw fail_cleanup(tmp + ": cannot create: " + sqlite3_errmsg(dst.db));
    sqlite3_backup* b = sqlite3_backup_init(dst.db, "main", src.db, "main");
    if (!b) throw fail_cleanup(std::string("backup of ") + src_path + " failed: " + sqlite3_errmsg(dst.db));
    int rc;
    const auto deadline = t0 + std::chrono::milliseconds(opt.busy_timeout_ms);
    while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
      if (std::chrono::steady_clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    stats.pages = sqlite3_backup_pagecount(b);
    sqlite3_backup_finish(b);
    if (rc != SQLITE_DONE) throw fail_cleanup(src_path + ": backup failed: " + sqlite3_errstr(rc));
    const std::string check = one_value(dst.db, "PRAGMA quick_check");
    if (check != "ok") throw fail_cleanup(tmp + ": copy failed its integrity check: " + check);
    // A standalone file: no -wal/-shm beside it. The service switches back to WAL when it opens it.
    one_value(dst.db, "PRAGMA journal_mode=DELETE");
  }
  fs::rename(tmp, dst_path, ec);
  if (ec) throw fail_cleanup(dst_path + ": cannot write: " + ec.message());
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stats;
}

}  // namespace soilsweep::db
