#include "search/spec.h"

namespace swarmgrid {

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

int64_t GridSearch::cells() const {
  int64_t n = 1;
  for (const Axis& a : axes) n *= static_cast<int64_t>(a.size());
  return n;
}

int64_t Spec::cells() const {
  const GridSearch* g = grid();
  return g ? g->cells() : 0;
}

int64_t Spec::jobs() const {
  const GridSearch* g = grid();
  return g ? g->jobs() : 0;
}

std::vector<const AxisField*> Spec::fields() const {
  std::vector<const AxisField*> out;
  if (const GridSearch* g = grid()) {
    for (const Axis& a : g->axes) {
      for (const AxisField& f : a.fields) out.push_back(&f);
    }
  }
  if (const MethodSearch* m = method_search()) {
    for (const SpaceField& s : m->space) out.push_back(&s.axis);
  }
  return out;
}

const AxisField* Spec::find_field(std::string_view wanted) const {
  for (const AxisField* f : fields()) {
    if (f->field == wanted || f->column == wanted) return f;
  }
  return nullptr;
}

}  // namespace swarmgrid
