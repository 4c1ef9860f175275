#include "soilsweep/db/database.hpp"

#include <sqlite3.h>

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "soilsweep/db/schema.hpp"

namespace soilsweep::db {
namespace {

[[noreturn]] void fail(sqlite3* db, std::string_view what, std::string_view sql) {
  std::string msg = std::string(what) + ": " + (db ? sqlite3_errmsg(db) : "out of memory");
  if (!sql.empty()) {
    std::string s(sql.substr(0, 120));
    msg += " (in: " + s + (sql.size() > 120 ? "...)" : ")");
  }
  throw Error(msg);
}

// Whether this process may create files in the directory of `path`.
bool writable_dir(const std::string& path) {
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  if (dir.empty()) dir = ".";
  return access(dir.c_str(), W_OK | X_OK) == 0;
}

// file: URI of `path` opened read-only and immutable (RFC 3986 escapes for the characters a URI
// path may not hold as they are).
std::string immutable_uri(const std::string& path) {
  const std::string abs = std::filesystem::absolute(path).string();
  std::string uri = "file:";
  for (const unsigned char c : abs) {
    if (std::isalnum(c) || std::strchr("/-._~", c)) {
      uri += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    }
  }
  return uri + "?mode=ro&immutable=1";
}

void check(sqlite3* db, int rc, std::string_view what, std::string_view sql = {}) {
  if (rc != SQLITE_OK) fail(db, what, sql);
}

}  // namespace

double now_unix_s() {
  using namespace std::chrono;
  return duration<double>(system_clock::now().time_since_epoch()).count();
}

Database Database::open(const std::string& path, const OpenOptions& opt) {
  const bool ro = opt.mode == OpenMode::ReadOnly;
  if (ro && !std::filesystem::exists(path)) throw Error(path + ": no such database file");
  // A WAL database (every database the service writes) needs PATH-shm beside it to be read, which
  // SQLite creates on the first read. In a directory this process cannot write (a published catalogue
  // on a read-only share, another user's files) it cannot, and every query failed with "attempt to
  // write a readonly database". There no writer can be at work either (it would need the directory),
  // so the file is opened as immutable: read as it is, without -shm. Unless a non-empty -wal beside
  // it holds committed transactions, which immutable reading would skip: that is refused, with the fix.
  std::string target = path;
  int extra = 0;
  if (ro && !writable_dir(path) && !std::filesystem::exists(path + "-shm")) {
    std::error_code ec;
    const auto wal = std::filesystem::file_size(path + "-wal", ec);
    if (!ec && wal > 0) {
      throw Error(path + ": its write-ahead log " + path + "-wal holds " + std::to_string(wal) +
                  " bytes of transactions, and reading them needs write access to the directory (to create " +
                  path + "-shm): open it once where it is writable, or copy it with `soilsweep backup`");
    }
    target = immutable_uri(path);
    extra = SQLITE_OPEN_URI;
  }
  sqlite3* raw = nullptr;
  const int flags = (ro ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) |
                    SQLITE_OPEN_NOMUTEX | extra;
  const int rc = sqlite3_open_v2(target.c_str(), &raw, flags, nullptr);
  if (rc != SQLITE_OK) {
    std::string msg = path + ": cannot open database: " + (raw ? sqlite3_errmsg(raw) : "out of memory");
    sqlite3_close(raw);
    throw Error(msg);
  }
  Database db(raw, path, ro);
  sqlite3_extended_result_codes(raw, 1);
  check(raw, sqlite3_busy_timeout(raw, opt.busy_timeout_ms), path + ": busy_timeout");
  db.exec("PRAGMA foreign_keys = ON");
  if (ro) {
    db.exec("PRAGMA query_only = ON");
    const int v = db.user_version();
    if (v != schema_version()) {
      throw Error(path + ": database schema version " + std::to_string(v) + ", this soilsweep reads " +
                  std::to_string(schema_version()) + (v == 0 ? " (not a soilsweep database?)" : ""));
    }
  } else {
    // WAL lets readers (query, match) run while the scheduler writes; FULL makes a commit durable
    // before the scheduler acknowledges anything.
    {
      Statement wal(db, "PRAGMA journal_mode = WAL");
      if (!wal.step() || wal.text(0) != "wal") throw Error(path + ": cannot switch to WAL journal mode");
    }
    db.exec("PRAGMA synchronous = FULL");
    migrate(db);
  }
  return db;
}

Database::Database(Database&& o) noexcept
    : db_(o.db_), path_(std::move(o.path_)), read_only_(o.read_only_) {
  o.db_ = nullptr;
}

Database& Database::operator=(Database&& o) noexcept {
  if (this != &o) {
    if (db_) sqlite3_close_v2(db_);
    db_ = o.db_;
    path_ = std::move(o.path_);
    read_only_ = o.read_only_;
    o.db_ = nullptr;
  }
  return *this;
}

Database::~Database() {
  if (db_) sqlite3_close_v2(db_);
}

void Database::exec(std::string_view sql) {
  std::string s(sql);
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    std::string msg = path_ + ": " + (err ? err : sqlite3_errstr(rc)) + " (in: " + s.substr(0, 120) + ")";
    sqlite3_free(err);
    throw Error(msg);
  }
}

