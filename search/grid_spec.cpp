// A grid search's own part of the spec: its axes and seeds (read with the shared axis reader of
// search/spec_reader.cpp), its canonical JSON, and its resume rule: a stored grid may gain axis
// values and seeds, and nothing else may change.

#include <limits>
#include <set>

#include "common/text.h"
#include "search/scenario_json.h"
#include "search/spec.h"
#include "search/spec_parse.h"

namespace swarmgrid::spec_detail {
namespace {

using nlohmann::json;

constexpr int64_t kMaxJobs = 100'000'000;
constexpr int64_t kMaxSeeds = 1'000'000;

// "seeds": N means 1..N; a list gives distinct seeds below 2^63 (the store keeps int64).
std::vector<uint64_t> parse_seeds(const json& j) {
  if (!j.contains("seeds"))
    fail("spec key seeds is missing (a count N for seeds 1..N, or a list).");
  const json& seeds = j["seeds"];
  std::vector<uint64_t> out;
  if (seeds.is_number_integer()) {
    const int64_t n = seeds.get<int64_t>();
    if (n < 1 || n > kMaxSeeds) {
      fail("spec key seeds must be a count from 1 to 1000000, not " + seeds.dump() + ".");
    }
    for (int64_t s = 1; s <= n; ++s) out.push_back(static_cast<uint64_t>(s));
    return out;
  }
  if (!seeds.is_array()) {
    fail("spec key seeds must be a count or a list of seeds, not " + describe(seeds) + ".");
  }
  if (seeds.empty()) fail("spec key seeds must not be an empty list.");
  if (static_cast<int64_t>(seeds.size()) > kMaxSeeds)
    fail("spec key seeds lists more than 1000000 seeds.");
  std::set<uint64_t> seen;
  for (size_t i = 0; i < seeds.size(); ++i) {
    if (!seeds[i].is_number_integer() ||
        (!seeds[i].is_number_unsigned() && seeds[i].get<int64_t>() < 0)) {
      fail("spec key seeds[" + std::to_string(i) + "] must be a whole number ≥ 0, not " +
           describe(seeds[i]) + ".");
    }
    const auto s = seeds[i].get<uint64_t>();
    if (s > static_cast<uint64_t>(std::numeric_limits<int64_t>::max())) {
      fail("spec key seeds[" + std::to_string(i) + "] must be below 2^63.");
    }
    if (!seen.insert(s).second) fail("spec key seeds lists seed " + std::to_string(s) + " twice.");
    out.push_back(s);
  }
  return out;
}

// At most kMaxJobs jobs, counted without overflow.
void check_job_count(const GridSearch& grid) {
  int64_t total = static_cast<int64_t>(grid.seeds.size());
  for (const Axis& a : grid.axes) {
    if (total > kMaxJobs / static_cast<int64_t>(a.size())) {
      fail("spec key axes makes more than 100000000 jobs.");
    }
    total *= static_cast<int64_t>(a.size());
  }
  if (total > kMaxJobs) fail("spec key axes makes more than 100000000 jobs.");
}

// Every position of an axis as the tuple of its fields' values.
std::vector<std::vector<Value>> tuples(const Axis& axis) {
  std::vector<std::vector<Value>> out;
  for (size_t i = 0; i < axis.size(); ++i) out.push_back(axis.values_at(i));
  return out;
}

}  // namespace

GridSearch parse_grid_search(const json& j, std::vector<Axis> axes) {
  GridSearch grid;
  grid.axes = std::move(axes);
  grid.seeds = parse_seeds(j);
  check_job_count(grid);
  return grid;
}

void write_grid_search(const GridSearch& grid, json& j) {
  j["axes"] = axes_json(grid.axes);
  bool contiguous = true;
  for (size_t i = 0; i < grid.seeds.size(); ++i) contiguous = contiguous && grid.seeds[i] == i + 1;
  if (contiguous) {
    j["seeds"] = grid.seeds.size();
  } else {
    j["seeds"] = grid.seeds;
  }
}

std::string grid_change_error(const Spec& stored, const Spec& given) {
  const std::vector<Axis>& sa = stored.grid()->axes;
  const std::vector<Axis>& ga = given.grid()->axes;
  // Base scenario: fields swept by the axes are overridden in every job, so only the others
  // must agree.
  std::set<std::string> swept;
  for (const AxisField* f : stored.fields()) swept.insert(f->field);
  json a = scenario_to_json(stored.base), b = scenario_to_json(given.base);
  for (const auto& [key, value] : a.items()) {
    if (value.is_object()) {
      for (const auto& [sub, v] : value.items()) {
        if (!swept.count(key + "." + sub) && b[key][sub] != v) {
          return "scenario key " + key + "." + sub + " differs (stored " + v.dump() + ", given " +
                 b[key][sub].dump() + ").";
        }
      }
    } else if (!swept.count(key) && b[key] != value) {
      return "scenario key " + key + " differs (stored " + value.dump() + ", given " +
             b[key].dump() + ").";
    }
  }
  if (stored.series_every != given.series_every) {
    return "series_every differs (stored " + Decimal::from_double(stored.series_every).str() +
           ", given " + Decimal::from_double(given.series_every).str() + ").";
  }
  if (sa.size() != ga.size()) {
    return "the stored search has " + std::to_string(sa.size()) + " axes and the given spec " +
           std::to_string(ga.size()) + ".";
  }
  for (size_t i = 0; i < sa.size(); ++i) {
    const std::string fs = sa[i].field_names(), fg = ga[i].field_names();
    if (fs != fg) {
      return "axis " + std::to_string(i + 1) + " sweeps " + fs + " in the stored search but " + fg +
             " in the given spec.";
    }
    for (size_t k = 0; k < sa[i].fields.size(); ++k) {
      if (sa[i].fields[k].column != ga[i].fields[k].column) {
        return "axis " + fs + " has column " + sa[i].fields[k].column +
               " in the stored search but " + ga[i].fields[k].column + " in the given spec.";
      }
    }
    const auto ts = tuples(sa[i]), tg_list = tuples(ga[i]);
    const std::set<std::vector<Value>> tg(tg_list.begin(), tg_list.end());
    for (const auto& t : ts) {
      if (!tg.count(t)) {
        return "axis " + fs + " drops value " + tuple_text(t) +
               " of the stored search (a spec may only add values or seeds).";
      }
    }
  }
  const std::set<uint64_t> given_seeds(given.grid()->seeds.begin(), given.grid()->seeds.end());
  for (uint64_t s : stored.grid()->seeds) {
    if (!given_seeds.count(s)) {
      return "the given spec drops seed " + std::to_string(s) +
             " of the stored search (a spec may only add values or seeds).";
    }
  }
  return {};
}

bool grid_extends(const GridSearch& stored, const GridSearch& given) {
  if (given.seeds.size() != stored.seeds.size()) return true;
  for (size_t i = 0; i < stored.axes.size(); ++i) {
    if (given.axes[i].size() != stored.axes[i].size()) return true;
  }
  return false;
}

}  // namespace swarmgrid::spec_detail
