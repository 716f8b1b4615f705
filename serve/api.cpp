#include "serve/api.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>

#include "analysis/cells.h"
#include "analysis/heatmap.h"
#include "render/render.h"
#include "store/serve_reads.h"
#include "strategy/strategy.h"

namespace swarmgrid::serve {
namespace {

using nlohmann::json;

constexpr int kFailedShown = 100;  // failed jobs listed in the overview (the count is exact)

const char* kind_name(FieldKind kind) {
  switch (kind) {
    case FieldKind::boolean:
      return "boolean";
    case FieldKind::integer:
      return "integer";
    case FieldKind::real:
      break;
  }
  return "real";
}

json values_json(const AxisField& f, const std::vector<Value>& values) {
  json out = json::array();
  for (const Value& v : values) out.push_back(v.to_json(f.kind));
  return out;
}

// A grid's axes (a method search has none: its fields are a space, named by its strategy).
const std::vector<Axis>& grid_axes(const Spec& spec) {
  static const std::vector<Axis> none;
  const GridSearch* grid = spec.grid();
  return grid ? grid->axes : none;
}

json axes_json(const Spec& spec) {
  json out = json::array();
  for (const Axis& axis : grid_axes(spec)) {
    json fields = json::array();
    for (const AxisField& f : axis.fields) {
      fields.push_back({{"field", f.field},
                        {"column", f.column},
                        {"kind", kind_name(f.kind)},
                        {"values", values_json(f, f.values)}});
    }
    out.push_back({{"size", axis.size()}, {"fields", std::move(fields)}});
  }
  return out;
}

json time_or_null(double t) {
  return t > 0 ? json(t) : json(nullptr);
}

std::string hex_colour(const Rgb& c) {
  char buf[8];
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

// The value `text` names on field `f`, or ApiError 400 listing the values it has.
Value value_on(const AxisField& f, const std::string& text, const std::string& param) {
  Value v;
  if (f.kind == FieldKind::boolean) {
    if (text == "true" || text == "1") {
      v = Value::of_bool(true);
    } else if (text == "false" || text == "0") {
      v = Value::of_bool(false);
    } else {
      throw ApiError(400,
                     param + ": axis " + f.column + " takes true or false, not \"" + text + "\".");
    }
  } else {
    try {
      v = Value::of(Decimal::parse(text));
    } catch (const std::invalid_argument&) {
      throw ApiError(400, param + ": \"" + text + "\" is not a number.");
    }
  }
  if (std::find(f.values.begin(), f.values.end(), v) == f.values.end()) {
    std::string values;
    for (const Value& x : f.values) values += (values.empty() ? "" : ", ") + x.str();
    throw ApiError(
        400, param + ": axis " + f.column + " has no value " + text + " (values: " + values + ").");
  }
  return v;
}

const AxisField& field_or_400(const Spec& spec, const std::string& name, const std::string& param) {
  if (const AxisField* f = spec.find_field(name)) return *f;
  std::string names;
  for (const AxisField* f : spec.fields()) names += (names.empty() ? "" : ", ") + f->column;
  throw ApiError(400, param + ": search \"" + spec.name + "\" has no axis \"" + name +
                          "\" (axes: " + (names.empty() ? "none" : names) + ").");
}

void allow_only(const Params& params, const std::set<std::string>& names, const std::string& what) {
  for (const auto& [name, value] : params) {
    if (names.count(name) == 0) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw ApiError(400, "unknown parameter \"" + name + "\" (" + what + " takes " + list + ").");
    }
  }
}

// build_heatmap's sentences speak the CLI's flags; the API's parameters have the same names
// without the dashes.
std::string api_wording(std::string s) {
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"--fix ", "fix="}, {"--x ", "x="}, {"--y ", "y="}}) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
      s.replace(at, from.size(), to);
    }
  }
  return s;
}

// The index of column `name` in a query_cells table.
size_t column_index(const Table& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  if (it == t.columns.end()) throw std::logic_error("query_cells has no column " + name + ".");
  return static_cast<size_t>(it - t.columns.begin());
}

json stats_json(const Table& cells, const std::vector<json>& row) {
  json out = json::object();
  for (const char* c : {"n", "mean_cost", "std_cost", "sem_cost", "min_cost", "mean_pc"}) {
    out[c] = row[column_index(cells, c)];
  }
  return out;
}

}  // namespace

