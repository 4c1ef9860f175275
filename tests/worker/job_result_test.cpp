// The one trace form from the engine to the database: dem::TraceSample becomes the wire form
// v1::TracePoint once (worker::make_job_result), field for field, and the database stores it once
// and gives it back unchanged (the curve rows; the result blob without it).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

#include "soilsweep/db/database.hpp"
#include "soilsweep/db/jobs.hpp"
#include "soilsweep/db/results.hpp"
#include "soilsweep/worker/dem_job.hpp"

namespace soilsweep {
namespace {

dem::Result two_samples() {
  dem::Result r;
  r.trace.push_back({0.25, 0.12, 3.5, 1750.0, 0.0});
  r.trace.push_back({0.5, 0.11, 9.75, 4875.5, 0.0125});
  return r;
}

TEST(JobResult, TraceSamplesBecomeTracePointsFieldForField) {
  // The wire form has exactly the engine's five fields: a field added to one and not the other
  // fails here before it is silently dropped on the way to the database.
  const auto* d = v1::TracePoint::descriptor();
  std::set<std::string> names;
  for (int i = 0; i < d->field_count(); ++i) names.insert(d->field(i)->name());
  EXPECT_EQ(names, (std::set<std::string>{"t_s", "plate_z_m", "force_n", "pressure_pa", "sinkage_m"}));
  static_assert(sizeof(dem::TraceSample) == 5 * sizeof(double), "dem::TraceSample has five doubles");

  const dem::Result r = two_samples();
  const v1::JobResult out = worker::make_job_result("k", r);
  ASSERT_EQ(out.trace_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const auto& s = r.trace[static_cast<std::size_t>(i)];
    const auto& t = out.trace(i);
    EXPECT_EQ(t.t_s(), s.t_s);
    EXPECT_EQ(t.plate_z_m(), s.plate_z_m);
    EXPECT_EQ(t.force_n(), s.force_n);
    EXPECT_EQ(t.pressure_pa(), s.pressure_pa);
    EXPECT_EQ(t.sinkage_m(), s.sinkage_m);
  }
}

TEST(JobResult, TheDatabaseStoresTheTraceOnceAndGivesItBack) {
  const auto path = std::filesystem::temp_directory_path() / ("soilsweep-trace-" + std::to_string(::getpid()) + ".db");
  std::filesystem::remove(path);
  {
    auto d = db::Database::open(path.string(), {db::OpenMode::ReadWrite});
    db::NewJob j;
    j.job_key = "k";
    j.spec_text = "name: \"x\"";
    db::submit_sweep(d, {"s", "", "", ""}, {j}, 1.0);
    auto job = db::find_job(d, "k");
    ASSERT_TRUE(job);
    const v1::JobResult res = worker::make_job_result("k", two_samples());
    db::Transaction tx(d);
    db::insert_result(d, job->id, 1, "w", res, 2.0);
    tx.commit();
    // The blob holds no trace: the curve rows are its one copy.
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(d.handle(), "SELECT result_pb FROM results", -1, &st, nullptr), SQLITE_OK);
    ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
    v1::JobResult blob;
    ASSERT_TRUE(blob.ParseFromArray(sqlite3_column_blob(st, 0), sqlite3_column_bytes(st, 0)));
    sqlite3_finalize(st);
    EXPECT_EQ(blob.trace_size(), 0);
    const auto back = db::stored_result(d, job->id);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->SerializeAsString(), res.SerializeAsString());  // the result as received
    EXPECT_EQ(db::curve(d, job->id).size(), 2u);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace soilsweep
