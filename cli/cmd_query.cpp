// soilsweep query --db FILE [filters] [--json|--csv]
// Reads the soil-response database read-only (works while a sweep writes to it).
#include <memory>
#include <optional>

#include "commands.hpp"
#include "result_format.hpp"
#include "service_common.hpp"
#include "soilsweep/db/database.hpp"

namespace soilsweep::cli {
namespace {
struct QueryArgs {
  std::string db;
  std::optional<double> n_min, n_max, k_min, k_max, por_min, por_max, friction, pull_off, precomp, diameter;
  std::string sweep;
  bool json = false, csv = false;
};
}  // namespace

void register_query(CLI::App& app) {
  auto a = std::make_shared<QueryArgs>();
  auto* cmd = app.add_subcommand("query", "List stored results (k in kN/m^(n+2), n, porosity) matching filters");
  cmd->add_option("--db", a->db, "SQLite soil-response database")->required();
  cmd->add_option("--n-min", a->n_min, "Sinkage exponent n >= this");
  cmd->add_option("--n-max", a->n_max, "Sinkage exponent n <= this");
  cmd->add_option("--k-min", a->k_min, "k >= this, kN/m^(n+2)");
  cmd->add_option("--k-max", a->k_max, "k <= this, kN/m^(n+2)");
  cmd->add_option("--porosity-min", a->por_min, "Porosity >= this");
  cmd->add_option("--porosity-max", a->por_max, "Porosity <= this");
  cmd->add_option("--friction", a->friction, "Static friction equal to this");
  cmd->add_option("--pull-off", a->pull_off, "Constant pull-off force equal to this, N");
  cmd->add_option("--precompression", a->precomp, "Pre-compression equal to this, m");
  cmd->add_option("--diameter", a->diameter, "Plate diameter equal to this, m");
  cmd->add_option("--sweep", a->sweep, "Only jobs of this sweep");
  auto* j = cmd->add_flag("--json", a->json, "One JSON object per result and line");
  auto* c = cmd->add_flag("--csv", a->csv, "CSV with a header line");
  j->excludes(c);
  cmd->callback([a] {
    db::ResultFilter f;
    f.n_min = a->n_min;
    f.n_max = a->n_max;
    if (a->k_min) f.k_min_si = *a->k_min / service::kPerKilo;
    if (a->k_max) f.k_max_si = *a->k_max / service::kPerKilo;
    f.porosity_min = a->por_min;
    f.porosity_max = a->por_max;
    f.friction = a->friction;
    f.pull_off_force_n = a->pull_off;
    f.precompression_m = a->precomp;
    f.diameter_m = a->diameter;
    f.sweep = a->sweep;
    std::vector<db::ResultView> rows;
    try {
      auto d = db::Database::open(a->db, {db::OpenMode::ReadOnly});
      rows = db::query_results(d, f);
    } catch (const db::Error& e) {
      throw ExitCode{fail("--db " + a->db + ": " + e.what())};
    }
    if (a->json) {
      for (const auto& r : rows) std::printf("%s\n", service::result_json(r).dump().c_str());
    } else if (a->csv) {
      std::printf("%s\n", service::result_csv_header());
      for (const auto& r : rows) std::printf("%s\n", service::result_csv(r).c_str());
    } else {
      std::printf("%s\n", service::result_table_header());
      for (const auto& r : rows) std::printf("%s\n", service::result_table_row(r).c_str());
      std::printf("%zu result(s)\n", rows.size());
    }
  });
}

}  // namespace soilsweep::cli
