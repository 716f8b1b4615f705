#include "spec/spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/text.h"
#include "spec/scenario_json.h"
#include "strategy/strategy.h"

namespace swarmgrid {
namespace {

using nlohmann::json;

constexpr int64_t kMaxAxisValues = 1'000'000;
constexpr int64_t kMaxJobs = 100'000'000;
constexpr int64_t kMaxSeeds = 1'000'000;

// Column names the jobs table, the job_results view or `query cells` already use.
const std::set<std::string> kReservedColumns = {
    "id",           "key",       "seed",        "state",       "attempts",
    "lease_holder", "leased_at", "error",       "run_id",      "n",
    "cost",         "d",         "u",           "pc",          "groups_json",
    "wall_seconds", "worker",    "worker_host", "sim_version", "mean_cost",
    "std_cost",     "sem_cost",  "min_cost",    "mean_pc",     "steps",
    "committed_at", "batch",     "candidate",   "generation",  "log_mean_cost"};

[[noreturn]] void fail(const std::string& sentence) {
  throw std::invalid_argument(sentence);
}

std::string describe(const json& value) {
  if (value.is_number() || value.is_boolean() || value.is_string()) return value.dump();
  if (value.is_null()) return "null";
  if (value.is_array() && value.empty()) return "an empty list";
  const std::string type = value.type_name();
  return (type == "array" || type == "object" ? "an " : "a ") + type;
}

// Leaf paths of the scenario JSON ("groups", "controller.vl2") with their kinds.
std::map<std::string, FieldKind> scenario_fields(const sim::Scenario& base) {
  std::map<std::string, FieldKind> out;
  const json j = scenario_to_json(base);
  for (const auto& [key, value] : j.items()) {
    if (value.is_object()) {
      for (const auto& [sub, v] : value.items()) {
        out[key + "." + sub] = v.is_boolean()          ? FieldKind::boolean
                               : v.is_number_integer() ? FieldKind::integer
                                                       : FieldKind::real;
      }
    } else {
      out[key] = value.is_boolean()          ? FieldKind::boolean
                 : value.is_number_integer() ? FieldKind::integer
                                             : FieldKind::real;
    }
  }
  return out;
}

std::string known_fields(const std::map<std::string, FieldKind>& fields) {
  std::string out;
  for (const auto& [name, kind] : fields) out += (out.empty() ? "" : ", ") + name;
  return out;
}

Value parse_value(const json& v, FieldKind kind, const std::string& where) {
  if (kind == FieldKind::boolean) {
    if (!v.is_boolean())
      fail("spec key " + where + " must be true or false, not " + describe(v) + ".");
    return Value::of_bool(v.get<bool>());
  }
  Decimal d;
  try {
    if (v.is_number_integer()) {
      d = v.is_number_unsigned() ? Decimal::parse(std::to_string(v.get<uint64_t>()))
                                 : Decimal::from_int(v.get<int64_t>());
    } else if (v.is_number_float()) {
      d = Decimal::from_double(v.get<double>());
    } else if (v.is_string()) {
      d = Decimal::parse(v.get<std::string>());  // "0.1" written as a string is exact too
    } else {
      fail("spec key " + where + " must be a number, not " + describe(v) + ".");
    }
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).starts_with("spec key")) throw;
    fail("spec key " + where + ": " + e.what());
  }
  if (kind == FieldKind::integer && !d.is_integer()) {
    fail("spec key " + where + " must be a whole number, not " + d.str() + ".");
  }
  return Value::of(d);
}

json value_json(const Value& v, FieldKind kind) {
  return v.to_json(kind);
}

const json& member(const json& object, const char* key) {
  return object.at(key);
}

void check_keys(const json& object, const std::string& where,
                std::initializer_list<const char*> allowed) {
  for (const auto& [key, value] : object.items()) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail("spec key " + where + (where.empty() ? "" : ".") + key + " is not allowed (" +
           (where.empty() ? "top-level" : where) + " keys: " + list + ").");
    }
  }
}