Statement Database::prepare(std::string_view sql) { return Statement(*this, sql); }

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }

int Database::changes() const { return sqlite3_changes(db_); }

int Database::user_version() {
  Statement st(*this, "PRAGMA user_version");
  st.step();
  return static_cast<int>(st.i64(0));
}

Statement::Statement(Database& db, std::string_view sql) : db_(db.handle()), sql_(sql) {
  check(db_, sqlite3_prepare_v2(db_, sql_.c_str(), static_cast<int>(sql_.size()), &st_, nullptr),
        db.path() + ": prepare", sql_);
}

Statement::Statement(Statement&& o) noexcept : db_(o.db_), st_(o.st_), sql_(std::move(o.sql_)) {
  o.st_ = nullptr;
}

Statement::~Statement() {
  if (st_) sqlite3_finalize(st_);
}

Statement& Statement::bind(int i, std::int64_t v) {
  check(db_, sqlite3_bind_int64(st_, i, v), "bind", sql_);
  return *this;
}

Statement& Statement::bind(int i, double v) {
  if (std::isnan(v)) return bind_null(i);
  check(db_, sqlite3_bind_double(st_, i, v), "bind", sql_);
  return *this;
}

Statement& Statement::bind(int i, std::string_view v) {
  // a default string_view has no data(): bind the empty string, not SQL NULL
  check(db_, sqlite3_bind_text(st_, i, v.data() ? v.data() : "", static_cast<int>(v.size()), SQLITE_TRANSIENT), "bind",
        sql_);
  return *this;
}

Statement& Statement::bind_blob(int i, std::string_view v) {
  check(db_, sqlite3_bind_blob(st_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT), "bind",
        sql_);
  return *this;
}

Statement& Statement::bind_null(int i) {
  check(db_, sqlite3_bind_null(st_, i), "bind", sql_);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(st_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  fail(db_, "step", sql_);
}

void Statement::run() {
  while (step()) {
  }
}

void Statement::reset() {
  sqlite3_reset(st_);
  sqlite3_clear_bindings(st_);
}

bool Statement::is_null(int c) const { return sqlite3_column_type(st_, c) == SQLITE_NULL; }
std::int64_t Statement::i64(int c) const { return sqlite3_column_int64(st_, c); }
double Statement::f64(int c) const { return is_null(c) ? NAN : sqlite3_column_double(st_, c); }
std::optional<double> Statement::opt_f64(int c) const {
  if (is_null(c)) return std::nullopt;
  return sqlite3_column_double(st_, c);
}
std::string Statement::text(int c) const {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(st_, c));
  return p ? std::string(p, static_cast<size_t>(sqlite3_column_bytes(st_, c))) : std::string();
}
std::string Statement::blob(int c) const {
  const auto* p = static_cast<const char*>(sqlite3_column_blob(st_, c));
  return p ? std::string(p, static_cast<size_t>(sqlite3_column_bytes(st_, c))) : std::string();
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (!done_) {
    try {
      db_.exec("ROLLBACK");
    } catch (...) {
      // The transaction may already be rolled back by SQLite after an error.
    }
  }
}

void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

ReadTransaction::ReadTransaction(Database& db) : db_(db) { db_.exec("BEGIN"); }

ReadTransaction::~ReadTransaction() {
  try {
    db_.exec("COMMIT");
  } catch (...) {
  }
}

}  // namespace soilsweep::db
