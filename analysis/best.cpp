#include "analysis/best.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace swarmgrid {
namespace {

using nlohmann::json;

// A candidate (or a grid's cell) and its costs.
struct Entry {
  json candidate, generation, phase;
  std::vector<json> values;
  std::vector<double> costs;
};

std::vector<Entry> method_entries(Store& store) {
  std::vector<Entry> entries;
  for (const CandidateSample& s : store.candidate_samples()) {
    if (entries.empty() || entries.back().candidate != json(s.candidate)) {
      Entry e;
      e.candidate = s.candidate;
      for (const Value& v : s.values) e.values.push_back(v.to_json(FieldKind::real));
      e.generation = s.generation;
      e.phase = s.phase;
      entries.push_back(std::move(e));
    }
    entries.back().costs.push_back(s.cost);
  }
  return entries;
}

std::vector<Entry> grid_entries(Store& store) {
  const auto fields = store.spec().fields();
  std::vector<Entry> entries;
  std::vector<Value> current;
  for (const CellSample& s : store.cell_samples()) {
    if (entries.empty() || s.values != current) {
      Entry e;
      for (size_t i = 0; i < fields.size(); ++i)
        e.values.push_back(s.values[i].to_json(fields[i]->kind));
      entries.push_back(std::move(e));
      current = s.values;
    }
    entries.back().costs.push_back(s.cost);
  }
  return entries;
}

}  // namespace

Table query_best(Store& store, int64_t top, int64_t min_n) {
  Table table;
  table.columns.emplace_back("candidate");
  for (const AxisField* f : store.spec().fields()) table.columns.push_back(f->column);
  for (const char* c :
       {"generation", "phase", "n", "mean_cost", "ln_mean_cost", "sem_cost", "strategy_best"}) {
    table.columns.emplace_back(c);
  }
  const bool method = store.spec().method_search() != nullptr;
  const std::vector<Entry> entries = method ? method_entries(store) : grid_entries(store);
  const std::optional<int64_t> strategy_best = store.strategy_best();
  std::vector<std::pair<double, size_t>> order;
  for (size_t i = 0; i < entries.size(); ++i) {
    const auto& c = entries[i].costs;
    if (static_cast<int64_t>(c.size()) < min_n) continue;
    double sum = 0;
    for (double v : c) sum += v;
    order.emplace_back(sum / static_cast<double>(c.size()), i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [mean, i] : order) {
    if (top > 0 && static_cast<int64_t>(table.rows.size()) >= top) break;
    const Entry& e = entries[i];
    const auto n = static_cast<double>(e.costs.size());
    std::vector<json> row{e.candidate};
    row.insert(row.end(), e.values.begin(), e.values.end());
    row.push_back(e.generation);
    row.push_back(e.phase);
    row.emplace_back(static_cast<int64_t>(e.costs.size()));
    row.emplace_back(mean);
    row.emplace_back(std::log(mean));
    if (e.costs.size() > 1) {
      double ss = 0;
      for (double c : e.costs) ss += (c - mean) * (c - mean);
      row.emplace_back(std::sqrt(ss / (n - 1)) / std::sqrt(n));
    } else {
      row.emplace_back(nullptr);
    }
    const bool is_best = strategy_best && e.candidate == json(*strategy_best);
    row.emplace_back(is_best ? 1 : 0);
    table.rows.push_back(std::move(row));
  }
  return table;
}

std::optional<sim::Controller> method_best_controller(Store& store) {
  const std::optional<int64_t> best = store.strategy_best();
  if (!best) return std::nullopt;
  for (const CandidateSample& s : store.candidate_samples()) {
    if (s.candidate == *best) return job_scenario(store.spec(), s.values).controller;
  }
  return std::nullopt;
}

}  // namespace swarmgrid