// "values": [...], each a value of the field's kind.
std::vector<Value> listed_values(const json& a, const std::string& where, FieldKind kind) {
  const json& values = member(a, "values");
  if (!values.is_array() || values.empty()) {
    fail("spec key " + where + ".values must be a non-empty list, not " + describe(values) + ".");
  }
  if (static_cast<int64_t>(values.size()) > kMaxAxisValues) {
    fail("spec key " + where + ".values has more than 1000000 values.");
  }
  std::vector<Value> out;
  for (size_t i = 0; i < values.size(); ++i) {
    out.push_back(parse_value(values[i], kind, where + ".values[" + std::to_string(i) + "]"));
  }
  return out;
}

// "from", "to", "step": exact decimal steps from `from` up to `to` inclusive.
std::vector<Value> range_values(const json& a, const std::string& where, const AxisField& axis) {
  if (axis.kind == FieldKind::boolean) {
    fail("spec key " + where + " sweeps boolean field " + axis.field +
         " with from/to/step; give values [false, true].");
  }
  for (const char* k : {"from", "to", "step"}) {
    if (!a.contains(k)) fail("spec key " + where + "." + k + " is missing.");
  }
  const Value from = parse_value(a["from"], axis.kind, where + ".from");
  const Value to = parse_value(a["to"], axis.kind, where + ".to");
  const Value step = parse_value(a["step"], axis.kind, where + ".step");
  if (step.number.is_zero()) fail("spec key " + where + ".step must not be zero.");
  if (step.number.is_negative() ? from.number < to.number : from.number > to.number) {
    fail("spec key " + where + ".step must go from " + from.str() + " towards " + to.str() + " (" +
         (step.number.is_negative() ? "from < to needs a positive step"
                                    : "from > to needs a negative step") +
         ").");
  }
  std::vector<Value> out;
  for (int64_t k = 0;; ++k) {
    const Decimal v = from.number + step.number.times(k);
    if (step.number.is_negative() ? v < to.number : v > to.number) break;
    if (k >= kMaxAxisValues) fail("spec key " + where + " gives more than 1000000 values.");
    out.push_back(Value::of(v));
  }
  return out;
}

// Every value must make a valid scenario on its own (range checks name the field), and appear
// once unless `in_zip` (there only the tuples must be distinct). A set, not a pairwise scan: an
// axis may have a million values.
void check_values(const AxisField& axis, const std::string& where, const sim::Scenario& base,
                  bool in_zip) {
  std::set<Value> seen;
  for (size_t i = 0; i < axis.values.size(); ++i) {
    if (!in_zip && !seen.insert(axis.values[i]).second) {
      fail("spec key " + where + " lists value " + axis.values[i].str() + " twice.");
    }
    json overrides = json::object();
    set_scenario_field(overrides, axis.field, value_json(axis.values[i], axis.kind));
    try {
      (void)scenario_from_json(overrides, base);
    } catch (const std::invalid_argument& e) {
      fail("spec key " + where + " value " + axis.values[i].str() + " is invalid: " + e.what());
    }
  }
}

