// `swarmgrid report`: figures, CSVs and report.md from grid and validation databases.

#include "report/report.h"

#include <cairo.h>
#include <sqlite3.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "analysis/query.h"
#include "common/version.h"
#include "render/render.h"
#include "sim/version.h"
#include "sim/world.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

// A read-only statement on a store's connection.
class Stmt {
 public:
  Stmt(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
      throw std::runtime_error(std::string("SQLite error: ") + sqlite3_errmsg(db) + ".");
    }
  }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  ~Stmt() { sqlite3_finalize(stmt_); }
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("SQLite error: ") + sqlite3_errmsg(db_) + ".");
  }
  bool null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  int64_t i64(int i) const { return sqlite3_column_int64(stmt_, i); }
  double dbl(int i) const { return sqlite3_column_double(stmt_, i); }
  std::string text(int i) const {
    const auto* p = sqlite3_column_text(stmt_, i);
    return p ? reinterpret_cast<const char*>(p) : "";
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

std::string shortest(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string utc(double unix_seconds) {
  return unix_seconds <= 0 ? "—" : utc_text(unix_seconds);
}

std::string duration_text(double s) {
  if (s < 120) return fixed(s, 1) + " s";
  if (s < 7200) return fixed(s / 60, 1) + " min";
  return fixed(s / 3600, 2) + " h";
}

ValidationRow::Stat stat_of(const std::vector<double>& v) {
  ValidationRow::Stat s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  const double mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  s.mean = mean;
  s.std = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Line plots of mean ± std over time, one panel per (groups, bollards), one line per robots
// per group.

std::string tick_text(double v) {
  char buf[32];
  if (std::abs(v) >= 1e5) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

void write_metric_figure(const std::vector<ValidationRow>& rows, bool pc, const std::string& path) {
  std::vector<int> groups;
  std::vector<bool> bollards;
  std::vector<int> rpgs;
  double t_max = 0, y_max = 0;
  for (const ValidationRow& r : rows) {
    if (std::find(groups.begin(), groups.end(), r.groups) == groups.end())
      groups.push_back(r.groups);
    if (std::find(bollards.begin(), bollards.end(), r.bollards) == bollards.end())
      bollards.push_back(r.bollards);
    if (std::find(rpgs.begin(), rpgs.end(), r.robots_per_group) == rpgs.end())
      rpgs.push_back(r.robots_per_group);
    if (!r.t.empty()) t_max = std::max(t_max, r.t.back());
    const auto& m = pc ? r.pc_mean : r.u_mean;
    const auto& s = pc ? r.pc_std : r.u_std;
    for (size_t i = 0; i < m.size(); ++i) y_max = std::max(y_max, m[i] + s[i]);
  }
  std::sort(groups.begin(), groups.end());
  std::sort(bollards.begin(), bollards.end());
  std::sort(rpgs.begin(), rpgs.end());
  if (pc) y_max = 1.0;
  if (!(y_max > 0)) y_max = 1;
  if (!(t_max > 0)) t_max = 1;

  const int pw = 520, ph = 330, top = 50, legend = 64;
  const int cols = static_cast<int>(bollards.size()), nrows = static_cast<int>(groups.size());
  const int width = cols * pw, height = top + nrows * ph + legend;
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr,
          pc ? "Clustered proportion pc(t): mean ± std over trials"
             : "Group second moment u(t): mean ± std over trials",
          width / 2.0, 16, 0.5, 0.0, 17);

  for (int gi = 0; gi < nrows; ++gi) {
    for (int bi = 0; bi < cols; ++bi) {
      const double ox = bi * pw, oy = top + gi * ph;
      const double l = ox + 80, r = ox + pw - 20, t = oy + 30, b = oy + ph - 50;
      auto X = [&](double v) { return l + (r - l) * v / t_max; };
      auto Y = [&](double v) { return b - (b - t) * v / y_max; };
      cairo_set_source_rgb(cr, 0, 0, 0);
      text_at(cr,
              std::to_string(groups[static_cast<size_t>(gi)]) + " groups, " +
                  (bollards[static_cast<size_t>(bi)] ? "with bollards" : "no bollards"),
              (l + r) / 2, oy + 8, 0.5, 0.0, 14);
      cairo_set_line_width(cr, 1);
      cairo_rectangle(cr, l, t, r - l, b - t);
      cairo_stroke(cr);
      for (double v : nice_ticks(0, t_max, 6)) {
        cairo_move_to(cr, X(v), b);
        cairo_line_to(cr, X(v), b + 5);
        cairo_stroke(cr);
        text_at(cr, tick_text(v), X(v), b + 8, 0.5, 0.0, 11);
      }
      for (double v : nice_ticks(0, y_max, 5)) {
        cairo_move_to(cr, l, Y(v));
        cairo_line_to(cr, l - 5, Y(v));
        cairo_stroke(cr);
        text_at(cr, tick_text(v), l - 8, Y(v), 1.0, 0.5, 11);
      }
      text_at(cr, "t (s)", (l + r) / 2, b + 26, 0.5, 0.0, 12);
      cairo_save(cr);
      cairo_translate(cr, ox + 18, (t + b) / 2);
      cairo_rotate(cr, -kPi / 2);
      text_at(cr, pc ? "pc" : "u", 0, 0, 0.5, 0.5, 13);
      cairo_restore(cr);

      cairo_save(cr);
      cairo_rectangle(cr, l, t, r - l, b - t);
      cairo_clip(cr);
      for (const ValidationRow& row : rows) {
        if (row.groups != groups[static_cast<size_t>(gi)] ||
            row.bollards != bollards[static_cast<size_t>(bi)] || row.t.empty())
          continue;
        const auto k = std::find(rpgs.begin(), rpgs.end(), row.robots_per_group) - rpgs.begin();
        const Rgb c = group_colour(static_cast<int>(k));
        const auto& m = pc ? row.pc_mean : row.u_mean;
        const auto& s = pc ? row.pc_std : row.u_std;
        // Spread band, then the mean line over it.
        cairo_new_path(cr);
        for (size_t i = 0; i < m.size(); ++i) cairo_line_to(cr, X(row.t[i]), Y(m[i] + s[i]));
        for (size_t i = m.size(); i-- > 0;) cairo_line_to(cr, X(row.t[i]), Y(m[i] - s[i]));
        cairo_close_path(cr);
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.18);
        cairo_fill(cr);
        cairo_new_path(cr);
        for (size_t i = 0; i < m.size(); ++i) cairo_line_to(cr, X(row.t[i]), Y(m[i]));
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_set_line_width(cr, 1.6);
        cairo_stroke(cr);
      }
      cairo_restore(cr);
    }
  }
  // Legend: robots per group.
  double lx = 20;
  const double ly = top + nrows * ph + 18.0;
  cairo_set_source_rgb(cr, 0, 0, 0);
  text_at(cr, "robots per group:", lx, ly, 0.0, 0.5, 13);
  lx += 140;
  for (size_t k = 0; k < rpgs.size(); ++k) {
    const Rgb c = group_colour(static_cast<int>(k));
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
    cairo_set_line_width(cr, 3);
    cairo_move_to(cr, lx, ly);
    cairo_line_to(cr, lx + 28, ly);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, std::to_string(rpgs[k]), lx + 34, ly, 0.0, 0.5, 13);
    lx += 80;
  }
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  text_at(cr, "line: mean; band: ± one standard deviation over trials", 20, ly + 24, 0.0, 0.5, 12);
  cairo_destroy(cr);
  cairo_surface_flush(surface);
  const cairo_status_t status = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::invalid_argument("cannot write " + path + ": " + cairo_status_to_string(status) +
                                ".");
  }
}

