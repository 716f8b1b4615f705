#include "analysis/query.h"

#include <sqlite3.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

namespace swarmgrid {
namespace {

using nlohmann::json;

std::string quote_ident(const std::string& name) {
  return "\"" + name + "\"";
}

// A small statement wrapper for the read side.
class Query {
 public:
  Query(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("SQLite error: ") + sqlite3_errmsg(db) + ".");
    }
  }
  Query(const Query&) = delete;
  Query& operator=(const Query&) = delete;
  ~Query() { sqlite3_finalize(stmt_); }
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("SQLite error: ") + sqlite3_errmsg(db_) + ".");
  }
  void bind_double(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
  void bind_int(int i, int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
  int type(int i) const { return sqlite3_column_type(stmt_, i); }
  int64_t col_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  double col_double(int i) const { return sqlite3_column_double(stmt_, i); }
  std::string col_text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    return p ? reinterpret_cast<const char*>(p) : "";
  }
  // Any column as a JSON scalar.
  json col_json(int i) const {
    switch (type(i)) {
      case SQLITE_INTEGER:
        return col_int(i);
      case SQLITE_FLOAT:
        return col_double(i);
      case SQLITE_NULL:
        return nullptr;
      default:
        return col_text(i);
    }
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// The exact axis value a jobs column holds (reals were stored as the double of the decimal).
Value column_value(const Query& q, int i, FieldKind kind) {
  switch (kind) {
    case FieldKind::boolean:
      return Value::of_bool(q.col_int(i) != 0);
    case FieldKind::integer:
      return Value::of(Decimal::from_int(q.col_int(i)));
    case FieldKind::real:
      break;
  }
  return Value::of(Decimal::from_double(q.col_double(i)));
}

std::string shortest(double v) {
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, p) : std::to_string(v);
}

std::string scalar_text(const json& v, bool human) {
  if (v.is_null()) return human ? "-" : "";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_float()) {
    if (!human) return shortest(v.get<double>());
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  if (v.is_number()) return v.dump();
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Resolves an axis name (column or field) to its field, or throws naming the choices.
const AxisField& resolve_field(const Spec& spec, const std::string& name) {
  if (const AxisField* f = spec.find_field(name)) return *f;
  std::string names;
  for (const AxisField* f : spec.fields()) names += (names.empty() ? "" : ", ") + f->column;
  throw std::invalid_argument("search \"" + spec.name + "\" has no axis \"" + name +
                              "\" (axes: " + (names.empty() ? "none" : names) + ").");
}

size_t axis_of(const Spec& spec, const AxisField& field) {
  for (size_t a = 0; a < spec.axes.size(); ++a) {
    for (const AxisField& f : spec.axes[a].fields) {
      if (&f == &field) return a;
    }
  }
  return spec.axes.size();
}

Value parse_fix_value(const AxisField& f, const std::string& text) {
  Value v;
  if (f.kind == FieldKind::boolean) {
    if (text == "true" || text == "1") return Value::of_bool(true);
    if (text == "false" || text == "0") return Value::of_bool(false);
    throw std::invalid_argument("--fix " + f.column + "=" + text + ": give true or false.");
  }
  try {
    v = Value::of(Decimal::parse(text));
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("--fix " + f.column + "=" + text + ": \"" + text +
                                "\" is not a number.");
  }
  if (std::find(f.values.begin(), f.values.end(), v) == f.values.end()) {
    std::string values;
    for (const Value& x : f.values) values += (values.empty() ? "" : ", ") + x.str();
    throw std::invalid_argument("--fix " + f.column + "=" + text + ": axis " + f.column +
                                " has no value " + text + " (values: " + values + ").");
  }
  return v;
}

}  // namespace

Format parse_format(const std::string& text) {
  if (text == "table") return Format::table;
  if (text == "csv") return Format::csv;
  if (text == "json") return Format::json;
  throw std::invalid_argument("--format must be table, csv or json, not \"" + text + "\".");
}

std::string format_table(const Table& table, Format format) {
  std::ostringstream out;
  switch (format) {
    case Format::json: {
      json rows = json::array();
      for (const auto& row : table.rows) {
        json object = json::object();
        for (size_t i = 0; i < table.columns.size(); ++i) object[table.columns[i]] = row[i];
        rows.push_back(std::move(object));
      }
      // ordered keys read better: dump each row with columns in table order.
      out << "[";
      for (size_t r = 0; r < table.rows.size(); ++r) {
        out << (r ? ",\n " : "\n ") << "{";
        for (size_t i = 0; i < table.columns.size(); ++i) {
          out << (i ? ", " : "") << json(table.columns[i]).dump() << ": "
              << table.rows[r][i].dump();
        }
        out << "}";
      }
      out << (table.rows.empty() ? "]\n" : "\n]\n");
      break;
    }
    case Format::csv: {
      for (size_t i = 0; i < table.columns.size(); ++i) {
        out << (i ? "," : "") << csv_field(table.columns[i]);
      }
      out << '\n';
      for (const auto& row : table.rows) {
        for (size_t i = 0; i < row.size(); ++i) {
          out << (i ? "," : "") << csv_field(scalar_text(row[i], false));
        }
        out << '\n';
      }
      break;
    }
    case Format::table: {
      std::vector<std::vector<std::string>> cells;
      std::vector<size_t> width(table.columns.size());
      for (size_t i = 0; i < table.columns.size(); ++i) width[i] = table.columns[i].size();
      for (const auto& row : table.rows) {
        cells.emplace_back();
        for (size_t i = 0; i < row.size(); ++i) {
          cells.back().push_back(scalar_text(row[i], true));
          width[i] = std::max(width[i], cells.back().back().size());
        }
      }
      auto line = [&](const std::vector<std::string>& fields) {
        for (size_t i = 0; i < fields.size(); ++i) {
          if (i) out << "  ";
          out << std::string(width[i] - fields[i].size(), ' ') << fields[i];
        }
        out << '\n';
      };
      line(table.columns);
      for (const auto& row : cells) line(row);
      break;
    }
  }
  return out.str();
}

Table query_cells(Store& store) {
  const Spec& spec = store.spec();
  const auto fields = spec.fields();
  Table table;
  std::string cols;
  for (const AxisField* f : fields) {
    table.columns.push_back(f->column);
    cols += "j." + quote_ident(f->column) + ", ";
  }
  for (const char* c : {"n", "mean_cost", "std_cost", "sem_cost", "min_cost", "mean_pc"}) {
    table.columns.emplace_back(c);
  }
  std::string order;
  for (const AxisField* f : fields)
    order += (order.empty() ? "" : ", ") + ("j." + quote_ident(f->column));
  Query q(store.db(), "SELECT " + cols +
                          "r.cost, r.pc FROM jobs j JOIN results r ON r.job_id = j.id" +
                          (order.empty() ? "" : " ORDER BY " + order));
  const int nf = static_cast<int>(fields.size());
  std::vector<Value> current;
  std::vector<double> costs, pcs;
  auto flush = [&]() {
    if (costs.empty()) return;
    const auto n = static_cast<double>(costs.size());
    double sum = 0, sum_pc = 0, lo = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < costs.size(); ++i) {
      sum += costs[i];
      sum_pc += pcs[i];
      lo = std::min(lo, costs[i]);
    }
    const double mean = sum / n;
    std::vector<json> row;
    for (int i = 0; i < nf; ++i)
      row.push_back(current[static_cast<size_t>(i)].to_json(fields[static_cast<size_t>(i)]->kind));
    row.emplace_back(static_cast<int64_t>(costs.size()));
    row.emplace_back(mean);
    if (costs.size() > 1) {
      double ss = 0;
      for (double c : costs) ss += (c - mean) * (c - mean);
      const double sd = std::sqrt(ss / (n - 1));
      row.emplace_back(sd);
      row.emplace_back(sd / std::sqrt(n));
    } else {
      row.emplace_back(nullptr);
      row.emplace_back(nullptr);
    }
    row.emplace_back(lo);
    row.emplace_back(sum_pc / n);
    table.rows.push_back(std::move(row));
    costs.clear();
    pcs.clear();
  };
  while (q.step()) {
    std::vector<Value> values;
    for (int i = 0; i < nf; ++i)
      values.push_back(column_value(q, i, fields[static_cast<size_t>(i)]->kind));
    if (values != current) {
      flush();
      current = std::move(values);
    }
    costs.push_back(q.col_double(nf));
    pcs.push_back(q.col_double(nf + 1));
  }
  flush();
  return table;
}

