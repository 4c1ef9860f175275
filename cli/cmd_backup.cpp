// soilsweep backup --db FILE --out FILE: a consistent copy of the database through SQLite's online
// backup API, safe while a scheduler writes to it. The copy itself is db::backup (db/backup.hpp: one
// read transaction, checked, self-contained, renamed over --out); this file checks the arguments and
// prints the result.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/db/backup.hpp"
#include "soilsweep/db/database.hpp"

namespace soilsweep::cli {

namespace {
struct BackupArgs {
  std::string db;
  std::string out;
  int busy_timeout_ms = 10000;
};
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
    db::BackupStats st;
    try {
      st = db::backup(args->db, args->out, {.busy_timeout_ms = args->busy_timeout_ms});
    } catch (const db::Error& e) {
      throw ExitCode{fail(e.what())};
    }
    std::printf("backup of %s: %d pages (%.1f MB) written to %s in %.2f s, integrity ok\n", args->db.c_str(), st.pages,
                static_cast<double>(fs::file_size(args->out, ec)) / 1e6, args->out.c_str(), st.seconds);
  });
}

}  // namespace soilsweep::cli
