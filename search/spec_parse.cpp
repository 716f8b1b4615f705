// The parts of the spec reader its files share: the sentence a mistake becomes, the keys a JSON
// object may have, and the column names of swept fields.

#include "search/spec_parse.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>

namespace swarmgrid::spec_detail {
namespace {

using nlohmann::json;

// Column names the jobs table, the job_results view or `query cells` already use.
const std::set<std::string> kReservedColumns = {
    "id",           "key",       "seed",        "state",       "attempts",
    "lease_holder", "leased_at", "error",       "run_id",      "n",
    "cost",         "d",         "u",           "pc",          "groups_json",
    "wall_seconds", "worker",    "worker_host", "sim_version", "mean_cost",
    "std_cost",     "sem_cost",  "min_cost",    "mean_pc",     "steps",
    "committed_at", "batch",     "candidate",   "generation",  "log_mean_cost"};

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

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

std::string known_fields(const std::map<std::string, FieldKind>& fields) {
  std::string out;
  for (const auto& [name, kind] : fields) out += (out.empty() ? "" : ", ") + name;
  return out;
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

bool coupled_field(const std::string& field) {
  return field == "arena" || field == "bollards" || field == "bollard_radius" ||
         field == "bollard_circle";
}

}  // namespace swarmgrid::spec_detail
