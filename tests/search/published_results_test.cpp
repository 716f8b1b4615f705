// The published results (docs/results/) stay reproducible: a fixed sample of the jobs stored in
// the committed databases, run again by this build, gives the numbers those databases hold, bit
// for bit (cost, d, u, pc, every per-group value, and the stored time series). A change that
// moves a trajectory fails here and must bump sim::kSimVersion (and rerun the searches).
//
// The databases are read with plain SQL (tests/support/sql.h), read-only, never through store/:
// a reader bug must not be able to hide a difference.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "search/spec.h"
#include "sim/run.h"
#include "sim/version.h"
#include "sql.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using test::SqlFile;

const std::filesystem::path kResults = std::filesystem::path(SWARMGRID_SOURCE_DIR) / "docs/results";

// The sample, fixed before looking at any stored value: of the N jobs with a result ordered by
// id, the 10 at positions floor(frac(i · g) · N), i = 0 … 9, g = (√5 − 1) / 2 (the golden-ratio
// sequence). Unlike every (N/10)-th job, which in a mixed-radix enumeration lands on the first
// seed and the first value of the inner axes every time, it reaches seeds, bollards and
// off-diagonal cells of every committed database, without choosing jobs by their results.
// Where the verdicts are made, the sample also covers every number they rest on:
//  - a controller comparison (confirmation, generalisation): one job of every controller ×
//    configuration, the one at floor(frac(c · g) · n_c) among the n_c jobs of the c-th cell
//    (so the paper's controller, the denominator of every ratio, and each configuration where
//    an answer fails are rerun, on varying seeds);
//  - a method search with a final race (CMA-ES): one job of every candidate of the race, the
//    same way over its race jobs (the race names the search's answer).
constexpr int64_t kSampleSize = 10;
// Jobs run concurrently: CI has 2 cores.
constexpr int kThreads = 2;

// Which part of a database the sample must reach beyond the golden-ratio jobs.
enum class Coverage { golden, every_cell, final_race };

struct StoredJob {
  int64_t id = 0;
  std::string key;
  uint64_t seed = 0;
  std::vector<double> coordinates;  // a method search's candidate, in space order
  double cost = 0, d = 0, u = 0, pc = 0;
  int64_t steps = 0, sim_version = 0;
  json groups;                              // {"d": [...], "u": [...], "pc": [...]}
  std::vector<std::vector<double>> series;  // t, d, u, pc per row, ascending t
  std::vector<json> series_pc_groups;
};

struct Sample {
  Spec spec;
  std::vector<StoredJob> jobs;
};

// The strategy steps whose pending batch is the final race, as an SQL list.
const char* const kFinalRaceBatches =
    "(SELECT step FROM strategy_states WHERE json_extract(state_json, '$.pending.phase') = "
    "'final race')";

// floor(frac(i · g) · n), the i-th position of the golden-ratio sequence among n.
size_t golden_position(size_t i, size_t n) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  const double x = static_cast<double>(i) * g;
  return static_cast<size_t>((x - std::floor(x)) * static_cast<double>(n));
}

// Store ids of the jobs with a result, by id.
std::vector<int64_t> done_ids(const SqlFile& db, const std::string& where = "1") {
  std::vector<int64_t> ids;
  for (const auto& row :
       db.rows("SELECT j.id FROM jobs j JOIN results r ON r.job_id = j.id WHERE " + where +
               " ORDER BY j.id")) {
    ids.push_back(std::stoll(row[0]));
  }
  return ids;
}

// One job of each group of `rows` (id, group), the c-th group's at golden_position(c, n_c);
// groups in the order their first row comes.
std::vector<int64_t> one_per_group(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<int64_t>> ids;
  for (const auto& row : rows) {
    if (!ids.contains(row[1])) order.push_back(row[1]);
    ids[row[1]].push_back(std::stoll(row[0]));
  }
  std::vector<int64_t> out;
  for (size_t c = 0; c < order.size(); ++c) {
    const std::vector<int64_t>& group = ids[order[c]];
    out.push_back(group[golden_position(c, group.size())]);
  }
  return out;
}

StoredJob read_job(const SqlFile& db, const Spec& spec, int64_t id) {
  const std::string where = " WHERE job_id = " + std::to_string(id);
  const auto text = db.rows(
      "SELECT j.id, j.key, r.groups_json, j.seed FROM jobs j JOIN results r ON r.job_id = j.id "
      "WHERE j.id = " +
      std::to_string(id));
  if (text.empty()) throw std::runtime_error("no job with a result has id " + std::to_string(id));
  StoredJob job;
  job.id = id;
  job.key = text[0][1];
  job.groups = json::parse(text[0][2]);
  job.seed = std::stoull(text[0][3]);
  if (const MethodSearch* search = spec.method_search()) {
    std::string columns;
    for (const SpaceField& f : search->space) {
      columns += (columns.empty() ? "\"" : ", \"") + f.axis.column + "\"";
    }
    job.coordinates = db.reals("SELECT " + columns + " FROM jobs WHERE id = " + text[0][0])[0];
  }
  const auto r = db.reals("SELECT cost, d, u, pc, steps, sim_version FROM results" + where).at(0);
  job.cost = r[0], job.d = r[1], job.u = r[2], job.pc = r[3];
  job.steps = static_cast<int64_t>(r[4]), job.sim_version = static_cast<int64_t>(r[5]);
  job.series = db.reals("SELECT t, d, u, pc FROM series" + where + " ORDER BY t");
  for (const auto& row : db.rows("SELECT pc_groups_json FROM series" + where + " ORDER BY t")) {
    job.series_pc_groups.push_back(json::parse(row[0]));
  }
  return job;
}