int64_t parse_id(const std::string& text, const std::string& what) {
  int64_t v = -1;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || v < 0) {
    throw ApiError(400, what + " must be a non-negative whole number, not \"" + text + "\".");
  }
  return v;
}

const Job& job_or_404(const Store& store, int64_t id) {
  if (id < 0 || id >= static_cast<int64_t>(store.jobs().size())) {
    throw ApiError(404, "search \"" + store.spec().name + "\" has no job " + std::to_string(id) +
                            " (its jobs are 0 to " + std::to_string(store.jobs().size()) +
                            " - 1).");
  }
  return store.jobs()[static_cast<size_t>(id)];
}

json overview_json(Store& store, double now, const WorkerTally& tally) {
  ReadSnapshot snapshot(store);
  const SearchInfo info = store.search_info();
  const Counts c = store.counts();
  const double rate = store.recent_rate(300);
  const int64_t left = c.pending + c.leased;
  std::string state = "running";
  if (left == 0) {
    state = "finished";
  } else if (now - info.updated_at > 60) {
    state = "idle";  // work left, nobody writing: no coordinator running
  }
  json out;
  out["path"] = store.path();
  out["name"] = info.name;
  out["description"] = store.spec().description;
  out["spec"] = info.spec_json;
  out["axes"] = axes_json(store.spec());
  const GridSearch* grid = store.spec().grid();
  out["seeds"] = grid ? grid->seeds.size() : 0;
  out["sim_version"] = info.sim_version;
  out["created_at"] = info.created_at;
  out["updated_at"] = info.updated_at;
  out["finished_at"] = time_or_null(info.finished_at);
  out["now"] = now;
  out["state"] = state;
  out["counts"] = {{"total", c.total},
                   {"done", c.done},
                   {"failed", c.failed},
                   {"leased", c.leased},
                   {"pending", c.pending}};
  out["rate"] = rate;
  out["eta_seconds"] =
      state == "running" && rate > 0 ? json(static_cast<double>(left) / rate) : json(nullptr);
  json workers = json::array();
  for (const WorkerRow& w : worker_rows(store)) {
    const auto counted = tally.results.find(w.id);
    workers.push_back({{"id", w.id},
                       {"host", w.host},
                       {"threads", w.threads},
                       {"results", counted == tally.results.end() ? 0 : counted->second},
                       {"sim_version", w.sim_version},
                       {"protocol_version", w.protocol_version},
                       {"first_seen", w.first_seen},
                       {"last_seen", w.last_seen},
                       {"seconds_since_seen", std::max(0.0, now - w.last_seen)}});
  }
  out["workers"] = std::move(workers);
  json runs = json::array();
  for (const ProvenanceRow& p : provenance_rows(store)) {
    runs.push_back({{"id", p.id},
                    {"event", p.event},
                    {"started_at", p.started_at},
                    {"ended_at", time_or_null(p.ended_at)},
                    {"release", p.release},
                    {"sim_version", p.sim_version},
                    {"protocol_version", p.protocol_version},
                    {"compiler", p.compiler},
                    {"cxx_flags", p.cxx_flags},
                    {"command_line", p.command_line},
                    {"host", p.host},
                    {"pid", p.pid},
                    {"jobs_added", p.jobs_added},
                    {"requeued", p.requeued},
                    {"endpoint", p.endpoint ? json(*p.endpoint) : json(nullptr)}});
  }
  out["provenance"] = std::move(runs);
  json failed = json::array();
  for (const FailedJob& f : failed_jobs(store, kFailedShown)) {
    failed.push_back({{"id", f.id}, {"key", f.key}, {"attempts", f.attempts}, {"error", f.error}});
  }
  out["failed"] = {{"total", c.failed}, {"jobs", std::move(failed)}};
  return out;
}

std::string cells_json_text(Store& store) {
  return format_table(query_cells(store), Format::json);
}

namespace {

// x, y and the pinned axes a heatmap request names (each checked against the spec later).
struct HeatmapRequest {
  std::string x, y;
  std::vector<std::pair<std::string, std::string>> fixed;
};

HeatmapRequest heatmap_request(const Params& params) {
  allow_only(params, {"x", "y", "fix"}, "heatmap");
  HeatmapRequest r;
  for (const auto& [name, value] : params) {
    if (name == "x") r.x = value;
    if (name == "y") r.y = value;
    if (name == "fix") {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == value.size()) {
        throw ApiError(400, "fix must be AXIS=VALUE (e.g. fix=groups=3), not \"" + value + "\".");
      }
      r.fixed.emplace_back(value.substr(0, eq), value.substr(eq + 1));
    }
  }
  if (params.count("x") > 1 || params.count("y") > 1) {
    throw ApiError(400, "give x and y at most once each.");
  }
  return r;
}

