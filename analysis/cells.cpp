#include "analysis/cells.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace swarmgrid {
namespace {

using nlohmann::json;

// One table row from the results of one cell.
std::vector<json> cell_row(const std::vector<const AxisField*>& fields,
                           const std::vector<Value>& values, const std::vector<double>& costs,
                           const std::vector<double>& pcs) {
  const auto n = static_cast<double>(costs.size());
  double sum = 0, sum_pc = 0, lo = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < costs.size(); ++i) {
    sum += costs[i];
    sum_pc += pcs[i];
    lo = std::min(lo, costs[i]);
  }
  const double mean = sum / n;
  std::vector<json> row;
  for (size_t i = 0; i < fields.size(); ++i) row.push_back(values[i].to_json(fields[i]->kind));
  row.emplace_back(static_cast<int64_t>(costs.size()));
  row.emplace_back(mean);
  if (costs.size() > 1) {
    double ss = 0;
    for (double c : costs) ss += (c - mean) * (c - mean);
    const double sd = std::sqrt(ss / (n - 1));
    row.emplace_back(sd);
    row.emplace_back(sd / std::sqrt(n));
  } else {
    row.emplace_back(nullptr);
    row.emplace_back(nullptr);
  }
  row.emplace_back(lo);
  row.emplace_back(sum_pc / n);
  return row;
}

}  // namespace

Table query_cells(Store& store) {
  return cell_table(store.spec(), store.cell_samples());
}

Table cell_table(const Spec& spec, const std::vector<CellSample>& samples) {
  const auto fields = spec.fields();
  Table table;
  for (const AxisField* f : fields) table.columns.push_back(f->column);
  for (const char* c : {"n", "mean_cost", "std_cost", "sem_cost", "min_cost", "mean_pc"}) {
    table.columns.emplace_back(c);
  }
  // Samples come ordered by their axis values: a cell is a run of equal values.
  std::vector<Value> current;
  std::vector<double> costs, pcs;
  for (const CellSample& s : samples) {
    if (s.values != current) {
      if (!costs.empty()) table.rows.push_back(cell_row(fields, current, costs, pcs));
      costs.clear();
      pcs.clear();
      current = s.values;
    }
    costs.push_back(s.cost);
    pcs.push_back(s.pc);
  }
  if (!costs.empty()) table.rows.push_back(cell_row(fields, current, costs, pcs));
  return table;
}

Table query_jobs(Store& store, bool include_unfinished) {
  return job_table(store.spec(), store.job_results(include_unfinished));
}

Table job_table(const Spec& spec, const std::vector<JobResultRow>& rows) {
  const auto fields = spec.fields();
  Table table;
  table.columns.emplace_back("id");
  for (const AxisField* f : fields) table.columns.push_back(f->column);
  for (const char* c : {"seed", "state", "attempts", "cost", "d", "u", "pc", "groups", "steps",
                        "wall_seconds", "worker", "worker_host", "sim_version", "error"}) {
    table.columns.emplace_back(c);
  }
  for (const JobResultRow& job : rows) {
    std::vector<json> row;
    row.emplace_back(job.id);
    for (size_t i = 0; i < fields.size(); ++i)
      row.push_back(job.values[i].to_json(fields[i]->kind));
    row.emplace_back(job.seed);
    row.emplace_back(job.state);
    row.emplace_back(job.attempts);
    if (const auto& r = job.result) {
      for (double v : {r->cost, r->d, r->u, r->pc}) row.emplace_back(v);
      row.push_back(json::parse(r->groups_json));  // an object in JSON output; text in CSV
      row.emplace_back(r->steps);
      row.emplace_back(r->wall_seconds);
      row.emplace_back(r->worker);
      row.emplace_back(r->worker_host);
      row.emplace_back(r->sim_version);
    } else {
      row.insert(row.end(), 10, json(nullptr));
    }
    row.push_back(job.error ? json(*job.error) : json(nullptr));
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace swarmgrid
