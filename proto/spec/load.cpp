// Loading specs from files: protobuf text format or JSON, with errors naming file, line and column.
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "soilsweep/spec/spec.hpp"

namespace soilsweep::spec {
namespace fs = std::filesystem;
namespace pb = google::protobuf;

namespace {

class FirstError : public pb::io::ErrorCollector {
 public:
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    if (msg_.empty()) msg_ = "line " + std::to_string(line + 1) + ", column " + std::to_string(column + 1) + ": " + message;
  }
  void AddWarning(int, pb::io::ColumnNumber, const std::string&) override {}
  const std::string& message() const { return msg_; }

 private:
  std::string msg_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SpecError(path + ": cannot open file (expected a readable SimSpec/SweepSpec file)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string exe_dir() {
  char buf[PATH_MAX];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  buf[n] = 0;
  return fs::path(buf).parent_path().string();
}

}  // namespace

std::string presets_dir() {
  if (const char* env = std::getenv("SOILSWEEP_PRESETS"); env && *env) return env;
  const std::string exe = exe_dir();
  if (!exe.empty()) {
    fs::path installed = fs::path(exe) / ".." / "share" / "soilsweep" / "presets";
    if (fs::is_directory(installed)) return fs::canonical(installed).string();
  }
  return std::string(SOILSWEEP_SOURCE_DIR) + "/presets";
}

void load_message_file(const std::string& path, pb::Message& msg) {
  const std::string text = read_file(path);
  msg.Clear();
  if (ends_with(path, ".json")) {
    pb::util::JsonParseOptions opt;
    opt.ignore_unknown_fields = false;
    auto st = pb::util::JsonStringToMessage(text, &msg, opt);
    if (!st.ok()) throw SpecError(path + ": invalid JSON " + msg.GetTypeName() + ": " + std::string(st.message()));
    return;
  }
  pb::TextFormat::Parser parser;
  FirstError errors;
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(text, &msg)) {
    throw SpecError(path + ": " + errors.message() + " (expected protobuf text format of " + msg.GetTypeName() + ")");
  }
}

v1::SimSpec load_sim_spec(const std::string& preset_or_path) {
  v1::SimSpec spec;
  const bool looks_like_path = preset_or_path.find('/') != std::string::npos ||
                               preset_or_path.find('.') != std::string::npos;
  if (looks_like_path || fs::exists(preset_or_path)) {
    load_message_file(preset_or_path, spec);
    return spec;
  }
  const std::string file = presets_dir() + "/" + preset_or_path + ".textproto";
  if (!fs::exists(file)) {
    std::string known;
    if (fs::is_directory(presets_dir()))
      for (const auto& e : fs::directory_iterator(presets_dir()))
        if (e.path().extension() == ".textproto") known += (known.empty() ? "" : ", ") + e.path().stem().string();
    throw SpecError("preset '" + preset_or_path + "': not found in " + presets_dir() + " (known presets: " + known + ")");
  }
  load_message_file(file, spec);
  return spec;
}

v1::SweepSpec load_sweep_spec(const std::string& path) {
  v1::SweepSpec sweep;
  load_message_file(path, sweep);
  return sweep;
}

std::string to_text(const pb::Message& msg) {
  std::string out;
  pb::TextFormat::PrintToString(msg, &out);
  return out;
}

}  // namespace soilsweep::spec