Sample read_sample(const std::filesystem::path& path, Coverage coverage) {
  const SqlFile db(path);
  Sample sample;
  sample.spec = parse_spec(json::parse(db.rows("SELECT spec_json FROM searches")[0][0]));
  const std::vector<int64_t> done = done_ids(db);
  std::vector<int64_t> ids;
  for (size_t i = 0; i < static_cast<size_t>(kSampleSize); ++i) {
    ids.push_back(done.at(golden_position(i, done.size())));
  }
  if (coverage == Coverage::every_cell) {
    // A cell: the job's values on every axis but the seed.
    std::string cell;
    for (const AxisField* f : sample.spec.fields()) {
      cell += (cell.empty() ? "" : " || ',' || ") + std::string("j.\"") + f->column + "\"";
    }
    const auto rows = db.rows("SELECT j.id, " + cell +
                              " FROM jobs j JOIN results r ON r.job_id = j.id ORDER BY j.id");
    const std::vector<int64_t> cells = one_per_group(rows);
    ids.insert(ids.end(), cells.begin(), cells.end());
  }
  if (coverage == Coverage::final_race) {
    // The batches whose phase is the final race, from the strategy state that proposed them.
    const auto rows = db.rows(
        "SELECT j.id, j.candidate FROM jobs j JOIN results r ON r.job_id = j.id WHERE j.batch IN " +
        std::string(kFinalRaceBatches) + " ORDER BY j.id");
    const std::vector<int64_t> racers = one_per_group(rows);
    ids.insert(ids.end(), racers.begin(), racers.end());
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (int64_t id : ids) sample.jobs.push_back(read_job(db, sample.spec, id));
  return sample;
}

// The job behind a stored row: a grid's by its key; a method search's (which enumerates none)
// from its candidate's stored coordinates, as the coordinator makes it. Unset when no job of
// the stored spec has this key.
std::optional<Job> stored_job(const Sample& sample, const std::map<std::string, Job>& by_key,
                              const StoredJob& s) {
  if (sample.spec.method_search() != nullptr) {
    Job job{s.id, {}, s.seed};
    for (double x : s.coordinates) job.values.push_back(Value::of(Decimal::from_double(x)));
    return job;
  }
  const auto it = by_key.find(s.key);
  if (it == by_key.end()) return std::nullopt;
  return it->second;
}

// Runs every sampled job of `sample` on kThreads threads; results in sample order.
std::vector<sim::RunResult> rerun(const Sample& sample) {
  std::map<std::string, Job> by_key;
  for (const Job& job : enumerate_jobs(sample.spec)) by_key[job_key(sample.spec, job)] = job;
  std::vector<sim::RunResult> results(sample.jobs.size());
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i = next++; i < sample.jobs.size(); i = next++) {
      const std::optional<Job> job = stored_job(sample, by_key, sample.jobs[i]);
      if (!job) continue;  // reported by the caller (steps stay 0)
      sim::RunOptions options;
      options.series_every = sample.spec.series_every;
      results[i] = sim::run(job_scenario(sample.spec, *job), job->seed, options);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) threads.emplace_back(work);
  for (std::thread& t : threads) t.join();
  return results;
}

// EXPECT_EQ on doubles is exact; %a shows a difference in the last bit.
void expect_same(const std::vector<double>& ours, const json& stored, const char* what) {
  const auto theirs = stored.get<std::vector<double>>();
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  for (size_t g = 0; g < ours.size(); ++g) {
    EXPECT_EQ(ours[g], theirs[g]) << what << "[" << g << "] " << std::hexfloat << ours[g]
                                  << " stored " << theirs[g];
  }
}

