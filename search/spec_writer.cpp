// Writing a spec back as its canonical JSON: what `spec show` prints and the store keeps, and
// what parse_spec reads back to the same spec.

#include <stdexcept>
#include <vector>

#include "common/overloaded.h"
#include "search/scenario_json.h"
#include "search/spec.h"
#include "search/spec_parse.h"

namespace swarmgrid {
namespace {

using nlohmann::json;
using namespace spec_detail;

// Columns are written only when some axis has one other than its default name, and then for
// every field (a default depends on the names of the others): parse_spec must give them back,
// or a stored search with custom columns could never be resumed.
bool has_custom_columns(const std::vector<Axis>& axes) {
  std::vector<Axis> implicit = axes;
  for (Axis& a : implicit) {
    for (AxisField& f : a.fields) f.column.clear();
  }
  try {
    assign_columns(implicit);
  } catch (const std::invalid_argument&) {
    return true;
  }
  for (size_t i = 0; i < implicit.size(); ++i) {
    for (size_t k = 0; k < implicit[i].fields.size(); ++k) {
      if (implicit[i].fields[k].column != axes[i].fields[k].column) return true;
    }
  }
  return false;
}

}  // namespace

namespace spec_detail {

json axes_json(const std::vector<Axis>& axes) {
  json out = json::array();
  const bool custom_columns = has_custom_columns(axes);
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
  for (const Axis& axis : axes) {
    if (axis.zipped()) {
      json zip = json::array();
      for (const AxisField& f : axis.fields) zip.push_back(field_json(f));
      out.push_back(json{{"zip", std::move(zip)}});
    } else {
      out.push_back(field_json(axis.fields.front()));
    }
  }
  return out;
}

}  // namespace spec_detail

nlohmann::json spec_to_json(const Spec& spec) {
  json j = json::object();
  j["name"] = spec.name;
  if (!spec.description.empty()) j["description"] = spec.description;
  j["scenario"] = scenario_to_json(spec.base);
  std::visit(overloaded{[&](const GridSearch& g) { write_grid_search(g, j); },
                        [&](const MethodSearch& m) { write_method_search(m, j); }},
             spec.kind);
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