// ---------------------------------------------------------------------------------------------
// What report.md says about each database.

struct DbSummary {
  std::string path, name, description, release;
  int sim_version = 0, protocol_version = 0;
  Counts counts;
  int runs = 0;
  double created_at = 0, finished_at = 0;
  double wall = 0;         // sum over coordinator runs of their durations, s
  double sim_seconds = 0;  // sum of results.wall_seconds
  std::string compiler, flags, command_line;
  std::vector<WorkerRow> workers;
  nlohmann::json spec_json;
};

DbSummary summarize(Store& store) {
  DbSummary s;
  s.path = store.path();
  const SearchInfo info = store.search_info();
  s.name = info.name;
  s.description = store.spec().description;
  s.sim_version = info.sim_version;
  s.created_at = info.created_at;
  s.finished_at = info.finished_at;
  s.counts = store.counts();
  s.workers = store.workers();
  s.spec_json = spec_to_json(store.spec());
  {
    Stmt q(store.db(), "SELECT swarmgrid_release, protocol_version FROM searches WHERE id = 1");
    if (q.step()) {
      s.release = q.text(0);
      s.protocol_version = static_cast<int>(q.i64(1));
    }
  }
  {
    // A killed run has no ended_at: it lasted until its last committed result.
    Stmt q(store.db(),
           "SELECT p.started_at, p.ended_at, (SELECT MAX(committed_at) FROM results r WHERE "
           "r.run_id = p.id), p.compiler, p.cxx_flags, p.command_line FROM provenance p ORDER "
           "BY p.id");
    while (q.step()) {
      ++s.runs;
      const double start = q.dbl(0);
      double end = q.null(1) ? (q.null(2) ? start : q.dbl(2)) : q.dbl(1);
      s.wall += std::max(0.0, end - start);
      s.compiler = q.text(3);
      s.flags = q.text(4);
      s.command_line = q.text(5);
    }
  }
  {
    Stmt q(store.db(), "SELECT COALESCE(SUM(wall_seconds), 0) FROM results");
    if (q.step()) s.sim_seconds = q.dbl(0);
  }
  return s;
}