// The grid of `swarmgrid heatmap`, or none while the slice has no results.
std::optional<Heatmap> heatmap_or_empty(Store& store, const HeatmapRequest& r) {
  try {
    return build_heatmap(store, r.x, r.y, r.fixed);
  } catch (const std::invalid_argument& e) {
    // A live search starts empty: a slice without results is an empty grid. Every other
    // refusal (unknown axis, bad value, unpinned axis) is the client's to fix.
    if (e.what() != store.path() + " has no results for this heatmap yet.") {
      throw ApiError(400, api_wording(e.what()));
    }
  }
  return std::nullopt;
}

// The heatmap's axes, each with its values in drawing order, and the pinned values.
struct HeatmapAxes {
  const AxisField* x = nullptr;
  const AxisField* y = nullptr;
  std::vector<Value> xs, ys;
  std::vector<std::pair<const AxisField*, Value>> pins;
};

HeatmapAxes heatmap_axes(const Spec& spec, const HeatmapRequest& r) {
  HeatmapAxes a;
  a.x = &field_or_400(spec, r.x.empty() ? grid_axes(spec)[0].fields[0].column : r.x, "x");
  a.y = &field_or_400(spec, r.y.empty() ? grid_axes(spec)[1].fields[0].column : r.y, "y");
  for (const auto& [name, text] : r.fixed) {
    const AxisField& f = field_or_400(spec, name, "fix");
    a.pins.emplace_back(&f, value_on(f, text, "fix=" + name));
  }
  a.xs = a.x->values;
  a.ys = a.y->values;
  std::sort(a.xs.begin(), a.xs.end());
  std::sort(a.ys.begin(), a.ys.end());
  return a;
}

// The index of `v` in `values`, or -1.
int index_of(const std::vector<Value>& values, const json& v, FieldKind kind) {
  int found = -1;
  for (size_t i = 0; i < values.size(); ++i) {
    if (v == values[i].to_json(kind)) found = static_cast<int>(i);
  }
  return found;
}

// Every cell of the slice with its `query cells` statistics and its place in the grid; adds
// the cells' results to `results`.
json heatmap_cells_json(Store& store, const Heatmap& h, const HeatmapAxes& a, int64_t& results) {
  const Table table = query_cells(store);
  const size_t cx = column_index(table, a.x->column), cy = column_index(table, a.y->column);
  const size_t cn = column_index(table, "n");
  json cells = json::array();
  for (const auto& row : table.rows) {
    bool in_slice = true;
    for (const auto& [f, v] : a.pins) {
      if (row[column_index(table, f->column)] != v.to_json(f->kind)) in_slice = false;
    }
    if (!in_slice) continue;
    const int ix = index_of(a.xs, row[cx], a.x->kind), iy = index_of(a.ys, row[cy], a.y->kind);
    if (ix < 0 || iy < 0) continue;
    const auto ln = h.ln_cost[static_cast<size_t>(iy)][static_cast<size_t>(ix)];
    if (h.n[static_cast<size_t>(iy)][static_cast<size_t>(ix)] != row[cn].get<int64_t>()) {
      throw std::runtime_error("the heatmap and the cell table disagree on a cell's n.");
    }
    json cell = stats_json(table, row);
    cell["ix"] = ix;
    cell["iy"] = iy;
    cell["ln_mean_cost"] = ln ? json(*ln) : json(nullptr);
    results += row[cn].get<int64_t>();
    cells.push_back(std::move(cell));
  }
  return cells;
}

}  // namespace

