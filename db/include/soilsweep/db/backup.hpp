#pragma once
// A consistent copy of a database file through SQLite's online backup API, safe while a scheduler
// writes to it (`soilsweep backup`).
#include <string>

namespace soilsweep::db {

struct BackupOptions {
  int busy_timeout_ms = 10000;  // how long to wait for a lock (also bounds the retries of the copy)
};

struct BackupStats {
  int pages = 0;        // pages copied
  double seconds = 0;   // from the start of the copy to the rename over `dst`
};

// Copies `src` to `dst` as one read transaction (one snapshot; a scheduler's commits cannot restart
// it), into a temporary file next to `dst` that is checked (PRAGMA quick_check), switched to a
// self-contained rollback journal (no -wal/-shm beside it) and renamed over `dst`. Throws db::Error
// with a one-line message naming the file when `src` is not a regular file, `dst` is `src`, or a
// step fails; the temporary file is removed then and `dst` is left as it was.
BackupStats backup(const std::string& src, const std::string& dst, const BackupOptions& opt = {});

}  // namespace soilsweep::db