std::string md_escape(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n')
      out += ' ';
    else
      out += c;
  }
  return out;
}

// Where the grid's low cost lies, relative to the diagonal vl2 = vr2.
struct GridFacts {
  bool present = false;
  std::string best;  // "(−0.7, −1)"
  double best_ln = 0;
  bool best_is_paper = false;
  int paper_rank = 0;  // 1 = best; 0 when the paper's cell is not in the grid
  int cells = 0;
  int low_cells = 0, low_above = 0;  // lowest quartile of cells and how many have vl2 > vr2
  double mean_above = 0, mean_below = 0, mean_diag = 0;  // mean ln cost per region
  int n_above = 0, n_below = 0, n_diag = 0;
  double seeds_min = 0, seeds_max = 0;
  // The paper's cell against the best one, in mean cost: how much higher, and in standard
  // errors of the difference (sem_cost of both cells). Unset when either cell is missing.
  std::optional<double> paper_excess;  // paper_mean / best_mean − 1
  std::optional<double> paper_z;       // (paper_mean − best_mean) / √(sem_best² + sem_paper²)
};

// mean_cost and sem_cost of the cell (x, y) of `cells` (query_cells), if it is there.
std::optional<std::pair<double, double>> cell_cost(const Table& cells, const Heatmap& h, double x,
                                                   double y) {
  const auto column = [&](const std::string& name) {
    const auto it = std::find(cells.columns.begin(), cells.columns.end(), name);
    return it == cells.columns.end() ? -1 : static_cast<int>(it - cells.columns.begin());
  };
  const int cx = column(h.x_label), cy = column(h.y_label), cm = column("mean_cost"),
            cs = column("sem_cost");
  if (cx < 0 || cy < 0 || cm < 0 || cs < 0) return std::nullopt;
  for (const auto& row : cells.rows) {
    if (!row[cx].is_number() || !row[cy].is_number()) continue;
    if (std::abs(row[cx].get<double>() - x) > 1e-9 || std::abs(row[cy].get<double>() - y) > 1e-9)
      continue;
    if (!row[cm].is_number()) return std::nullopt;
    return std::pair{row[cm].get<double>(), row[cs].is_number() ? row[cs].get<double>() : 0.0};
  }
  return std::nullopt;
}

GridFacts grid_facts(const Heatmap& h, const Table& cells_table) {
  GridFacts f;
  f.present = true;
  struct Cell {
    double x, y, ln;
  };
  std::vector<Cell> cells;
  int64_t nmin = std::numeric_limits<int64_t>::max(), nmax = 0;
  for (size_t iy = 0; iy < h.y_values.size(); ++iy) {
    for (size_t ix = 0; ix < h.x_values.size(); ++ix) {
      if (!h.ln_cost[iy][ix]) continue;
      cells.push_back({h.x_values[ix].to_double(), h.y_values[iy].to_double(), *h.ln_cost[iy][ix]});
      nmin = std::min(nmin, h.n[iy][ix]);
      nmax = std::max(nmax, h.n[iy][ix]);
    }
  }
  f.cells = static_cast<int>(cells.size());
  f.seeds_min = static_cast<double>(cells.empty() ? 0 : nmin);
  f.seeds_max = static_cast<double>(nmax);
  if (h.best_x >= 0) {
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "(" + std::string.
    f.best = "(";
    f.best += h.x_values[static_cast<size_t>(h.best_x)].str();
    f.best += ", ";
    f.best += h.y_values[static_cast<size_t>(h.best_y)].str();
    f.best += ")";
    if (auto v = h.ln_cost[static_cast<size_t>(h.best_y)][static_cast<size_t>(h.best_x)]) {
      f.best_ln = *v;
    }
    const double bx = h.x_values[static_cast<size_t>(h.best_x)].to_double(),
                 by = h.y_values[static_cast<size_t>(h.best_y)].to_double();
    f.best_is_paper = std::abs(bx + 0.7) < 1e-9 && std::abs(by + 1.0) < 1e-9;
    const auto best = cell_cost(cells_table, h, bx, by);
    const auto paper = cell_cost(cells_table, h, -0.7, -1.0);
    if (best && paper && best->first > 0) {
      f.paper_excess = paper->first / best->first - 1;
      const double se = std::hypot(best->second, paper->second);
      if (se > 0) f.paper_z = (paper->first - best->first) / se;
    }
  }
  std::vector<Cell> sorted = cells;
  std::sort(sorted.begin(), sorted.end(), [](const Cell& a, const Cell& b) { return a.ln < b.ln; });
  for (size_t i = 0; i < sorted.size(); ++i) {
    if (std::abs(sorted[i].x + 0.7) < 1e-9 && std::abs(sorted[i].y + 1.0) < 1e-9) {
      f.paper_rank = static_cast<int>(i) + 1;
    }
  }
  f.low_cells = std::max(1, f.cells / 4);
  if (f.cells == 0) f.low_cells = 0;
  for (int i = 0; i < f.low_cells; ++i) {
    if (sorted[static_cast<size_t>(i)].x > sorted[static_cast<size_t>(i)].y + 1e-9) ++f.low_above;
  }
  double sa = 0, sb = 0, sd = 0;
  for (const Cell& c : cells) {
    if (c.x > c.y + 1e-9) {
      sa += c.ln;
      ++f.n_above;
    } else if (c.x < c.y - 1e-9) {
      sb += c.ln;
      ++f.n_below;
    } else {
      sd += c.ln;
      ++f.n_diag;
    }
  }
  if (f.n_above) f.mean_above = sa / f.n_above;
  if (f.n_below) f.mean_below = sb / f.n_below;
  if (f.n_diag) f.mean_diag = sd / f.n_diag;
  return f;
}