// One swept field: {"field", "values" | "from"/"to"/"step", "column"?}.
AxisField parse_axis_field(const json& a, const std::string& where, const sim::Scenario& base,
                           const std::map<std::string, FieldKind>& fields, bool in_zip) {
  if (!a.is_object()) fail("spec key " + where + " must be an object, not " + describe(a) + ".");
  check_keys(a, where, {"field", "values", "from", "to", "step", "column"});
  if (!a.contains("field")) fail("spec key " + where + ".field is missing.");
  const json& f = member(a, "field");
  if (!f.is_string()) {
    fail("spec key " + where + ".field must be a string, not " + describe(f) + ".");
  }
  AxisField axis;
  axis.field = f.get<std::string>();
  auto known = fields.find(axis.field);
  if (known == fields.end()) {
    fail("spec key " + where + ".field names no scenario key \"" + axis.field +
         "\" (fields: " + known_fields(fields) + ").");
  }
  axis.kind = known->second;
  const bool has_values = a.contains("values");
  const bool has_range = a.contains("from") || a.contains("to") || a.contains("step");
  if (has_values == has_range) {
    fail("spec key " + where + " must give either values or from, to and step.");
  }
  axis.values = has_values ? listed_values(a, where, axis.kind) : range_values(a, where, axis);
  check_values(axis, where, base, in_zip);
  if (a.contains("column")) {
    const json& c = member(a, "column");
    if (!c.is_string()) fail("spec key " + where + ".column must be a string.");
    axis.column = c.get<std::string>();
  }
  return axis;
}

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// Column names: the last path segment ("controller.vl2" → "vl2") when no other swept field
// ends the same way and it is not a reserved name; otherwise the path with '.' → '_'.
void assign_columns(std::vector<Axis>& axes) {
  std::map<std::string, int> last_count;
  auto last = [](const std::string& field) { return field.substr(field.rfind('.') + 1); };
  for (const Axis& a : axes) {
    for (const AxisField& f : a.fields) ++last_count[last(f.field)];
  }
  std::set<std::string> used;
  for (size_t i = 0; i < axes.size(); ++i) {
    for (size_t k = 0; k < axes[i].fields.size(); ++k) {
      AxisField& f = axes[i].fields[k];
      const std::string where = "axes[" + std::to_string(i) + "]" +
                                (axes[i].zipped() ? ".zip[" + std::to_string(k) + "]" : "");
      if (f.column.empty()) {
        std::string name = last(f.field);
        if (last_count[name] > 1 || kReservedColumns.count(name) || used.count(name)) {
          name = f.field;
          std::replace(name.begin(), name.end(), '.', '_');
        }
        f.column = name;
      }
      if (!is_identifier(f.column) || kReservedColumns.count(f.column)) {
        fail("spec key " + where + ".column \"" + f.column +
             "\" must be a plain identifier that is not a reserved column name.");
      }
      if (!used.insert(f.column).second) {
        fail("spec key " + where + ".column \"" + f.column + "\" is used by another axis.");
      }
    }
  }
}

std::string prefix(std::string_view origin, const std::string& message) {
  if (origin.empty()) return message;
  return std::string(origin) + ": " + message;
}

std::string parse_name(const json& j) {
  if (!j.contains("name")) fail("spec key name is missing.");
  if (!j["name"].is_string())
    fail("spec key name must be a string, not " + describe(j["name"]) + ".");
  std::string name = j["name"].get<std::string>();
  if (name.empty() || name.size() > 100 || !std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
      })) {
    fail("spec key name must be 1 to 100 letters, digits, '-', '_' or '.', not " +
         describe(j["name"]) + ".");
  }
  return name;
}

std::string parse_description(const json& j) {
  if (!j.contains("description")) return {};
  if (!j["description"].is_string()) fail("spec key description must be a string.");
  return j["description"].get<std::string>();
}

sim::Scenario parse_base_scenario(const json& s) {
  if (!s.is_object()) fail("spec key scenario must be an object, not " + describe(s) + ".");
  try {
    return scenario_from_json(s);
  } catch (const std::invalid_argument& e) {
    fail(std::string("spec key scenario is invalid: ") + e.what());
  }
}

// {"zip": [axis, axis, ...]}: fields whose values advance together.
Axis parse_zip_axis(const json& a, const std::string& where, const sim::Scenario& base,
                    const std::map<std::string, FieldKind>& fields) {
  check_keys(a, where, {"zip"});
  const json& zip = a["zip"];
  if (!zip.is_array() || zip.size() < 2) {
    fail("spec key " + where + ".zip must be a list of at least two axes.");
  }
  Axis axis;
  for (size_t k = 0; k < zip.size(); ++k) {
    const std::string w = where + ".zip[" + std::to_string(k) + "]";
    if (zip[k].is_object() && zip[k].contains("zip")) {
      fail("spec key " + w + " is a zip inside a zip; list all zipped fields in one zip.");
    }
    axis.fields.push_back(parse_axis_field(zip[k], w, base, fields, true));
    if (axis.fields.back().values.size() != axis.fields.front().values.size()) {
      fail(
          "spec key " + w + " has " +
          count_text(static_cast<long long>(axis.fields.back().values.size()), "value", "values") +
          " but " + where + ".zip[0] has " +
          count_text(static_cast<long long>(axis.fields.front().values.size()), "value", "values") +
          "; zipped axes advance together and need the same number of values.");
    }
  }
  std::set<std::vector<Value>> seen;
  for (size_t i = 0; i < axis.size(); ++i) {
    const std::vector<Value> t = axis.values_at(i);
    if (!seen.insert(t).second)
      fail("spec key " + where + ".zip lists " + tuple_text(t) + " twice.");
  }
  return axis;
}