json heatmap_json(Store& store, const Params& params) {
  const HeatmapRequest request = heatmap_request(params);
  const Spec& spec = store.spec();
  ReadSnapshot snapshot(store);  // the grid and the statistics from the same commits
  const std::optional<Heatmap> h = heatmap_or_empty(store, request);
  const HeatmapAxes a = heatmap_axes(spec, request);
  json out;
  out["x"] = {{"column", a.x->column}, {"field", a.x->field}, {"values", values_json(*a.x, a.xs)}};
  out["y"] = {{"column", a.y->column}, {"field", a.y->field}, {"values", values_json(*a.y, a.ys)}};
  json pinned = json::object();
  for (const auto& [f, v] : a.pins) pinned[f->column] = v.to_json(f->kind);
  out["fixed"] = pinned;
  out["diagonal"] = (a.x->column == "vl2" && a.y->column == "vr2") ||
                    (a.x->column == "vr2" && a.y->column == "vl2");
  json colours = json::array();
  for (int i = 0; i < 10; ++i) colours.push_back(hex_colour(viridis(i / 9.0)));
  out["colours"] = std::move(colours);
  int64_t results = 0;
  if (h) {
    out["cells"] = heatmap_cells_json(store, *h, a, results);
    const auto [lo, hi] = ln_cost_range(*h);
    out["ln_range"] = {lo, hi};
    out["title"] = h->title;
    out["best"] = h->best_x >= 0 ? json{{"ix", h->best_x}, {"iy", h->best_y}} : json(nullptr);
  } else {
    out["cells"] = json::array();
    out["ln_range"] = {0.0, 1.0};
    out["title"] = spec.name + ": ln(mean cost), no results yet";
    out["best"] = nullptr;
  }
  out["results"] = results;
  return out;
}

json cell_json(Store& store, const Params& params, const Table& cells) {
  const Spec& spec = store.spec();
  const auto fields = spec.fields();
  std::vector<std::optional<Value>> wanted(fields.size());
  for (const auto& [name, text] : params) {
    const AxisField& f = field_or_400(spec, name, name);
    const size_t i =
        static_cast<size_t>(std::find(fields.begin(), fields.end(), &f) - fields.begin());
    if (params.count(name) > 1) throw ApiError(400, "give " + name + " once.");
    wanted[i] = value_on(f, text, name);
  }
  // Every axis with more than one value must be named (one field of a zipped axis is enough).
  for (const Axis& axis : grid_axes(spec)) {
    if (axis.size() <= 1) continue;
    bool named = false;
    for (const AxisField& f : axis.fields) {
      const size_t i =
          static_cast<size_t>(std::find(fields.begin(), fields.end(), &f) - fields.begin());
      named = named || wanted[i].has_value();
    }
    if (!named) {
      throw ApiError(400, "name the cell's value on every axis: " + axis.fields[0].column +
                              " is missing (e.g. " + axis.fields[0].column + "=" +
                              axis.fields[0].values[0].str() + ").");
    }
  }
  std::vector<int64_t> ids;
  for (const Job& job : store.jobs()) {
    bool match = true;
    for (size_t i = 0; i < fields.size() && match; ++i) {
      if (wanted[i] && job.values[i] != *wanted[i]) match = false;
    }
    if (match) ids.push_back(job.index);
  }
  const GridSearch* grid = spec.grid();
  if (ids.size() > (grid ? grid->seeds.size() : 0)) {
    throw ApiError(400, "these values name " + std::to_string(ids.size()) +
                            " jobs, more than one cell's; name every axis.");
  }
  json out;
  json values = json::object();
  for (size_t i = 0; i < fields.size(); ++i) {
    const Value& v = ids.empty() ? *wanted[i] : store.jobs()[static_cast<size_t>(ids[0])].values[i];
    values[fields[i]->column] = v.to_json(fields[i]->kind);
  }
  out["cell"] = values;
  out["stats"] = nullptr;
  for (const auto& row : cells.rows) {
    bool same = true;
    for (size_t i = 0; i < fields.size() && same; ++i) {
      same = row[column_index(cells, fields[i]->column)] == values[fields[i]->column];
    }
    if (same) out["stats"] = stats_json(cells, row);
  }
  json jobs = json::array();
  for (const JobAndResult& r : job_result_rows(store, ids)) {
    json j = {{"id", r.id},
              {"seed", r.seed},
              {"state", to_string(r.state)},
              {"attempts", r.attempts},
              {"error", r.error.empty() ? json(nullptr) : json(r.error)}};
    if (r.has_result) {
      j["cost"] = r.cost;
      j["d"] = r.d;
      j["u"] = r.u;
      j["pc"] = r.pc;
      j["wall_seconds"] = r.wall_seconds;
      j["worker"] = r.worker;
      j["committed_at"] = r.committed_at;
    }
    jobs.push_back(std::move(j));
  }
  out["jobs"] = std::move(jobs);
  out["series"] = spec.series_every > 0;
  return out;
}

