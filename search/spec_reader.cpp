// Reading a spec: what every kind shares (name, description, scenario, series_every, and the
// axes and values a grid sweeps), then the kind's own keys: a grid's in search/grid_spec.cpp, a
// method search's in search/method_spec.cpp.

#include <algorithm>
#include <cctype>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/text.h"
#include "search/scenario_json.h"
#include "search/spec.h"
#include "search/spec_parse.h"
#include "strategy/strategy.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using namespace spec_detail;

constexpr int64_t kMaxAxisValues = 1'000'000;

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

// Each value is valid alone, but together (a zipped tuple, or values of two axes) they may
// not be: every combination of the axes that set coupled fields must make a valid scenario,
// so that no job of an accepted spec fails for its scenario. Checked combination by
// combination, up to a bound that no real search approaches.
constexpr int64_t kMaxCoupledCombinations = 1000000;

void check_coupled_axes(const std::vector<Axis>& axes, const sim::Scenario& base) {
  std::vector<const Axis*> coupled;
  int64_t combinations = 1;
  for (const Axis& axis : axes) {
    const bool any = std::any_of(axis.fields.begin(), axis.fields.end(),
                                 [](const AxisField& f) { return coupled_field(f.field); });
    if (!any) continue;
    coupled.push_back(&axis);
    combinations *= static_cast<int64_t>(axis.size());
    if (combinations > kMaxCoupledCombinations) {
      fail("spec axes that set arena and bollard fields give more than " +
           std::to_string(kMaxCoupledCombinations) +
           " combinations to check; sweep fewer of them together.");
    }
  }
  if (coupled.empty() || (coupled.size() == 1 && !coupled.front()->zipped())) return;
  std::vector<size_t> at(coupled.size(), 0);
  for (int64_t c = 0; c < combinations; ++c) {
    json overrides = json::object();
    std::string where;
    for (size_t a = 0; a < coupled.size(); ++a) {
      for (const AxisField& f : coupled[a]->fields) {
        const Value& v = f.values[at[a]];
        set_scenario_field(overrides, f.field, value_json(v, f.kind));
        where += (where.empty() ? "" : ", ") + f.field + "=" + v.str();
      }
    }
    try {
      (void)scenario_from_json(overrides, base);
    } catch (const std::invalid_argument& e) {
      fail("spec axes combine into an invalid scenario where " + where + ": " + e.what());
    }
    // Next combination: the last coupled axis fastest, as jobs are enumerated.
    for (size_t a = coupled.size(); a-- > 0;) {
      if (++at[a] < coupled[a]->size()) break;
      at[a] = 0;
    }
  }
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
  check_coupled_axes(out, base);
  assign_columns(out);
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

}  // namespace

namespace spec_detail {

std::vector<Axis> parse_axes_list(const json& axes, const sim::Scenario& base) {
  return parse_axes(axes, base);
}

std::map<std::string, FieldKind> scenario_field_kinds(const sim::Scenario& base) {
  return scenario_fields(base);
}

}  // namespace spec_detail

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
    std::vector<Axis> axes;
    if (j.contains("axes")) axes = parse_axes(j["axes"], spec.base);
    if (j.contains("method") || j.contains("space")) {
      spec.kind = parse_method_search(j, spec.base, !axes.empty());
    } else {
      spec.kind = parse_grid_search(j, std::move(axes));
    }
    if (j.contains("series_every")) spec.series_every = parse_series_every(j["series_every"]);
    check_totals(j, spec);
    return spec;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(prefix(origin, e.what()));
  } catch (const json::exception& e) {
    throw std::invalid_argument(prefix(origin, std::string("invalid spec: ") + e.what()));
  }
}

}  // namespace swarmgrid