// The axes in spec order, each field swept once, with their column names.
std::vector<Axis> parse_axes(const json& axes, const sim::Scenario& base) {
  if (!axes.is_array()) fail("spec key axes must be a list, not " + describe(axes) + ".");
  const auto fields = scenario_fields(base);
  std::vector<Axis> out;
  std::set<std::string> swept;
  for (size_t i = 0; i < axes.size(); ++i) {
    const std::string where = "axes[" + std::to_string(i) + "]";
    const json& a = axes[i];
    Axis axis;
    if (a.is_object() && a.contains("zip")) {
      axis = parse_zip_axis(a, where, base, fields);
    } else {
      axis.fields.push_back(parse_axis_field(a, where, base, fields, false));
    }
    for (size_t k = 0; k < axis.fields.size(); ++k) {
      if (!swept.insert(axis.fields[k].field).second) {
        fail("spec key " + where + (axis.zipped() ? ".zip[" + std::to_string(k) + "]" : "") +
             ".field sweeps " + axis.fields[k].field + " a second time.");
      }
    }
    out.push_back(std::move(axis));
  }
  assign_columns(out);
  return out;
}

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

double parse_series_every(const json& se) {
  if (!se.is_number())
    fail("spec key series_every must be a number of simulated seconds, not " + describe(se) + ".");
  const Decimal d = se.is_number_integer() ? Decimal::from_int(se.get<int64_t>())
                                           : Decimal::from_double(se.get<double>());
  // A whole number of 0.1 s control periods, so rows fall on control steps.
  if (d.is_negative() || !d.times(10).is_integer()) {
    fail("spec key series_every must be 0 or a positive multiple of 0.1 s, not " + d.str() + ".");
  }
  return d.to_double();
}

// At most kMaxJobs jobs, counted without overflow.
void check_job_count(const Spec& spec) {
  int64_t total = static_cast<int64_t>(spec.seeds.size());
  for (const Axis& a : spec.axes) {
    if (total > kMaxJobs / static_cast<int64_t>(a.size())) {
      fail("spec key axes makes more than 100000000 jobs.");
    }
    total *= static_cast<int64_t>(a.size());
  }
  if (total > kMaxJobs) fail("spec key axes makes more than 100000000 jobs.");
}

// `swarmgrid spec show` writes "cells" and "jobs"; read back, they must still be right.
void check_totals(const json& j, const Spec& spec) {
  if (j.contains("cells") && j["cells"] != json(spec.cells())) {
    fail("spec key cells says " + describe(j["cells"]) + " but the axes make " +
         std::to_string(spec.cells()) + " cells.");
  }
  if (j.contains("jobs") && j["jobs"] != json(spec.jobs())) {
    fail("spec key jobs says " + describe(j["jobs"]) + " but the spec makes " +
         std::to_string(spec.jobs()) + " jobs.");
  }
}