Table query_jobs(Store& store, bool include_unfinished) {
  const Spec& spec = store.spec();
  const auto fields = spec.fields();
  Table table;
  table.columns.emplace_back("id");
  std::string cols = "j.id, ";
  for (const AxisField* f : fields) {
    table.columns.push_back(f->column);
    cols += "j." + quote_ident(f->column) + ", ";
  }
  for (const char* c : {"seed", "state", "attempts", "cost", "d", "u", "pc", "groups", "steps",
                        "wall_seconds", "worker", "worker_host", "sim_version", "error"}) {
    table.columns.emplace_back(c);
  }
  cols +=
      "j.seed, j.state, j.attempts, r.cost, r.d, r.u, r.pc, r.groups_json, r.steps, "
      "r.wall_seconds, r.worker, r.worker_host, r.sim_version, j.error";
  Query q(store.db(), "SELECT " + cols + " FROM jobs j " +
                          (include_unfinished ? "LEFT JOIN" : "JOIN") +
                          " results r ON r.job_id = j.id ORDER BY j.id");
  const int nf = static_cast<int>(fields.size());
  while (q.step()) {
    std::vector<json> row;
    row.push_back(q.col_int(0));
    for (int i = 0; i < nf; ++i) {
      row.push_back(column_value(q, i + 1, fields[static_cast<size_t>(i)]->kind)
                        .to_json(fields[static_cast<size_t>(i)]->kind));
    }
    for (int i = nf + 1; i < static_cast<int>(table.columns.size()); ++i) {
      json v = q.col_json(i);
      if (table.columns[static_cast<size_t>(i)] == "groups" && v.is_string()) {
        v = json::parse(v.get<std::string>());  // an object in JSON output; text in CSV
      }
      row.push_back(std::move(v));
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

Heatmap build_heatmap(Store& store, const std::string& x_axis, const std::string& y_axis,
                      const std::vector<std::pair<std::string, std::string>>& fixed) {
  const Spec& spec = store.spec();
  if (spec.axes.size() < 2 && (x_axis.empty() || y_axis.empty())) {
    throw std::invalid_argument("search \"" + spec.name +
                                "\" has fewer than two axes; a heatmap needs two.");
  }
  const AxisField& fx =
      resolve_field(spec, x_axis.empty() ? spec.axes[0].fields[0].column : x_axis);
  const AxisField& fy =
      resolve_field(spec, y_axis.empty() ? spec.axes[1].fields[0].column : y_axis);
  const size_t ax = axis_of(spec, fx), ay = axis_of(spec, fy);
  if (ax == ay) {
    throw std::invalid_argument(
        "--x " + fx.column + " and --y " + fy.column +
        " are the same axis (zipped fields advance together); pick two axes.");
  }
  std::string where;
  std::vector<std::pair<const AxisField*, Value>> conditions;
  std::vector<bool> pinned(spec.axes.size(), false);
  for (const auto& [name, text] : fixed) {
    const AxisField& f = resolve_field(spec, name);
    const size_t a = axis_of(spec, f);
    if (a == ax || a == ay) {
      throw std::invalid_argument("--fix " + name + " pins an axis of the heatmap itself.");
    }
    conditions.emplace_back(&f, parse_fix_value(f, text));
    pinned[a] = true;
  }
  for (size_t a = 0; a < spec.axes.size(); ++a) {
    if (a == ax || a == ay || pinned[a] || spec.axes[a].size() <= 1) continue;
    const AxisField& f = spec.axes[a].fields[0];
    throw std::invalid_argument("axis " + f.column + " has " + std::to_string(spec.axes[a].size()) +
                                " values; pin it with --fix " + f.column + "=" + f.values[0].str() +
                                " (or another of its values).");
  }
  for (size_t i = 0; i < conditions.size(); ++i) {
    where += " AND j." + quote_ident(conditions[i].first->column) + " = ?" + std::to_string(i + 1);
  }
  Heatmap h;
  h.x_label = fx.column;
  h.y_label = fy.column;
  h.x_values = fx.values;
  h.y_values = fy.values;
  std::sort(h.x_values.begin(), h.x_values.end());
  std::sort(h.y_values.begin(), h.y_values.end());
  const size_t nx = h.x_values.size(), ny = h.y_values.size();
  std::vector<std::vector<double>> sum(ny, std::vector<double>(nx, 0.0));
  h.n.assign(ny, std::vector<int64_t>(nx, 0));
  Query q(store.db(), "SELECT j." + quote_ident(fx.column) + ", j." + quote_ident(fy.column) +
                          ", r.cost FROM jobs j JOIN results r ON r.job_id = j.id WHERE 1" + where);
  for (size_t i = 0; i < conditions.size(); ++i) {
    const AxisField& f = *conditions[i].first;
    const Value& v = conditions[i].second;
    if (f.kind == FieldKind::real) {
      q.bind_double(static_cast<int>(i) + 1, v.number.to_double());
    } else {
      q.bind_int(static_cast<int>(i) + 1, v.is_bool ? (v.flag ? 1 : 0) : v.number.to_int());
    }
  }
  int64_t total = 0;
  while (q.step()) {
    const Value x = column_value(q, 0, fx.kind), y = column_value(q, 1, fy.kind);
    const auto ix = static_cast<size_t>(std::lower_bound(h.x_values.begin(), h.x_values.end(), x) -
                                        h.x_values.begin());
    const auto iy = static_cast<size_t>(std::lower_bound(h.y_values.begin(), h.y_values.end(), y) -
                                        h.y_values.begin());
    if (ix >= nx || iy >= ny) continue;
    sum[iy][ix] += q.col_double(2);
    ++h.n[iy][ix];
    ++total;
  }
  if (total == 0) {
    throw std::invalid_argument(store.path() + " has no results for this heatmap yet.");
  }
  h.ln_cost.assign(ny, std::vector<std::optional<double>>(nx));
  double best = std::numeric_limits<double>::infinity();
  int64_t nmin = std::numeric_limits<int64_t>::max(), nmax = 0;
  for (size_t iy = 0; iy < ny; ++iy) {
    for (size_t ix = 0; ix < nx; ++ix) {
      if (h.n[iy][ix] == 0) continue;
      const double mean = sum[iy][ix] / static_cast<double>(h.n[iy][ix]);
      nmin = std::min(nmin, h.n[iy][ix]);
      nmax = std::max(nmax, h.n[iy][ix]);
      if (mean > 0) h.ln_cost[iy][ix] = std::log(mean);
      if (mean < best) {
        best = mean;
        h.best_x = static_cast<int>(ix);
        h.best_y = static_cast<int>(iy);
      }
    }
  }
  h.title =
      spec.name + ": ln(mean cost), " +
      (nmin == nmax ? std::to_string(nmin) : std::to_string(nmin) + "-" + std::to_string(nmax)) +
      " seed" + (nmax == 1 ? "" : "s") + " per cell";
  for (const auto& [f, v] : conditions) h.title += ", " + f->column + " = " + v.str();
  return h;
}

std::pair<double, double> ln_cost_range(const Heatmap& h) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& row : h.ln_cost) {
    for (const auto& v : row) {
      if (v) {
        lo = std::min(lo, *v);
        hi = std::max(hi, *v);
      }
    }
  }
  if (!(hi >= lo)) lo = hi = 0;
  if (hi == lo) hi = lo + 1;
  return {lo, hi};
}

}  // namespace swarmgrid
