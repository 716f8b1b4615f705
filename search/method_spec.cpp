// The method-search half of the spec reader and writer: the space a method searches, the seed
// range it draws from, and the method itself (checked by building its strategy once).

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "search/scenario_json.h"
#include "search/spec_parse.h"
#include "strategy/strategy.h"

namespace swarmgrid::spec_detail {
namespace {

using nlohmann::json;

// A method search has a space and a method, and no axes.
void check_method_keys(const json& j, bool with_axes) {
  if (!j.contains("method"))
    fail("spec key space needs a method (e.g. {\"name\": \"cmaes\", ...}).");
  if (!j.contains("space")) fail("spec key method needs a space (the fields it searches).");
  if (with_axes) {
    fail("spec key axes cannot be combined with a method: a method search proposes its own jobs.");
  }
}

// The field a space entry names: a real-valued scenario field, named once (its column, if
// any, is read after the bounds).
AxisField parse_space_axis(const json& s, const std::string& where,
                           const std::map<std::string, FieldKind>& fields,
                           std::set<std::string>& seen) {
  AxisField axis;
  if (!s["field"].is_string()) fail("spec key " + where + ".field must be a string.");
  axis.field = s["field"].get<std::string>();
  auto known = fields.find(axis.field);
  if (known == fields.end()) {
    fail("spec key " + where + ".field names no scenario key \"" + axis.field +
         "\" (fields: " + known_fields(fields) + ").");
  }
  if (known->second != FieldKind::real) {
    fail("spec key " + where + ".field " + axis.field +
         " is not a real-valued field; a method searches real fields only.");
  }
  if (!seen.insert(axis.field).second) {
    fail("spec key " + where + ".field lists " + axis.field + " a second time.");
  }
  axis.kind = FieldKind::real;
  return axis;
}

// Finite min < max, and each bound a valid scenario on its own (the range checks name it).
void parse_bounds(const json& s, const std::string& where, const sim::Scenario& base,
                  SpaceField& f) {
  for (const char* k : {"min", "max"}) {
    if (!s[k].is_number()) fail("spec key " + where + "." + k + " must be a number.");
  }
  f.min = s["min"].get<double>();
  f.max = s["max"].get<double>();
  if (!(std::isfinite(f.min) && std::isfinite(f.max) && f.min < f.max)) {
    fail("spec key " + where + " needs finite min < max.");
  }
  for (double v : {f.min, f.max}) {
    json overrides = json::object();
    set_scenario_field(overrides, f.axis.field, v);
    try {
      (void)scenario_from_json(overrides, base);
    } catch (const std::invalid_argument& e) {
      fail("spec key " + where + " bound " + Decimal::from_double(v).str() +
           " is invalid: " + e.what());
    }
  }
}

// Every corner of the box over the space's coupled fields must be a valid scenario. That
// covers the whole box: sim::validate's bollard limits are multilinear in arena,
// bollard_radius and bollard_circle, and such a function is largest at a corner.
void check_coupled_corners(const std::vector<SpaceField>& space, const sim::Scenario& base) {
  std::vector<const SpaceField*> coupled;
  for (const SpaceField& f : space) {
    if (coupled_field(f.axis.field)) coupled.push_back(&f);
  }
  if (coupled.size() < 2) return;  // one field alone: parse_bounds checked both its bounds
  for (size_t corner = 0; corner < (size_t{1} << coupled.size()); ++corner) {
    json overrides = json::object();
    std::string where;
    for (size_t k = 0; k < coupled.size(); ++k) {
      const double v = (corner >> k) & 1 ? coupled[k]->max : coupled[k]->min;
      set_scenario_field(overrides, coupled[k]->axis.field, v);
      where += (where.empty() ? "" : ", ") + coupled[k]->axis.field + "=" +
               Decimal::from_double(v).str();
    }
    try {
      (void)scenario_from_json(overrides, base);
    } catch (const std::invalid_argument& e) {
      fail("spec key space has an invalid corner where " + where + ": " + e.what());
    }
  }
}

// "space": [{field, min, max, column?}, ...], with column names assigned as for axes.
std::vector<SpaceField> parse_space(const json& space, const sim::Scenario& base,
                                    const std::map<std::string, FieldKind>& fields) {
  if (!space.is_array() || space.empty()) {
    fail("spec key space must be a non-empty list of {field, min, max}, not " + describe(space) +
         ".");
  }
  std::vector<SpaceField> out;
  std::vector<Axis> columns;  // one single-field axis per space field, to name the columns
  std::set<std::string> seen;
  for (size_t i = 0; i < space.size(); ++i) {
    const std::string where = "space[" + std::to_string(i) + "]";
    const json& s = space[i];
    if (!s.is_object()) fail("spec key " + where + " must be an object, not " + describe(s) + ".");
    check_keys(s, where, {"field", "min", "max", "column"});
    for (const char* k : {"field", "min", "max"}) {
      if (!s.contains(k)) fail("spec key " + where + "." + k + " is missing.");
    }
    SpaceField f;
    f.axis = parse_space_axis(s, where, fields, seen);
    parse_bounds(s, where, base, f);
    if (s.contains("column")) {
      if (!s["column"].is_string()) fail("spec key " + where + ".column must be a string.");
      f.axis.column = s["column"].get<std::string>();
    }
    columns.push_back(Axis{{f.axis}});
    out.push_back(std::move(f));
  }
  check_coupled_corners(out, base);
  assign_columns(columns);
  for (size_t i = 0; i < columns.size(); ++i) out[i].axis.column = columns[i].fields[0].column;
  return out;
}

// "seeds": {"first": F, "count": C} or a count N for 1..N, staying below 2^63.
void parse_seed_range(const json& j, MethodSearch& spec) {
  if (!j.contains("seeds")) {
    fail(
        "spec key seeds is missing (the range the method draws from: {\"first\": F, "
        "\"count\": C}, or a count N for 1..N).");
  }
  const json& seeds = j["seeds"];
  if (seeds.is_number_integer() && seeds.get<int64_t>() >= 1) {
    spec.seed_first = 1;
    spec.seed_count = seeds.get<uint64_t>();
  } else if (seeds.is_object()) {
    check_keys(seeds, "seeds", {"first", "count"});
    for (const char* k : {"first", "count"}) {
      if (!seeds.contains(k) || !seeds[k].is_number_integer() || seeds[k].get<int64_t>() < 0) {
        fail(std::string("spec key seeds.") + k + " must be a whole number >= 0.");
      }
    }
    spec.seed_first = seeds["first"].get<uint64_t>();
    spec.seed_count = seeds["count"].get<uint64_t>();
    if (spec.seed_count < 1) fail("spec key seeds.count must be at least 1.");
  } else {
    fail(
        "spec key seeds of a method search must be a range {\"first\": F, \"count\": C} or a "
        "count, not " +
        describe(seeds) + ".");
  }
  const auto limit = static_cast<uint64_t>(std::numeric_limits<int64_t>::max());
  if (spec.seed_first > limit || spec.seed_count > limit - spec.seed_first) {
    fail("spec key seeds must stay below 2^63.");
  }
}

// "method": an object the strategy factory accepts for this space and seed range.
void parse_method(const json& method, MethodSearch& spec) {
  if (!method.is_object()) fail("spec key method must be an object, not " + describe(method) + ".");
  spec.method = method;
  try {
    (void)strategy::make_strategy(method, search_box(spec),
                                  strategy::SeedRange{spec.seed_first, spec.seed_count});
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    fail(what.starts_with("method key") ? "spec " + what : what);
  }
}

}  // namespace

MethodSearch parse_method_search(const json& j, const sim::Scenario& base, bool with_axes) {
  check_method_keys(j, with_axes);
  MethodSearch search;
  search.space = parse_space(j["space"], base, scenario_field_kinds(base));
  parse_seed_range(j, search);
  parse_method(j["method"], search);
  return search;
}

void write_method_search(const MethodSearch& search, nlohmann::json& j) {
  json space = json::array();
  for (const SpaceField& f : search.space) {
    space.push_back(
        {{"field", f.axis.field}, {"min", f.min}, {"max", f.max}, {"column", f.axis.column}});
  }
  j["space"] = std::move(space);
  j["method"] = search.method;
  j["seeds"] = {{"first", search.seed_first}, {"count", search.seed_count}};
}

std::string method_change_error(const Spec& stored, const Spec& given) {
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

}  // namespace swarmgrid::spec_detail
