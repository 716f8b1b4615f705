// Jobs: enumeration, identity (job_key), the scenario of a job, and whether a stored search
// can be resumed or extended with a given spec.

#include <algorithm>
#include <set>
#include <stdexcept>

#include "search/scenario_json.h"
#include "search/spec.h"
#include "strategy/strategy.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

// Every position of an axis as the tuple of its fields' values.
std::vector<std::vector<Value>> tuples(const Axis& axis) {
  std::vector<std::vector<Value>> out;
  for (size_t i = 0; i < axis.size(); ++i) out.push_back(axis.values_at(i));
  return out;
}

}  // namespace

// ---- Jobs -------------------------------------------------------------------------------

Job job_at(const Spec& spec, int64_t index) {
  if (index < 0 || index >= spec.jobs()) {
    throw std::out_of_range("job index " + std::to_string(index) + " is outside 0.." +
                            std::to_string(spec.jobs() - 1));
  }
  Job job;
  job.index = index;
  const auto nseeds = static_cast<int64_t>(spec.seeds.size());
  job.seed = spec.seeds[static_cast<size_t>(index % nseeds)];
  int64_t rest = index / nseeds;
  std::vector<size_t> position(spec.axes.size());
  for (size_t a = spec.axes.size(); a-- > 0;) {
    const auto n = static_cast<int64_t>(spec.axes[a].size());
    position[a] = static_cast<size_t>(rest % n);
    rest /= n;
  }
  for (size_t a = 0; a < spec.axes.size(); ++a) {
    for (const AxisField& f : spec.axes[a].fields) job.values.push_back(f.values[position[a]]);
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

strategy::Box search_box(const Spec& spec) {
  strategy::Box box;
  for (const SpaceField& f : spec.space) {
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
  if (stored.adaptive() != given.adaptive()) {
    return stored.adaptive() ? "the stored search is a method search and the given spec a grid."
                             : "the stored search is a grid and the given spec a method search.";
  }
  if (stored.adaptive()) {
    // A method's decisions depend on everything it was given: nothing may change.
    const json a = spec_to_json(stored), b = spec_to_json(given);
    for (const char* key : {"scenario", "space", "method", "seeds", "series_every"}) {
      const json none;
      const json& x = a.contains(key) ? a[key] : none;
      const json& y = b.contains(key) ? b[key] : none;
      if (x != y) {
        return std::string("spec key ") + key + " differs (stored " + x.dump() + ", given " +
               y.dump() + "); a method search cannot be changed or extended.";
      }
    }
    return {};
  }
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
  if (stored.axes.size() != given.axes.size()) {
    return "the stored search has " + std::to_string(stored.axes.size()) +
           " axes and the given spec " + std::to_string(given.axes.size()) + ".";
  }
  for (size_t i = 0; i < stored.axes.size(); ++i) {
    const std::string fs = stored.axes[i].field_names(), fg = given.axes[i].field_names();
    if (fs != fg) {
      return "axis " + std::to_string(i + 1) + " sweeps " + fs + " in the stored search but " + fg +
             " in the given spec.";
    }
    for (size_t k = 0; k < stored.axes[i].fields.size(); ++k) {
      if (stored.axes[i].fields[k].column != given.axes[i].fields[k].column) {
        return "axis " + fs + " has column " + stored.axes[i].fields[k].column +
               " in the stored search but " + given.axes[i].fields[k].column +
               " in the given spec.";
      }
    }
    const auto ts = tuples(stored.axes[i]), tg_list = tuples(given.axes[i]);
    const std::set<std::vector<Value>> tg(tg_list.begin(), tg_list.end());
    for (const auto& t : ts) {
      if (!tg.count(t)) {
        return "axis " + fs + " drops value " + tuple_text(t) +
               " of the stored search (a spec may only add values or seeds).";
      }
    }
  }
  const std::set<uint64_t> given_seeds(given.seeds.begin(), given.seeds.end());
  for (uint64_t s : stored.seeds) {
    if (!given_seeds.count(s)) {
      return "the given spec drops seed " + std::to_string(s) +
             " of the stored search (a spec may only add values or seeds).";
    }
  }
  return {};
}

bool spec_extends(const Spec& stored, const Spec& given) {
  if (stored.adaptive() || !spec_change_error(stored, given).empty()) return false;
  if (given.seeds.size() != stored.seeds.size()) return true;
  for (size_t i = 0; i < stored.axes.size(); ++i) {
    if (given.axes[i].size() != stored.axes[i].size()) return true;
  }
  return false;
}

}  // namespace swarmgrid
