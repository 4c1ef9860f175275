#include "soilsweep/worker/spool.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace soilsweep::worker {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSuffix = ".result.pb";

void write_all_fsync(const std::string& path, const std::string& bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(path + ": " + std::strerror(errno));
  size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + off, bytes.size() - off);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      throw std::runtime_error(path + ": " + err);
    }
    off += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw std::runtime_error(path + ": " + std::strerror(errno));
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

}  // namespace

Spool::Spool(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw std::runtime_error("--spool " + dir_ + ": " + ec.message());
}

std::string Spool::path_of(const std::string& job_key, std::uint64_t token) const {
  // Job keys are hex digests; anything else is not used as a file name.
  std::string safe;
  for (char c : job_key) safe += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return (fs::path(dir_) / (safe + "." + std::to_string(token) + kSuffix)).string();
}

std::string Spool::save(const v1::WorkerResult& r) {
  const std::string path = path_of(r.job_key(), r.lease_token());
  const std::string tmp = path + ".tmp";
  write_all_fsync(tmp, r.SerializeAsString());
  fs::rename(tmp, path);
  fsync_dir(dir_);
  return path;
}

void Spool::remove(const std::string& job_key, std::uint64_t token) {
  std::error_code ec;
  fs::remove(path_of(job_key, token), ec);
}

std::vector<v1::WorkerResult> Spool::load_all() const {
  std::vector<v1::WorkerResult> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= std::strlen(kSuffix) || name.compare(name.size() - std::strlen(kSuffix), std::string::npos, kSuffix) != 0)
      continue;
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    v1::WorkerResult r;
    if (!in || !r.ParseFromString(ss.str()) || r.job_key().empty()) {
      spdlog::warn("worker: spool file {} is unreadable; skipped", e.path().string());
      continue;
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace soilsweep::worker
