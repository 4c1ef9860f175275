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
    std::fprintf(out, "[\n");
    for (size_t i = 0; i < rows.size(); ++i) {
      std::string o = service::result_json(rows[i]);
      o.pop_back();  // reopen the object to add the curve
      o += ", \"curve\": [";
      const auto pts = db::curve(d, rows[i].job_id);
      for (size_t k = 0; k < pts.size(); ++k) {
        const auto& p = pts[k];
        o += (k ? ", " : "") + std::string("{\"t_s\": ") + service::json_num(p.t_s()) +
             ", \"plate_z_m\": " + service::json_num(p.plate_z_m()) + ", \"force_n\": " + service::json_num(p.force_n()) +
             ", \"pressure_pa\": " + service::json_num(p.pressure_pa()) +
             ", \"sinkage_m\": " + service::json_num(p.sinkage_m()) + "}";
      }
      o += "]}";
      std::fprintf(out, "  %s%s\n", o.c_str(), i + 1 < rows.size() ? "," : "");
    }
    std::fprintf(out, "]\n");
  } else if (a.curves) {
    std::fprintf(out, "job,idx,t_s,plate_z_m,force_n,pressure_pa,sinkage_m\n");
    for (const auto& r : rows) {
      const auto pts = db::curve(d, r.job_id);
      for (size_t k = 0; k < pts.size(); ++k) {
        const auto& p = pts[k];
        std::fprintf(out, "%s,%zu,%s,%s,%s,%s,%s\n", r.job_key.c_str(), k, service::json_num(p.t_s()).c_str(),
                     service::json_num(p.plate_z_m()).c_str(), service::json_num(p.force_n()).c_str(),
                     service::json_num(p.pressure_pa()).c_str(), service::json_num(p.sinkage_m()).c_str());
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