// "space", "seeds" and "method" of a method search (the axes are parsed, and must be absent).
void parse_method_search(const json& j, Spec& spec,
                         const std::map<std::string, FieldKind>& fields) {
  if (!j.contains("method"))
    fail("spec key space needs a method (e.g. {\"name\": \"cmaes\", ...}).");
  if (!j.contains("space")) fail("spec key method needs a space (the fields it searches).");
  if (!spec.axes.empty()) {
    fail("spec key axes cannot be combined with a method: a method search proposes its own jobs.");
  }
  const json& space = j["space"];
  if (!space.is_array() || space.empty()) {
    fail("spec key space must be a non-empty list of {field, min, max}, not " + describe(space) +
         ".");
  }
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
    if (!s["field"].is_string()) fail("spec key " + where + ".field must be a string.");
    f.axis.field = s["field"].get<std::string>();
    auto known = fields.find(f.axis.field);
    if (known == fields.end()) {
      fail("spec key " + where + ".field names no scenario key \"" + f.axis.field +
           "\" (fields: " + known_fields(fields) + ").");
    }
    if (known->second != FieldKind::real) {
      fail("spec key " + where + ".field " + f.axis.field +
           " is not a real-valued field; a method searches real fields only.");
    }
    if (!seen.insert(f.axis.field).second) {
      fail("spec key " + where + ".field lists " + f.axis.field + " a second time.");
    }
    f.axis.kind = FieldKind::real;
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
        (void)scenario_from_json(overrides, spec.base);
      } catch (const std::invalid_argument& e) {
        fail("spec key " + where + " bound " + Decimal::from_double(v).str() +
             " is invalid: " + e.what());
      }
    }
    if (s.contains("column")) {
      if (!s["column"].is_string()) fail("spec key " + where + ".column must be a string.");
      f.axis.column = s["column"].get<std::string>();
    }
    columns.push_back(Axis{{f.axis}});
    spec.space.push_back(std::move(f));
  }
  assign_columns(columns);
  for (size_t i = 0; i < columns.size(); ++i)
    spec.space[i].axis.column = columns[i].fields[0].column;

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

  const json& method = j["method"];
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

// ---- Value ------------------------------------------------------------------------------

std::string Value::str() const {
  return is_bool ? (flag ? "true" : "false") : number.str();
}

nlohmann::json Value::to_json(FieldKind kind) const {
  if (is_bool) return flag;
  switch (kind) {
    case FieldKind::integer:
      return number.to_int();
    case FieldKind::boolean:
      return !number.is_zero();
    case FieldKind::real:
      break;
  }
  return number.to_double();
}

double Value::to_double() const {
  return is_bool ? (flag ? 1.0 : 0.0) : number.to_double();
}

bool operator<(const Value& a, const Value& b) {
  if (a.is_bool != b.is_bool) return a.is_bool;
  if (a.is_bool) return !a.flag && b.flag;
  return a.number < b.number;
}

// ---- Axis -------------------------------------------------------------------------------

std::vector<Value> Axis::values_at(size_t i) const {
  std::vector<Value> out;
  for (const AxisField& f : fields) out.push_back(f.values[i]);
  return out;
}

std::string Axis::field_names() const {
  std::string out;
  for (const AxisField& f : fields) out += (out.empty() ? "" : "+") + f.field;
  return out;
}

std::string tuple_text(const std::vector<Value>& t) {
  if (t.size() == 1) return t[0].str();
  std::string out = "(";
  for (size_t i = 0; i < t.size(); ++i) out += (i ? ", " : "") + t[i].str();
  return out + ")";
}

// ---- Spec -------------------------------------------------------------------------------

int64_t Spec::cells() const {
  if (adaptive()) return 0;
  int64_t n = 1;
  for (const Axis& a : axes) n *= static_cast<int64_t>(a.size());
  return n;
}

std::vector<const AxisField*> Spec::fields() const {
  std::vector<const AxisField*> out;
  for (const Axis& a : axes) {
    for (const AxisField& f : a.fields) out.push_back(&f);
  }
  for (const SpaceField& s : space) out.push_back(&s.axis);
  return out;
}

const AxisField* Spec::find_field(std::string_view wanted) const {
  for (const AxisField* f : fields()) {
    if (f->field == wanted || f->column == wanted) return f;
  }
  return nullptr;
}

