// soilsweep export --db FILE --format csv|json [--curves] [--output FILE]
// Exports results (and the raw z/p curves) from one consistent snapshot of the database.
#include <fstream>
#include <memory>

#include "commands.hpp"
#include "result_format.hpp"
#include "service_common.hpp"
#include "soilsweep/db/database.hpp"

namespace soilsweep::cli {
namespace {
struct ExportArgs {
  std::string db, format = "json", output, sweep;
  bool curves = false;
};

void write_export(const ExportArgs& a, std::FILE* out) {
  auto d = db::Database::open(a.db, {db::OpenMode::ReadOnly});
  db::ReadTransaction snapshot(d);
  db::ResultFilter f;
  f.sweep = a.sweep;
  const auto rows = db::query_results(d, f);
  if (a.format == "json") {
    analysis::Json all = analysis::Json::array();
    for (const auto& r : rows) {
      analysis::Json o = service::result_json(r);
      analysis::Json& curve = o["curve"] = analysis::Json::array();
      for (const auto& p : db::curve(d, r.job_id))
        curve.push_back({{"t_s", analysis::json_number(p.t_s())}, {"plate_z_m", analysis::json_number(p.plate_z_m())},
                         {"force_n", analysis::json_number(p.force_n())},
                         {"pressure_pa", analysis::json_number(p.pressure_pa())},
                         {"sinkage_m", analysis::json_number(p.sinkage_m())}});
      all.push_back(std::move(o));
    }
    std::fprintf(out, "%s\n", all.dump(2).c_str());
  } else if (a.curves) {
    std::fprintf(out, "job,idx,t_s,plate_z_m,force_n,pressure_pa,sinkage_m\n");
    for (const auto& r : rows) {
      const auto pts = db::curve(d, r.job_id);
      for (size_t k = 0; k < pts.size(); ++k) {
        const auto& p = pts[k];
        auto num = [](double x) { return service::csv_num(x, "null"); };
        std::fprintf(out, "%s,%zu,%s,%s,%s,%s,%s\n", r.job_key.c_str(), k, num(p.t_s()).c_str(), num(p.plate_z_m()).c_str(),
                     num(p.force_n()).c_str(), num(p.pressure_pa()).c_str(), num(p.sinkage_m()).c_str());
      }
    }
  } else {
    std::fprintf(out, "%s\n", service::result_csv_header());
    for (const auto& r : rows) std::fprintf(out, "%s\n", service::result_csv(r).c_str());
  }
}
}  // namespace

void register_export(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand("export", "Export results and raw curves (json: one array with curves; csv: results, or --curves)");
  cmd->add_option("--db", a->db, "SQLite soil-response database")->required();
  cmd->add_option("--format", a->format, "csv or json")->check(CLI::IsMember({"csv", "json"}))->default_val(a->format);
  cmd->add_flag("--curves", a->curves, "csv: the raw curves (one row per trace point) instead of the results");
  cmd->add_option("--sweep", a->sweep, "Only jobs of this sweep");
  cmd->add_option("--output,-o", a->output, "Write here instead of stdout");
  cmd->callback([a] {
    std::FILE* out = stdout;
    if (!a->output.empty()) {
      out = std::fopen(a->output.c_str(), "w");
      if (!out) throw ExitCode{fail("--output " + a->output + ": cannot write")};
    }
    try {
      write_export(*a, out);
    } catch (const db::Error& e) {
      if (out != stdout) std::fclose(out);
      throw ExitCode{fail("--db " + a->db + ": " + e.what())};
    }
    if (out != stdout && std::fclose(out) != 0) throw ExitCode{fail("--output " + a->output + ": write failed")};
  });
}

}  // namespace soilsweep::cli
