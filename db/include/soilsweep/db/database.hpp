#pragma once
// Thin RAII layer over SQLite: a connection opened with the soilsweep pragmas, prepared statements
// with typed binds and reads, and IMMEDIATE transactions. Errors throw db::Error naming the SQL.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

struct sqlite3;
struct sqlite3_stmt;

namespace soilsweep::db {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class OpenMode {
  ReadWrite,  // creates the file, migrates the schema to the current version
  ReadOnly,   // never writes; fails when the file does not exist or its schema is not current
};

struct OpenOptions {
  OpenMode mode = OpenMode::ReadWrite;
  int busy_timeout_ms = 10000;  // how long a statement waits for another connection's lock
};

class Statement;

// One connection. WAL journal, synchronous=FULL, foreign_keys=ON, busy_timeout.
class Database {
 public:
  static Database open(const std::string& path, const OpenOptions& opt = {});
  Database(Database&& o) noexcept;
  Database& operator=(Database&& o) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  void exec(std::string_view sql);  // one or more statements, no results
  Statement prepare(std::string_view sql);
  std::int64_t last_insert_rowid() const;
  int changes() const;  // rows changed by the last statement
  int user_version();
  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }
  sqlite3* handle() { return db_; }

 private:
  Database(sqlite3* db, std::string path, bool ro) : db_(db), path_(std::move(path)), read_only_(ro) {}
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
};

// A prepared statement. Parameters are 1-based, columns 0-based (as in SQLite).
class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  Statement(Statement&& o) noexcept;
  Statement& operator=(Statement&&) = delete;
  Statement(const Statement&) = delete;
  ~Statement();

  Statement& bind(int i, std::int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, double v);  // NaN binds NULL
  Statement& bind(int i, std::string_view v);
  Statement& bind(int i, const char* v) { return bind(i, std::string_view(v)); }
  Statement& bind(int i, const std::string& v) { return bind(i, std::string_view(v)); }
  Statement& bind_blob(int i, std::string_view bytes);
  Statement& bind_null(int i);
  template <class T>
  Statement& bind(int i, const std::optional<T>& v) {
    return v ? bind(i, *v) : bind_null(i);
  }

  bool step();  // true: a row is available; false: done
  void run();   // step until done (for statements without rows)
  void reset();

  bool is_null(int col) const;
  std::int64_t i64(int col) const;
  double f64(int col) const;  // NULL reads as NaN
  std::string text(int col) const;
  std::string blob(int col) const;
  std::optional<double> opt_f64(int col) const;

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* st_ = nullptr;
  std::string sql_;
};

// BEGIN IMMEDIATE ... COMMIT; rolls back when destroyed without commit().
class Transaction {
 public:
  explicit Transaction(Database& db);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

// Read snapshot: BEGIN (deferred) ... COMMIT; several SELECTs see one consistent state.
class ReadTransaction {
 public:
  explicit ReadTransaction(Database& db);
  ReadTransaction(const ReadTransaction&) = delete;
  ReadTransaction& operator=(const ReadTransaction&) = delete;
  ~ReadTransaction();

 private:
  Database& db_;
};

double now_unix_s();  // wall clock, for timestamps stored in the database

}  // namespace soilsweep::db
