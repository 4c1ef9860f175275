#pragma once
// Finished results on local disk until the scheduler acknowledges them: a scheduler restart between
// "sent" and "stored" loses nothing, and a worker restarted on the same spool re-sends them.
// One file per result, written to a temporary name, fsync'ed and renamed (never seen half written).
#include <cstdint>
#include <string>
#include <vector>

#include "soilsweep/proto/protocol.pb.h"

namespace soilsweep::worker {

class Spool {
 public:
  explicit Spool(std::string dir);  // creates the directory
  const std::string& dir() const { return dir_; }

  std::string save(const v1::WorkerResult& r);  // returns the file path
  void remove(const std::string& job_key, std::uint64_t token);
  // Every complete result file in the directory (unreadable ones are logged and skipped).
  std::vector<v1::WorkerResult> load_all() const;

 private:
  std::string path_of(const std::string& job_key, std::uint64_t token) const;
  std::string dir_;
};

}  // namespace soilsweep::worker