Spec parse_spec(const nlohmann::json& j, std::string_view origin) {
  try {
    if (!j.is_object()) fail("a spec must be a JSON object, not " + describe(j) + ".");
    check_keys(j, "",
               {"name", "description", "scenario", "axes", "seeds", "series_every", "cells", "jobs",
                "space", "method"});
    Spec spec;
    spec.name = parse_name(j);
    spec.description = parse_description(j);
    if (j.contains("scenario")) spec.base = parse_base_scenario(j["scenario"]);
    if (j.contains("axes")) spec.axes = parse_axes(j["axes"], spec.base);
    if (j.contains("method") || j.contains("space")) {
      parse_method_search(j, spec, scenario_fields(spec.base));
    } else {
      spec.seeds = parse_seeds(j);
    }
    if (j.contains("series_every")) spec.series_every = parse_series_every(j["series_every"]);
    check_job_count(spec);
    check_totals(j, spec);
    return spec;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(prefix(origin, e.what()));
  } catch (const json::exception& e) {
    throw std::invalid_argument(prefix(origin, std::string("invalid spec: ") + e.what()));
  }
}

nlohmann::json spec_to_json(const Spec& spec) {
  json j = json::object();
  j["name"] = spec.name;
  if (!spec.description.empty()) j["description"] = spec.description;
  j["scenario"] = scenario_to_json(spec.base);
  json axes = json::array();
  // Columns are written only when some axis has one other than its default name, and then for
  // every field (a default depends on the names of the others): parse_spec must give them back,
  // or a stored search with custom columns could never be resumed.
  bool custom_columns = false;
  {
    std::vector<Axis> implicit = spec.axes;
    for (Axis& a : implicit) {
      for (AxisField& f : a.fields) f.column.clear();
    }
    try {
      assign_columns(implicit);
      for (size_t i = 0; i < implicit.size(); ++i) {
        for (size_t k = 0; k < implicit[i].fields.size(); ++k) {
          custom_columns |= implicit[i].fields[k].column != spec.axes[i].fields[k].column;
        }
      }
    } catch (const std::invalid_argument&) {
      custom_columns = true;
    }
  }
  auto field_json = [custom_columns](const AxisField& f) {
    json a = json::object();
    a["field"] = f.field;
    json values = json::array();
    for (const Value& v : f.values) {
      // A decimal with more digits than its double keeps them as a string ("0.1" form), or the
      // canonical spec would not parse back to the same values (and a stored search with
      // them could not be resumed).
      const bool exact = v.is_bool || f.kind != FieldKind::real ||
                         Decimal::from_double(v.number.to_double()) == v.number;
      values.push_back(exact ? v.to_json(f.kind) : json(v.number.str()));
    }
    a["values"] = std::move(values);
    if (custom_columns) a["column"] = f.column;
    return a;
  };
  for (const Axis& axis : spec.axes) {
    if (axis.zipped()) {
      json zip = json::array();
      for (const AxisField& f : axis.fields) zip.push_back(field_json(f));
      axes.push_back(json{{"zip", std::move(zip)}});
    } else {
      axes.push_back(field_json(axis.fields.front()));
    }
  }
  if (spec.adaptive()) {
    json space = json::array();
    for (const SpaceField& f : spec.space) {
      space.push_back(
          {{"field", f.axis.field}, {"min", f.min}, {"max", f.max}, {"column", f.axis.column}});
    }
    j["space"] = std::move(space);
    j["method"] = spec.method;
    j["seeds"] = {{"first", spec.seed_first}, {"count", spec.seed_count}};
    if (spec.series_every > 0) j["series_every"] = spec.series_every;
    return j;
  }
  j["axes"] = std::move(axes);
  bool contiguous = true;
  for (size_t i = 0; i < spec.seeds.size(); ++i) contiguous = contiguous && spec.seeds[i] == i + 1;
  if (contiguous) {
    j["seeds"] = spec.seeds.size();
  } else {
    j["seeds"] = spec.seeds;
  }
  if (spec.series_every > 0) j["series_every"] = spec.series_every;
  return j;
}

nlohmann::json spec_show_json(const Spec& spec) {
  json j = spec_to_json(spec);
  j["cells"] = spec.cells();
  j["jobs"] = spec.jobs();
  return j;
}

}  // namespace swarmgrid
