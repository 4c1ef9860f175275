// soilsweep backup --db FILE --out FILE: a consistent copy of the database through SQLite's online
// backup API, safe while a scheduler writes to it.
//
// Why one step: the database runs in WAL mode, where a reader never blocks the writer. The whole copy
// is one sqlite3_backup_step(-1), i.e. one read transaction, so it sees one snapshot and cannot be
// restarted by the scheduler's commits (a page-by-page backup restarts whenever another connection
// writes, and may never finish during a busy sweep). The copy goes to a temporary file next to --out,
// is checked (PRAGMA quick_check), switched to a self-contained rollback journal, and renamed over --out.
#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "commands.hpp"
#include "common.hpp"

namespace soilsweep::cli {

namespace {
struct BackupArgs {
  std::string db;
  std::string out;
  int busy_timeout_ms = 10000;
};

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

void register_backup(CLI::App& app) {
  auto args = std::make_shared<BackupArgs>();
  auto* cmd = app.add_subcommand("backup", "Copy the database consistently (SQLite online backup), also while a sweep runs");
  cmd->add_option("--db", args->db, "Database file to copy")->required();
  cmd->add_option("--out", args->out, "Backup file to write (replaced atomically)")->required();
  cmd->add_option("--busy-timeout-ms", args->busy_timeout_ms, "How long to wait for a lock (default 10000)");
  cmd->callback([args] {
    namespace fs = std::filesystem;
    if (!fs::is_regular_file(args->db)) throw ExitCode{fail(args->db + ": no such database file")};
    std::error_code ec;
    if (fs::exists(args->out, ec) && fs::equivalent(args->db, args->out, ec))
      throw ExitCode{fail("--out " + args->out + " is the database itself")};
    const auto t0 = std::chrono::steady_clock::now();

    Conn src;
    if (sqlite3_open_v2(args->db.c_str(), &src.db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK)
      throw ExitCode{fail(args->db + ": cannot open: " + sqlite3_errmsg(src.db))};
    sqlite3_busy_timeout(src.db, args->busy_timeout_ms);

    const std::string tmp = args->out + ".tmp." + std::to_string(::getpid());
    fs::remove(tmp, ec);
    auto fail_cleanup = [&](const std::string& msg) {
      fs::remove(tmp, ec);
      return ExitCode{fail(msg)};
    };
    int pages = 0;
    {
      Conn dst;
      if (sqlite3_open_v2(tmp.c_str(), &dst.db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
        throw fail_cleanup(tmp + ": cannot create: " + sqlite3_errmsg(dst.db));
      sqlite3_backup* b = sqlite3_backup_init(dst.db, "main", src.db, "main");
      if (!b) throw fail_cleanup(std::string("backup of ") + args->db + " failed: " + sqlite3_errmsg(dst.db));
      int rc;
      const auto deadline = t0 + std::chrono::milliseconds(args->busy_timeout_ms);
      while ((rc = sqlite3_backup_step(b, -1)) == SQLITE_BUSY || rc == SQLITE_LOCKED) {
        if (std::chrono::steady_clock::now() > deadline) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      pages = sqlite3_backup_pagecount(b);
      sqlite3_backup_finish(b);
      if (rc != SQLITE_DONE) throw fail_cleanup(args->db + ": backup failed: " + sqlite3_errstr(rc));
      const std::string check = one_value(dst.db, "PRAGMA quick_check");
      if (check != "ok") throw fail_cleanup(tmp + ": copy failed its integrity check: " + check);
      // A standalone file: no -wal/-shm beside it. The service switches back to WAL when it opens it.
      one_value(dst.db, "PRAGMA journal_mode=DELETE");
    }
    fs::rename(tmp, args->out, ec);
    if (ec) throw fail_cleanup(args->out + ": cannot write: " + ec.message());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("backup of %s: %d pages (%.1f MB) written to %s in %.2f s, integrity ok\n", args->db.c_str(), pages,
                static_cast<double>(fs::file_size(args->out, ec)) / 1e6, args->out.c_str(), s);
  });
}

}  // namespace soilsweep::cli
