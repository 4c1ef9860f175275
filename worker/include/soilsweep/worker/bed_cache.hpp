#pragma once
// A worker's store of prepared beds (bed reuse, docs/DESIGN.md "Bed reuse"): one file per key,
// `<dir>/<key>.bed`, written to a temporary name and renamed (a reader never sees half a file; a
// damaged file fails the engine's hash check and is discarded), least recently used files evicted
// beyond a byte budget. Thread-safe; several workers on one node may share a directory.
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "soilsweep/dem/engine.hpp"

namespace soilsweep::worker {

inline constexpr std::int64_t kDefaultBedCacheMb = 4096;

class BedCache final : public dem::BedStore {
 public:
  // Throws std::runtime_error naming the directory when it cannot be created.
  BedCache(std::string dir, std::int64_t max_bytes);

  bool load(const std::string& key, std::string& bytes) override;
  void store(const std::string& key, const std::string& bytes) override;
  void discard(const std::string& key) override;

  // Keys held now (reported to the scheduler for job placement).
  std::vector<std::string> keys() const;
  const std::string& dir() const { return dir_; }

 private:
  std::string path(const std::string& key) const;
  void evict_locked();

  std::string dir_;
  std::int64_t max_bytes_;
  mutable std::mutex mu_;
};

std::string default_bed_cache_dir();

}  // namespace soilsweep::worker
