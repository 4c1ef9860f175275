// soilsweep export-soil JOB --db FILE --format liggghts|chrono-scm|csv [--output FILE] [--curves FILE]
// Hands one stored DEM soil to the simulators users run next (docs/export.md): a LIGGGHTS input fragment,
// a Chrono SCM parameter set (JSON) or the spec's parameters as a table. The documents are
// analysis::export_soil's; this file parses the options and prints. The database is opened read-only.
// Errors: one line naming the option, exit 1; usage errors (missing JOB or --db, unknown options) exit 2
// (main.cpp).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "soilsweep/analysis/export_soil.hpp"

namespace soilsweep::cli {
namespace {

struct ExportSoilArgs {
  std::string job, db, format, output, curves;
};

// Writes `text` to `path` (one line naming `option` when it cannot).
void write_text(const std::string& option, const std::string& path, const std::string& text) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw ExitCode{fail(option + " " + path + ": cannot write")};
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) throw ExitCode{fail(option + " " + path + ": write failed")};
}

}  // namespace

void register_export_soil(CLI::App& app) {
  auto a = std::make_shared<ExportSoilArgs>();
  auto* cmd = app.add_subcommand(
      "export-soil",
      "Export one stored DEM soil: a LIGGGHTS input fragment, a Chrono SCM parameter set, or a csv table");
  cmd->add_option("job", a->job, "Job id (as match --json prints it) or job key / key prefix (as query prints it)")
      ->required();
  cmd->add_option("--db", a->db, "SQLite soil-response database (opened read-only)")->required();
  cmd->add_option("--format", a->format,
                  "liggghts (input fragment) | chrono-scm (SCM parameters, JSON) | csv (every spec parameter)")
      ->required();
  cmd->add_option("--output,-o", a->output, "Write the document here instead of stdout");
  cmd->add_option("--curves", a->curves,
                  "chrono-scm: also write the curves its Bekker fit used, as a measured-curve CSV "
                  "(`soilsweep fit FILE --law bekker` gives the same kc, kphi, n)");
  cmd->callback([a] {
    const auto format = analysis::soil_format(a->format);
    if (!format) throw ExitCode{fail("--format " + a->format + ": expected " + analysis::kSoilFormats)};
    if (!a->curves.empty() && *format != analysis::SoilFormat::chrono_scm)
      throw ExitCode{fail("--curves " + a->curves + ": expected only with --format chrono-scm")};
    std::error_code ec;
    if (!std::filesystem::is_regular_file(a->db, ec)) throw ExitCode{fail("--db " + a->db + ": no such database file")};
    auto d = analysis::open_db("--db", a->db, db::OpenMode::ReadOnly);
    if (!d) throw ExitCode{fail(d.error().message, d.error().code)};
    const auto soil = analysis::load_stored_soil(*d, a->job, a->db);
    if (!soil) throw ExitCode{fail(soil.error().message, soil.error().code)};
    const analysis::SoilExport doc = analysis::export_soil(*soil, *format);
    for (const auto& w : doc.warnings) std::fprintf(stderr, "soilsweep: warning: %s\n", w.c_str());
    if (!a->curves.empty())
      write_text("--curves", a->curves, analysis::measured_curves_csv(analysis::soil_curves(*soil)));
    if (a->output.empty()) {
      std::fwrite(doc.text.data(), 1, doc.text.size(), stdout);
    } else {
      write_text("--output", a->output, doc.text);
    }
  });
}

}  // namespace soilsweep::cli
