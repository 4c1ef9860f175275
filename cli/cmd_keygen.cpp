// soilsweep keygen PREFIX [--force]: writes a CURVE key pair, PREFIX.key (public, 0644) and
// PREFIX.key_secret (public + secret, 0600), as described in scheduler/curve_keys.hpp.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/scheduler/curve_keys.hpp"

namespace soilsweep::cli {

namespace {
namespace curve = scheduler::curve;

struct KeygenArgs {
  std::string prefix;
  bool force = false;
};

// Writes `text` to `path` with exactly `mode`: into a new temporary file created with that mode (so
// a secret is never readable by others, whatever the umask), then renamed over `path`.
void write_with_mode(const std::string& path, const std::string& text, mode_t mode) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, mode);
  if (fd < 0) throw ExitCode{fail(tmp + ": cannot create: " + std::strerror(errno))};
  const bool ok = ::fchmod(fd, mode) == 0 && ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) &&
                  ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = ok ? errno : err;
    ::unlink(tmp.c_str());
    throw ExitCode{fail(path + ": cannot write: " + std::strerror(e))};
  }
}
}  // namespace

void register_keygen(CLI::App& app) {
  auto args = std::make_shared<KeygenArgs>();
  auto* cmd = app.add_subcommand(
      "keygen", "Write a CURVE key pair: PREFIX.key (public) and PREFIX.key_secret (secret, mode 0600)");
  cmd->add_option("prefix", args->prefix, "Path prefix of the two files, e.g. keys/scheduler")->required();
  cmd->add_flag("--force", args->force, "Overwrite existing key files");
  cmd->callback([args] {
    const std::string pub_path = args->prefix + curve::kPublicSuffix;
    const std::string sec_path = args->prefix + curve::kSecretSuffix;
    if (!args->force) {
      for (const auto& p : {pub_path, sec_path}) {
        if (std::filesystem::exists(p)) throw ExitCode{fail(p + ": exists; pass --force to overwrite it")};
      }
    }
    curve::KeyPair kp;
    try {
      kp = curve::generate_keypair();
    } catch (const curve::KeyError& e) {
      throw ExitCode{fail(e.what())};
    }
    write_with_mode(sec_path, curve::secret_file_text(kp), 0600);
    write_with_mode(pub_path, curve::public_file_text(kp), 0644);
    std::printf("public key %s\n  %s (public: copy into the scheduler's --curve-allow directory, or give to clients "
                "as --curve-server-key)\n  %s (secret, mode 0600: --curve-secret of this peer only)\n",
                kp.public_z85.c_str(), pub_path.c_str(), sec_path.c_str());
  });
}

}  // namespace soilsweep::cli
