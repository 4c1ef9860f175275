#include "soilsweep/worker/bed_cache.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

namespace soilsweep::worker {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSuffix = ".bed";

bool valid_key(const std::string& k) {
  return !k.empty() && k.size() <= 128 &&
         std::all_of(k.begin(), k.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-'; });
}

}  // namespace

std::string default_bed_cache_dir() {
  const char* t = std::getenv("TMPDIR");
  return (fs::path(t && *t ? t : "/tmp") / ("soilsweep-beds-" + std::to_string(::getuid()))).string();
}

BedCache::BedCache(std::string dir, std::int64_t max_bytes) : dir_(std::move(dir)), max_bytes_(max_bytes) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--bed-cache " + dir_ + ": " + ec.message());
}

std::string BedCache::path(const std::string& key) const { return (fs::path(dir_) / (key + kSuffix)).string(); }

bool BedCache::load(const std::string& key, std::string& bytes) {
  if (!valid_key(key)) return false;
  std::lock_guard<std::mutex> lk(mu_);
  std::ifstream f(path(key), std::ios::binary);
  if (!f) return false;
  bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (f.bad()) return false;
  std::error_code ec;
  fs::last_write_time(path(key), fs::file_time_type::clock::now(), ec);  // recently used
  return true;
}

void BedCache::store(const std::string& key, const std::string& bytes) {
  if (!valid_key(key) || max_bytes_ <= 0) return;
  static std::atomic<unsigned> counter{0};
  const std::string tmp = path(key) + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  std::lock_guard<std::mutex> lk(mu_);
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      spdlog::warn("bed cache: cannot write {} ({} bytes); the bed is not kept", tmp, bytes.size());
      return;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path(key), ec);
  if (ec) {
    spdlog::warn("bed cache: cannot rename {}: {}", tmp, ec.message());
    fs::remove(tmp, ec);
    return;
  }
  spdlog::info("bed cache: kept {} ({:.1f} MB)", key.substr(0, 12), static_cast<double>(bytes.size()) / 1e6);
  evict_locked();
}

void BedCache::discard(const std::string& key) {
  if (!valid_key(key)) return;
  std::lock_guard<std::mutex> lk(mu_);
  std::error_code ec;
  fs::remove(path(key), ec);
}

std::vector<std::string> BedCache::keys() const {
  std::lock_guard<std::mutex> lk(mu_);
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    const std::size_t n = std::char_traits<char>::length(kSuffix);
    if (name.size() > n && name.compare(name.size() - n, n, kSuffix) == 0) out.push_back(name.substr(0, name.size() - n));
  }
  std::sort(out.begin(), out.end());
  return out;
}

void BedCache::evict_locked() {
  struct F {
    fs::path p;
    fs::file_time_type t;
    std::uintmax_t size;
  };
  std::vector<F> files;
  std::uintmax_t total = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    if (e.path().extension() != kSuffix) continue;
    std::error_code e2;
    const auto sz = e.file_size(e2);
    const auto t = e.last_write_time(e2);
    if (e2) continue;
    files.push_back({e.path(), t, sz});
    total += sz;
  }
  std::sort(files.begin(), files.end(), [](const F& a, const F& b) { return a.t < b.t; });
  for (std::size_t i = 0; i + 1 < files.size() && total > static_cast<std::uintmax_t>(max_bytes_); ++i) {
    fs::remove(files[i].p, ec);
    total -= files[i].size;
    spdlog::info("bed cache: evicted {} (least recently used)", files[i].p.filename().string());
  }
}

}  // namespace soilsweep::worker
