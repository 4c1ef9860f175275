#pragma once
// The CURVE options every client-side command shares (worker, submit, status, cancel, health):
// --curve-secret FILE and --curve-server-key FILE, also read from SOILSWEEP_CURVE_SECRET and
// SOILSWEEP_CURVE_SERVER_KEY so a unit file or a pod sets them once. See docs/operations.md.
#include <CLI/CLI.hpp>
#include <string>

#include "common.hpp"
#include "soilsweep/scheduler/curve_keys.hpp"

namespace soilsweep::cli {

inline void add_curve_client_options(CLI::App* cmd, scheduler::curve::ClientKeyFiles& files) {
  cmd->add_option("--curve-secret", files.secret_file,
                  "CURVE key pair of this peer (a .key_secret file from 'soilsweep keygen'); needs --curve-server-key")
      ->envname("SOILSWEEP_CURVE_SECRET");
  cmd->add_option("--curve-server-key", files.server_key_file,
                  "The scheduler's CURVE public key (its .key file); needs --curve-secret")
      ->envname("SOILSWEEP_CURVE_SERVER_KEY");
}

// Loads the keys named on the command line; a bad or missing file is a user error (one line, exit 2).
inline scheduler::curve::ClientKeys load_curve_client_keys(const scheduler::curve::ClientKeyFiles& files) {
  try {
    return scheduler::curve::load_client_keys(files);
  } catch (const scheduler::curve::KeyError& e) {
    throw ExitCode{fail(e.what(), 2)};
  }
}

}  // namespace soilsweep::cli
