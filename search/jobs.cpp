// Jobs: enumeration, identity (job_key), the scenario of a job, and whether a stored search
// can be resumed or extended with a given spec.

#include <algorithm>
#include <set>
#include <stdexcept>

#include "common/overloaded.h"
#include "search/scenario_json.h"
#include "search/spec.h"
#include "search/spec_parse.h"
#include "strategy/strategy.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

}  // namespace

// ---- Jobs -------------------------------------------------------------------------------

Job job_at(const Spec& spec, int64_t index) {
  if (index < 0 || index >= spec.jobs()) {
    throw std::out_of_range("job index " + std::to_string(index) + " is outside 0.." +
                            std::to_string(spec.jobs() - 1));
  }
  const GridSearch& grid = *spec.grid();  // jobs() is 0 for any other kind
  Job job;
  job.index = index;
  const auto nseeds = static_cast<int64_t>(grid.seeds.size());
  job.seed = grid.seeds[static_cast<size_t>(index % nseeds)];
  int64_t rest = index / nseeds;
  std::vector<size_t> position(grid.axes.size());
  for (size_t a = grid.axes.size(); a-- > 0;) {
    const auto n = static_cast<int64_t>(grid.axes[a].size());
    position[a] = static_cast<size_t>(rest % n);
    rest /= n;
  }
  for (size_t a = 0; a < grid.axes.size(); ++a) {
    for (const AxisField& f : grid.axes[a].fields) job.values.push_back(f.values[position[a]]);
  }
  return job;
}

std::vector<Job> enumerate_jobs(const Spec& spec) {
  std::vector<Job> out;
  const int64_t n = spec.jobs();
  out.reserve(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) out.push_back(job_at(spec, i));
  return out;
}

strategy::Box search_box(const MethodSearch& search) {
  strategy::Box box;
  for (const SpaceField& f : search.space) {
    box.lo.push_back(f.min);
    box.hi.push_back(f.max);
  }
  box.decimals = kSpaceDecimals;
  return box;
}

std::string job_key(const Spec& spec, std::span<const Value> values, uint64_t seed) {
  std::string key;
  const auto fields = spec.fields();
  for (size_t i = 0; i < fields.size() && i < values.size(); ++i) {
    key += fields[i]->field + "=" + values[i].str() + ";";
  }
  return key + "seed=" + std::to_string(seed);
}

std::string method_job_key(const Spec& spec, int64_t candidate, const Job& job) {
  return "candidate=" + std::to_string(candidate) + ";" + job_key(spec, job);
}

sim::Scenario job_scenario(const Spec& spec, std::span<const Value> values) {
  const auto fields = spec.fields();
  if (values.size() != fields.size()) {
    throw std::invalid_argument("a job of spec " + spec.name + " needs " +
                                std::to_string(fields.size()) + " axis values, not " +
                                std::to_string(values.size()) + ".");
  }
  json overrides = json::object();
  for (size_t i = 0; i < fields.size(); ++i) {
    set_scenario_field(overrides, fields[i]->field, values[i].to_json(fields[i]->kind));
  }
  return scenario_from_json(overrides, spec.base);
}

nlohmann::json job_scenario_json(const Spec& spec, std::span<const Value> values) {
  return scenario_to_json(job_scenario(spec, values));
}

// ---- Resume / extend ----------------------------------------------------------------------

std::string spec_change_error(const Spec& stored, const Spec& given) {
  if (stored.name != given.name) {
    return "the search name differs (stored \"" + stored.name + "\", given \"" + given.name +
           "\").";
  }
  if (stored.kind.index() != given.kind.index()) {
    return "the stored search is " + kind_text(stored) + " and the given spec " + kind_text(given) +
           ".";
  }
  return std::visit(
      overloaded{
          [&](const GridSearch&) { return spec_detail::grid_change_error(stored, given); },
          [&](const MethodSearch&) { return spec_detail::method_change_error(stored, given); }},
      stored.kind);
}

bool spec_extends(const Spec& stored, const Spec& given) {
  if (!spec_change_error(stored, given).empty()) return false;
  const GridSearch* s = stored.grid();
  return s != nullptr && spec_detail::grid_extends(*s, *given.grid());
}

std::string kind_text(const Spec& spec) {
  return std::visit(overloaded{[](const GridSearch&) { return std::string("a grid"); },
                               [](const MethodSearch&) { return std::string("a method search"); }},
                    spec.kind);
}

}  // namespace swarmgrid