void check_database(const char* file, bool has_series, Coverage coverage = Coverage::golden) {
  ASSERT_EQ(sim::kSimVersion, 1) << "a new sim_version: rerun the searches in docs/results";
  const Sample sample = read_sample(kResults / file, coverage);
  ASSERT_GE(static_cast<int64_t>(sample.jobs.size()), kSampleSize);
  // What the sample reaches, counted from the sampled jobs themselves.
  const SqlFile db(kResults / file);
  if (coverage == Coverage::every_cell) {
    // Every controller × configuration of the database: a job's key without its seed.
    std::set<std::string> reached;
    for (const StoredJob& s : sample.jobs) reached.insert(s.key.substr(0, s.key.rfind(";seed=")));
    std::string cell;
    for (const AxisField* f : sample.spec.fields()) {
      cell += std::string(cell.empty() ? "" : ", ") + "\"" + f->column + "\"";
    }
    EXPECT_EQ(static_cast<int64_t>(reached.size()),
              db.scalar("SELECT count(*) FROM (SELECT DISTINCT " + cell + " FROM jobs)"))
        << file << ": a controller × configuration is not rerun";
  }
  if (coverage == Coverage::final_race) {
    // Every candidate of the final race, on a job of the race.
    std::set<int64_t> reached;
    for (const StoredJob& s : sample.jobs) {
      const int64_t c = db.scalar("SELECT candidate FROM jobs WHERE id = " + std::to_string(s.id) +
                                  " AND batch IN " + kFinalRaceBatches);
      if (c >= 0) reached.insert(c);
    }
    const int64_t racers = db.scalar("SELECT count(DISTINCT candidate) FROM jobs WHERE batch IN " +
                                     std::string(kFinalRaceBatches));
    EXPECT_GE(racers, 2) << file << " has no final race";
    EXPECT_EQ(static_cast<int64_t>(reached.size()), racers)
        << file << ": a candidate of the final race is not rerun";
  }
  std::cout << "  " << file << ": " << sample.jobs.size() << " jobs rerun" << std::endl;
  const std::vector<sim::RunResult> results = rerun(sample);
  for (size_t i = 0; i < sample.jobs.size(); ++i) {
    const StoredJob& s = sample.jobs[i];
    const sim::RunResult& r = results[i];
    SCOPED_TRACE(std::string(file) + " job " + std::to_string(s.id) + " " + s.key);
    ASSERT_EQ(s.sim_version, sim::kSimVersion);
    ASSERT_GT(r.steps, 0) << "the stored spec has no job with this key";
    EXPECT_EQ(r.steps, s.steps);
    EXPECT_EQ(r.cost, s.cost) << std::hexfloat << r.cost << " stored " << s.cost;
    EXPECT_EQ(r.final.d, s.d) << std::hexfloat << r.final.d << " stored " << s.d;
    EXPECT_EQ(r.final.u, s.u) << std::hexfloat << r.final.u << " stored " << s.u;
    EXPECT_EQ(r.final.pc, s.pc) << std::hexfloat << r.final.pc << " stored " << s.pc;
    expect_same(r.final.d_groups, s.groups.at("d"), "d_groups");
    expect_same(r.final.u_groups, s.groups.at("u"), "u_groups");
    expect_same(r.final.pc_groups, s.groups.at("pc"), "pc_groups");
    if (!has_series) {
      EXPECT_TRUE(s.series.empty());
      continue;
    }
    ASSERT_FALSE(s.series.empty()) << "a validation job without its stored series";
    ASSERT_EQ(r.series.size(), s.series.size());
    for (size_t k = 0; k < r.series.size(); ++k) {
      SCOPED_TRACE("series row " + std::to_string(k));
      const sim::SeriesRow& row = r.series[k];
      EXPECT_EQ(row.t, s.series[k][0]);
      EXPECT_EQ(row.d, s.series[k][1]) << std::hexfloat << row.d << " stored " << s.series[k][1];
      EXPECT_EQ(row.u, s.series[k][2]) << std::hexfloat << row.u << " stored " << s.series[k][2];
      EXPECT_EQ(row.pc, s.series[k][3]) << std::hexfloat << row.pc << " stored " << s.series[k][3];
      expect_same(row.pc_groups, s.series_pc_groups[k], "series pc_groups");
    }
  }
}

TEST(PublishedResults, PaperGridSampleReproducesBitForBit) {
  check_database("paper-grid.db", false);
}

TEST(PublishedResults, PaperValidationSampleReproducesBitForBit) {
  check_database("paper-validation.db", true);
}

// The six-parameter study (docs/results/controller-6d): its method searches, whose jobs come
// from the strategy's stored candidates, and the confirmation and generalisation grids.
TEST(PublishedResults, HeadlineSearchSampleReproducesBitForBit) {
  check_database("controller-6d/headline-cmaes.db", false, Coverage::final_race);
}

TEST(PublishedResults, ComparisonSearchSamplesReproduceBitForBit) {
  check_database("controller-6d/compare-cmaes.db", false, Coverage::final_race);
  check_database("controller-6d/compare-race.db", false);
  check_database("controller-6d/compare-random.db", false);
}

TEST(PublishedResults, ConfirmationSampleReproducesBitForBit) {
  check_database("controller-6d/confirmation.db", true, Coverage::every_cell);
}

TEST(PublishedResults, GeneralisationSampleReproducesBitForBit) {
  check_database("controller-6d/generalisation.db", true, Coverage::every_cell);
}

TEST(PublishedResults, FollowUpGeneralisationSampleReproducesBitForBit) {
  check_database("controller-6d/generalisation-r.db", true, Coverage::every_cell);
}

}  // namespace
}  // namespace swarmgrid