json job_json(Store& store, int64_t id) {
  const Spec& spec = store.spec();
  const Job& job = job_or_404(store, id);
  ReadSnapshot snapshot(store);
  const auto rows = job_result_rows(store, {id});
  if (rows.empty()) throw ApiError(404, "job " + std::to_string(id) + " is not in the file.");
  const JobAndResult& r = rows[0];
  json out;
  out["id"] = id;
  out["key"] = job_key(spec, job);
  json values = json::object();
  const auto fields = spec.fields();
  for (size_t i = 0; i < fields.size(); ++i)
    values[fields[i]->column] = job.values[i].to_json(fields[i]->kind);
  out["values"] = values;
  out["seed"] = job.seed;
  out["state"] = to_string(r.state);
  out["attempts"] = r.attempts;
  out["error"] = r.error.empty() ? json(nullptr) : json(r.error);
  out["lease_holder"] = r.lease_holder.empty() ? json(nullptr) : json(r.lease_holder);
  out["scenario"] = job_scenario_json(spec, job.values);
  if (r.has_result) {
    json groups = json::parse(r.groups_json, nullptr, false);
    out["result"] = {{"cost", r.cost},
                     {"d", r.d},
                     {"u", r.u},
                     {"pc", r.pc},
                     {"groups", groups.is_discarded() ? json(nullptr) : groups},
                     {"steps", r.steps},
                     {"wall_seconds", r.wall_seconds},
                     {"worker", r.worker},
                     {"worker_host", r.worker_host},
                     {"committed_at", r.committed_at}};
  } else {
    out["result"] = nullptr;
  }
  out["series_every"] = spec.series_every;
  json t = json::array(), d = json::array(), u = json::array(), pc = json::array(),
       pcg = json::array();
  for (const JobSeriesPoint& p : job_series(store, id)) {
    t.push_back(p.t);
    d.push_back(p.d);
    u.push_back(p.u);
    pc.push_back(p.pc);
    json g = json::parse(p.pc_groups_json, nullptr, false);
    pcg.push_back(g.is_discarded() ? json(nullptr) : g);
  }
  out["series"] = {{"t", t}, {"d", d}, {"u", u}, {"pc", pc}, {"pc_groups", pcg}};
  return out;
}

json strategy_json(Store& store, const Params& params) {
  allow_only(params, {"from", "limit"}, "strategy");
  const Spec& spec = store.spec();
  const MethodSearch* search = spec.method_search();
  if (search == nullptr) {
    throw ApiError(404, "search \"" + spec.name +
                            "\" is a grid search: only a method search has strategy states.");
  }
  int64_t from = 0, limit = kStrategyStepsDefault;
  if (const auto f = params.find("from"); f != params.end()) from = parse_id(f->second, "from");
  if (const auto l = params.find("limit"); l != params.end()) {
    limit = parse_id(l->second, "limit");
    if (limit < 1 || limit > kStrategyStepsMax) {
      throw ApiError(400, "limit must be 1 to " + std::to_string(kStrategyStepsMax) + ", not " +
                              l->second + ".");
    }
  }
  ReadSnapshot snapshot(store);  // the count and the rows from the same commits
  json space = json::array();
  for (const SpaceField& f : search->space) {
    space.push_back(
        {{"column", f.axis.column}, {"field", f.axis.field}, {"min", f.min}, {"max", f.max}});
  }
  json steps = json::array();
  for (const StrategyStateRow& r : strategy_state_rows(store, from, limit)) {
    steps.push_back({{"step", r.step},
                     {"first_job", r.first_job},
                     {"jobs", r.jobs},
                     {"finished", r.finished},
                     {"simulations_used", r.simulations_used},
                     {"best_candidate", r.best_candidate ? json(*r.best_candidate) : json(nullptr)},
                     {"created_at", r.created_at},
                     {"state", strategy::state_summary(r.state)}});
  }
  return {{"method", search->method_name()},
          {"space", std::move(space)},
          {"total", strategy_state_count(store)},
          {"from", from},
          {"limit", limit},
          {"steps", std::move(steps)}};
}

}  // namespace swarmgrid::serve