std::string pct(const ValidationRow::Stat& s) {
  if (!s.mean) return "no series row at that time";
  return fixed(*s.mean * 100, 2) + " % ± " + fixed(*s.std * 100, 2);
}

const ValidationRow* find_row(const std::vector<ValidationRow>& rows, int g, int n, bool b) {
  for (const ValidationRow& r : rows) {
    if (r.groups == g && r.robots_per_group == n && r.bollards == b) return &r;
  }
  return nullptr;
}

// Mean of t_steady over the robots-per-group values of one (groups, bollards).
std::optional<double> mean_steady(const std::vector<ValidationRow>& rows, int g, bool b) {
  double sum = 0;
  int n = 0;
  for (const ValidationRow& r : rows) {
    if (r.groups == g && r.bollards == b && r.t_steady.mean) {
      sum += *r.t_steady.mean;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw std::invalid_argument("cannot write " + path.string() + ".");
}

}  // namespace

ReportKind detect_kind(const Spec& spec, const std::string& path) {
  if (spec.find_field("controller.vl2") != nullptr &&
      spec.find_field("controller.vr2") != nullptr) {
    return ReportKind::grid;
  }
  if (spec.series_every > 0) return ReportKind::validation;
  throw std::invalid_argument(
      path + " holds search \"" + spec.name +
      "\", which is neither a controller grid (axes controller.vl2 and controller.vr2) nor a "
      "validation with a time series (series_every), so there is nothing to report from it.");
}

double area_under(const std::vector<double>& t, const std::vector<double>& v) {
  double a = 0;
  for (size_t i = 1; i < t.size() && i < v.size(); ++i) {
    a += 0.5 * (v[i] + v[i - 1]) * (t[i] - t[i - 1]);
  }
  return a;
}

double time_to_steady(const std::vector<double>& t, const std::vector<double>& pc, double band) {
  if (t.empty() || pc.empty()) return 0;
  const size_t n = std::min(t.size(), pc.size());
  const double final_pc = pc[n - 1];
  // Walk back from the end while pc stays inside the band: the first time of that tail.
  size_t k = n - 1;
  while (k > 0 && std::abs(pc[k - 1] - final_pc) <= band) --k;
  return t[k];
}

std::vector<ValidationRow> validation_rows(Store& store) {
  const Spec& spec = store.spec();
  struct Trial {
    std::vector<double> t, u, pc;
    double final_u = 0;
  };
  std::map<int64_t, Trial> trials;
  {
    Stmt q(store.db(), "SELECT job_id, u FROM results ORDER BY job_id");
    while (q.step()) trials[q.i64(0)].final_u = q.dbl(1);
  }
  {
    Stmt q(store.db(), "SELECT job_id, t, u, pc FROM series ORDER BY job_id, t");
    while (q.step()) {
      auto it = trials.find(q.i64(0));
      if (it == trials.end()) continue;  // a series without a result cannot happen; skip it
      it->second.t.push_back(q.dbl(1));
      it->second.u.push_back(q.dbl(2));
      it->second.pc.push_back(q.dbl(3));
    }
  }
  using Key = std::tuple<int, int, bool>;
  std::map<Key, std::vector<const Trial*>> configs;
  for (const auto& [id, trial] : trials) {
    if (trial.t.empty()) continue;
    const sim::Scenario s = job_scenario(spec, store.jobs().at(static_cast<size_t>(id)));
    configs[Key{s.groups, s.robots_per_group, s.bollards}].push_back(&trial);
  }
  std::vector<ValidationRow> rows;
  for (const auto& [key, list] : configs) {
    ValidationRow r;
    std::tie(r.groups, r.robots_per_group, r.bollards) = key;
    r.trials = static_cast<int64_t>(list.size());
    auto at_time = [&](double when) {
      std::vector<double> v;
      for (const Trial* tr : list) {
        for (size_t i = 0; i < tr->t.size(); ++i) {
          if (std::abs(tr->t[i] - when) < 1e-6) v.push_back(tr->pc[i]);
        }
      }
      // Only when every trial has a row at that time.
      return v.size() == list.size() ? stat_of(v) : ValidationRow::Stat{};
    };
    r.pc_600 = at_time(600);
    r.pc_1200 = at_time(1200);
    r.pc_1800 = at_time(1800);
    r.pc_2400 = at_time(2400);
    std::vector<double> fu, cd, ts;
    for (const Trial* tr : list) {
      fu.push_back(tr->final_u);
      cd.push_back(area_under(tr->t, tr->u));
      ts.push_back(time_to_steady(tr->t, tr->pc));
    }
    r.final_u = stat_of(fu);
    r.cum_dispersion = stat_of(cd);
    r.t_steady = stat_of(ts);
    size_t n = std::numeric_limits<size_t>::max();
    for (const Trial* tr : list) n = std::min(n, tr->t.size());
    for (size_t i = 0; i < n; ++i) {
      std::vector<double> u, pc;
      for (const Trial* tr : list) {
        u.push_back(tr->u[i]);
        pc.push_back(tr->pc[i]);
      }
      const auto su = stat_of(u), sp = stat_of(pc);
      r.t.push_back(list.front()->t[i]);
      r.u_mean.push_back(*su.mean);
      r.u_std.push_back(*su.std);
      r.pc_mean.push_back(*sp.mean);
      r.pc_std.push_back(*sp.std);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string validation_csv(const std::vector<ValidationRow>& rows) {
  std::ostringstream out;
  out << "groups,robots_per_group,bollards,trials";
  for (const char* c :
       {"pc_600", "pc_1200", "pc_1800", "pc_2400", "final_u", "cum_dispersion", "t_steady"}) {
    out << ',' << c << "_mean," << c << "_std";
  }
  out << '\n';
  auto put = [&out](const ValidationRow::Stat& s) {
    out << ',' << (s.mean ? shortest(*s.mean) : "") << ',' << (s.std ? shortest(*s.std) : "");
  };
  for (const ValidationRow& r : rows) {
    out << r.groups << ',' << r.robots_per_group << ',' << (r.bollards ? 1 : 0) << ',' << r.trials;
    for (const auto* s : {&r.pc_600, &r.pc_1200, &r.pc_1800, &r.pc_2400, &r.final_u,
                          &r.cum_dispersion, &r.t_steady}) {
      put(*s);
    }
    out << '\n';
  }
  return out.str();
}

std::vector<std::string> write_report(const ReportOptions& o) {
  if (o.dbs.empty()) throw std::invalid_argument("give at least one --db FILE to report on.");
  if (o.out_dir.empty()) throw std::invalid_argument("--out DIR is required.");
  std::string notes;
  if (!o.notes_file.empty()) {
    std::ifstream in(o.notes_file);
    if (!in) throw std::invalid_argument("cannot read the notes file " + o.notes_file + ".");
    std::stringstream s;
    s << in.rdbuf();
    notes = s.str();
  }

  // Open every database first, so that a bad one is refused before anything is written.
  std::optional<Store> grid, validation;
  for (const std::string& path : o.dbs) {
    Store store = Store::open_existing(path, false);
    const ReportKind kind = detect_kind(store.spec(), path);
    std::optional<Store>& slot = kind == ReportKind::grid ? grid : validation;
    if (slot) {
      throw std::invalid_argument(
          std::string("two ") + (kind == ReportKind::grid ? "grid" : "validation") +
          " databases given (" + slot->path() + " and " + path + "); give at most one of each.");
    }
    slot.emplace(std::move(store));
  }
  std::optional<Heatmap> heatmap;
  if (grid) {
    if (grid->counts().done == 0) {
      throw std::invalid_argument(grid->path() + " has no results yet: nothing to draw.");
    }
    heatmap = build_heatmap(*grid, "controller.vl2", "controller.vr2", {});
  }

  const fs::path dir = o.out_dir;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw std::invalid_argument("cannot create the output directory " + o.out_dir + ": " +
                                (ec ? ec.message() : "not a directory") + ".");
  }
  std::vector<std::string> written;
  auto file = [&](const std::string& name) {
    written.push_back(name);
    return (dir / name).string();
  };

  std::optional<DbSummary> grid_sum, val_sum;
  GridFacts gf;
  if (grid) {
    grid_sum = summarize(*grid);
    write_heatmap_figure(*heatmap, file("heatmap.png"));
    write_heatmap_figure(*heatmap, file("heatmap.svg"));
    const Table cells = query_cells(*grid);
    write_file(file("cells.csv"), format_table(cells, Format::csv));
    gf = grid_facts(*heatmap, cells);
  }
  std::vector<ValidationRow> vrows;
  if (validation) {
    val_sum = summarize(*validation);
    vrows = validation_rows(*validation);
    if (vrows.empty()) {
      throw std::invalid_argument(validation->path() +
                                  " has no results with a time series yet: nothing to plot.");
    }
    write_metric_figure(vrows, false, file("validation_u.png"));
    write_metric_figure(vrows, true, file("validation_pc.png"));
    write_file(file("validation.csv"), validation_csv(vrows));
  }
  if (o.snapshots) {
    sim::World world(o.snapshot_scenario, o.snapshot_seed);
    std::vector<ArenaFrame> frames;
    std::vector<double> times = o.snapshot_times;
    std::sort(times.begin(), times.end());
    for (double t : times) {
      const auto target = static_cast<int64_t>(std::llround(t * 10));
      if (target > o.snapshot_scenario.steps()) break;
      while (world.step_index() < target) world.step();
      frames.push_back(capture_frame(world));
    }
    const sim::Scenario& s = o.snapshot_scenario;
    write_arena_panels(frames, file("snapshots.png"), o.snapshot_panel_px, 3,
                       std::to_string(s.groups) + " groups x " +
                           std::to_string(s.robots_per_group) + " robots" +
                           (s.bollards ? ", bollards" : "") + ", best controller, seed " +
                           std::to_string(o.snapshot_seed));
  }

  // ------------------------------------------------------------------------------ report.md
  std::ostringstream md;
  const BuildInfo& bi = build_info();
  md << "# swarmgrid reproduction of the paper\n\n"
     << "Generated by `swarmgrid report` (swarmgrid " << bi.release << ", sim_version "
     << sim::kSimVersion << ") on " << utc(unix_now())
     << ". Regenerate with\n\n```sh\nswarmgrid report";
  // Paths as typed when relative (they then work from the same directory); an absolute path
  // says only its file name, so that the report does not carry one machine's layout.
  const auto shown = [](const std::string& p) {
    return fs::path(p).is_absolute() ? fs::path(p).filename().string() : p;
  };
  for (const std::string& p : o.dbs) md << " --db " << shown(p);
  md << " --out " << shown(o.out_dir);
  if (!o.notes_file.empty()) md << " --notes " << shown(o.notes_file);
  md << "\n```\n\n";

  md << "## What was run\n\n";
  auto describe = [&md](const char* role, const std::optional<DbSummary>& s) {
    md << "### " << role << "\n\n";
    if (!s) {
      md << "Not in these databases.\n\n";
      return;
    }
    const double jobs_per_s = s->wall > 0 ? static_cast<double>(s->counts.done) / s->wall : 0;
    std::string hosts;
    int threads = 0;
    for (const WorkerRow& w : s->workers) {
      threads += w.threads;
      if (hosts.find(w.host) == std::string::npos) hosts += (hosts.empty() ? "" : ", ") + w.host;
    }
    md << "| | |\n|---|---|\n"
       << "| Database | `" << fs::path(s->path).filename().string() << "` |\n"
       << "| Spec | `" << s->name << "`"
       << (s->description.empty() ? "" : ": " + md_escape(s->description)) << " |\n"
       << "| Jobs | " << s->counts.done << " done of " << s->counts.total << " ("
       << s->counts.failed << " failed, " << s->counts.pending + s->counts.leased << " not run) |\n"
       << "| Versions | swarmgrid " << s->release << ", sim_version " << s->sim_version
       << ", protocol " << s->protocol_version << " |\n"
       << "| Compiler | " << md_escape(s->compiler) << " `" << md_escape(s->flags) << "` |\n"
       << "| Created / finished | " << utc(s->created_at) << " / "
       << (s->finished_at > 0 ? utc(s->finished_at) : "not finished") << " |\n"
       << "| Wall time | " << duration_text(s->wall) << " over " << s->runs << " coordinator run"
       << (s->runs == 1 ? "" : "s") << " (" << fixed(jobs_per_s, 2) << " jobs/s) |\n"
       << "| Simulation time | " << duration_text(s->sim_seconds) << " summed over jobs |\n"
       << "| Workers | " << s->workers.size() << " (" << threads << " threads"
       << (hosts.empty() ? "" : " on " + hosts) << ") |\n"
       << "| Last command | `" << md_escape(s->command_line) << "` |\n\n";
    md << "<details><summary>Full spec</summary>\n\n```json\n"
       << s->spec_json.dump(2) << "\n```\n\n</details>\n\n";
  };
  describe("Controller grid (Fig. 1)", grid_sum);
  describe("Validation (time series)", val_sum);

  md << "## Figures\n\n";
  if (grid) {
    md << "### Fig. 1: ln(mean cost) over (vl2, vr2)\n\n![heatmap](heatmap.png)\n\n"
       << "Ring: the best cell; dashed line: vl2 = vr2. Vector version: "
          "[heatmap.svg](heatmap.svg); numbers: [cells.csv](cells.csv).\n\n";
  } else {
    md << "Fig. 1 (heatmap): not in these databases.\n\n";
  }
  if (o.snapshots) {
    md << "### Fig. 2: snapshots\n\n![snapshots](snapshots.png)\n\n"
       << "One run simulated by the report itself (not stored in a database): "
       << o.snapshot_scenario.groups << " groups × " << o.snapshot_scenario.robots_per_group
       << " robots, " << (o.snapshot_scenario.bollards ? "with" : "without")
       << " bollards, the paper's controller, seed " << o.snapshot_seed
       << ". Squares inside rings are the bollards; the tick on each robot points ahead.\n\n";
  }
  if (validation) {
    md << "### Validation: u(t) and pc(t)\n\n![u](validation_u.png)\n\n![pc](validation_pc.png)\n\n"
       << "Per configuration, [validation.csv](validation.csv) gives pc at 600, 1200, 1800 and "
          "2400 s, the final u, the cumulative dispersion (area under u(t), trapezoid rule over "
          "the stored series, in u·s) and the time to steady state: per trial, the first series "
          "time after which pc stays within "
       << kSteadyBand << " of its final value, then mean and standard deviation over trials.\n\n"
       << "| groups | robots/group | bollards | trials | pc(1800 s) | final u | t steady (s) |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const ValidationRow& r : vrows) {
      md << "| " << r.groups << " | " << r.robots_per_group << " | " << (r.bollards ? "yes" : "no")
         << " | " << r.trials << " | " << pct(r.pc_1800) << " | "
         << (r.final_u.mean ? fixed(*r.final_u.mean, 1) + " ± " + fixed(*r.final_u.std, 1) : "")
         << " | "
         << (r.t_steady.mean ? fixed(*r.t_steady.mean, 0) + " ± " + fixed(*r.t_steady.std, 0) : "")
         << " |\n";
    }
    md << '\n';
  } else {
    md << "Validation figures: not in these databases.\n\n";
  }

  md << "## Paper vs swarmgrid\n\n| | Paper | swarmgrid | |\n|---|---|---|---|\n";
  const std::string missing_grid = "not in these databases";
  if (gf.present) {
    // A different best cell whose lead over the paper's is within two standard errors (the
    // rule used for pc below) is a tie within the seed-to-seed noise, and said so.
    const bool tie = !gf.best_is_paper && gf.paper_z && *gf.paper_z <= 2;
    md << "| Best cell (vl2, vr2) | (−0.7, −1.0) | " << gf.best << ", ln(mean cost) "
       << fixed(gf.best_ln, 3) << "; the paper's cell ranks "
       << (gf.paper_rank > 0 ? std::to_string(gf.paper_rank) + " of " + std::to_string(gf.cells)
                             : std::string("— (not in the grid)"));
    if (!gf.best_is_paper && gf.paper_excess) {
      md << ", its mean cost " << fixed(*gf.paper_excess * 100, 1) << " % higher";
      if (gf.paper_z) md << " (" << fixed(*gf.paper_z, 1) << " standard errors of the difference)";
    }
    md << " | "
       << (gf.best_is_paper ? "agrees"
           : tie            ? "agrees within noise (≤ 2 standard errors)"
                            : "differs")
       << " |\n";
    const bool low_above = gf.low_cells > 0 && gf.low_above * 10 >= gf.low_cells * 9;
    const bool cut = gf.n_above > 0 && gf.n_below > 0 && gf.mean_above < gf.mean_below;
    md << "| Where the cost is low | the region vl2 > vr2, sharp cut-off along vl2 = vr2 | "
       << gf.low_above << " of the " << gf.low_cells
       << " lowest-cost cells (lowest quarter) have vl2 > vr2; mean ln(cost) "
       << fixed(gf.mean_above, 2) << " for vl2 > vr2, " << fixed(gf.mean_diag, 2)
       << " on vl2 = vr2, " << fixed(gf.mean_below, 2) << " for vl2 < vr2 | "
       << (low_above && cut ? "agrees" : "differs") << " |\n";
  } else {
    md << "| Best cell (vl2, vr2) | (−0.7, −1.0) | " << missing_grid << " | |\n"
       << "| Where the cost is low | the region vl2 > vr2, sharp cut-off along vl2 = vr2 | "
       << missing_grid << " | |\n";
  }
  const double paper_pc[2] = {100.00, 99.33};
  const int paper_groups[2] = {3, 5};
  for (int i = 0; i < 2; ++i) {
    md << "| pc at 1800 s, " << paper_groups[i] << " groups × 30, bollards | "
       << fixed(paper_pc[i], 2) << " % | ";
    const ValidationRow* r = validation ? find_row(vrows, paper_groups[i], 30, true) : nullptr;
    if (r && r->pc_1800.mean) {
      // Agreement: within two standard errors of the paper's value, or within 1 point.
      const double m = *r->pc_1800.mean * 100, sd = *r->pc_1800.std * 100;
      const double sem = r->trials > 0 ? sd / std::sqrt(static_cast<double>(r->trials)) : 0;
      const bool ok = std::abs(m - paper_pc[i]) <= std::max(1.0, 2 * sem);
      md << pct(r->pc_1800) << " (" << r->trials << " trials) | " << (ok ? "agrees" : "differs")
         << " |\n";
    } else {
      md << "not in these databases | |\n";
    }
  }
  md << "| Predecessor controller, pc at 1800 s (3 / 5 groups) | 40.22 % / 38.53 % | not run "
        "(reference figures of the predecessor's controller, quoted by the paper) | |\n";
  if (validation) {
    std::vector<int> groups;
    for (const ValidationRow& r : vrows) {
      if (std::find(groups.begin(), groups.end(), r.groups) == groups.end())
        groups.push_back(r.groups);
    }
    std::sort(groups.begin(), groups.end());
    // Bollards slow convergence: mean time to steady state with vs without, per group count.
    std::string slow_text;
    bool slow_all = true, have = false;
    std::map<int, double> delay;
    for (int g : groups) {
      const auto with = mean_steady(vrows, g, true), without = mean_steady(vrows, g, false);
      if (!with || !without) continue;
      have = true;
      delay[g] = *with - *without;
      slow_all = slow_all && *with > *without;
      slow_text += (slow_text.empty() ? "" : "; ") + std::to_string(g) +
                   " groups: " + fixed(*without, 0) + " s without, " + fixed(*with, 0) + " s with";
    }
    md << "| Bollards slow convergence | yes | "
       << (have ? "mean time to steady state " + slow_text
                : std::string("needs runs with and without bollards"))
       << " | " << (have ? (slow_all ? "agrees" : "differs") : "") << " |\n";
    if (delay.count(3) && delay.count(5)) {
      md << "| … more so with 5 groups | yes | delay from bollards " << fixed(delay[3], 0)
         << " s with 3 groups, " << fixed(delay[5], 0) << " s with 5 | "
         << (delay[5] > delay[3] ? "agrees" : "differs") << " |\n";
    } else {
      md << "| … more so with 5 groups | yes | needs 3- and 5-group runs with and without bollards "
            "| |\n";
    }
    int reached = 0, total = 0;
    for (const ValidationRow& r : vrows) {
      ++total;
      // Reached: the steady tail covers at least the last quarter of the run.
      if (r.t_steady.mean && !r.t.empty() && *r.t_steady.mean <= 0.75 * r.t.back()) ++reached;
    }
    md << "| Steady state reached | yes | " << reached << " of " << total
       << " configurations settle (pc within " << kSteadyBand
       << " of its final value) before the last quarter of the run | "
       << (reached == total ? "agrees" : "differs") << " |\n";
    // Larger groups take slightly longer: t_steady at the largest vs the smallest group size.
    int longer = 0, pairs = 0;
    std::string sizes;
    for (int g : groups) {
      for (bool b : {false, true}) {
        const ValidationRow* lo = nullptr;
        const ValidationRow* hi = nullptr;
        for (const ValidationRow& r : vrows) {
          if (r.groups != g || r.bollards != b || !r.t_steady.mean) continue;
          if (!lo || r.robots_per_group < lo->robots_per_group) lo = &r;
          if (!hi || r.robots_per_group > hi->robots_per_group) hi = &r;
        }
        if (!lo || lo == hi) continue;
        ++pairs;
        if (*hi->t_steady.mean > *lo->t_steady.mean) ++longer;
        sizes += (sizes.empty() ? "" : "; ") + std::to_string(g) + "g" + (b ? "+b" : "") + ": " +
                 fixed(*lo->t_steady.mean, 0) + " s (" + std::to_string(lo->robots_per_group) +
                 "/group) → " + fixed(*hi->t_steady.mean, 0) + " s (" +
                 std::to_string(hi->robots_per_group) + "/group)";
      }
    }
    md << "| Larger groups take slightly longer | yes | "
       << (pairs ? std::to_string(longer) + " of " + std::to_string(pairs) +
                       " (groups, bollards) settings take longer at the largest size: " + sizes
                 : std::string("needs several group sizes"))
       << " | " << (pairs ? (longer * 2 > pairs ? "agrees" : "differs") : "") << " |\n";
  } else {
    for (const char* q : {"Bollards slow convergence", "… more so with 5 groups",
                          "Steady state reached", "Larger groups take slightly longer"}) {
      md << "| " << q << " | yes | not in these databases | |\n";
    }
  }
  md << "\n\"agrees\"/\"differs\" are computed from the data by fixed rules (docs/report.md); the "
        "model is never tuned to move a number.\n\n";
  if (!notes.empty()) md << "## Discussion\n\n" << notes << (notes.back() == '\n' ? "" : "\n");
  write_file(file("report.md"), md.str());
  return written;
}

}  // namespace swarmgrid
