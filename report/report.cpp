// `swarmgrid report`: figures, CSVs and report.md from grid and validation databases. The
// orchestrator: every step is one call; the statistics live in analysis/, the drawing in
// render/, the text of report.md in markdown.cpp.

#include "report/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "analysis/best.h"
#include "analysis/cells.h"
#include "analysis/controllers.h"
#include "analysis/convergence.h"
#include "analysis/heatmap.h"
#include "analysis/paper.h"
#include "common/text.h"
#include "render/convergence.h"
#include "render/render.h"
#include "report/markdown.h"
#include "sim/world.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;

// The databases, each opened and recognised before anything is written.
struct Inputs {
  std::optional<Store> grid, validation;
  std::vector<Store> methods;      // any number of method searches
  std::vector<Store> comparisons;  // controllers on the same seeds: at most one confirmation
                                   // (one configuration) and one generalisation (several)
  std::optional<Heatmap> heatmap;  // of the grid
};

// The output directory and the files written into it, in order.
struct Output {
  fs::path dir;
  std::vector<std::string> written;
  std::string file(const std::string& name) {
    written.push_back(name);
    return (dir / name).string();
  }
};

void check_options(const ReportOptions& o) {
  if (o.dbs.empty()) throw std::invalid_argument("give at least one --db FILE to report on.");
  if (o.out_dir.empty()) throw std::invalid_argument("--out DIR is required.");
}

std::string read_notes(const std::string& path) {
  if (path.empty()) return {};
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read the notes file " + path + ".");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// At most one grid and one validation database; a grid needs results to draw.
Inputs open_inputs(const std::vector<std::string>& paths) {
  Inputs in;
  for (const std::string& path : paths) {
    Store store = Store::open_existing(path, false);
    const ReportKind kind = detect_kind(store.spec(), path);
    if (kind == ReportKind::method || kind == ReportKind::comparison) {
      (kind == ReportKind::method ? in.methods : in.comparisons).push_back(std::move(store));
      continue;
    }
    std::optional<Store>& slot = kind == ReportKind::grid ? in.grid : in.validation;
    if (slot) {
      throw std::invalid_argument(
          std::string("two ") + (kind == ReportKind::grid ? "grid" : "validation") +
          " databases given (" + slot->path() + " and " + path + "); give at most one of each.");
    }
    slot.emplace(std::move(store));
  }
  if (in.grid) {
    if (in.grid->counts().done == 0) {
      throw std::invalid_argument(in.grid->path() + " has no results yet: nothing to draw.");
    }
    in.heatmap = build_heatmap(*in.grid, "controller.vl2", "controller.vr2", {});
  }
  return in;
}

Output make_output_dir(const std::string& path) {
  Output out{fs::path(path), {}};
  std::error_code ec;
  fs::create_directories(out.dir, ec);
  if (ec || !fs::is_directory(out.dir)) {
    throw std::invalid_argument("cannot create the output directory " + path + ": " +
                                (ec ? ec.message() : "not a directory") + ".");
  }
  return out;
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw std::invalid_argument("cannot write " + path + ".");
}

// Fig. 1 (PNG and SVG) and cells.csv; the facts the comparison judges.
void write_grid_files(Store& grid, const Heatmap& heatmap, Output& out, ReportFindings& f) {
  f.grid = summarize(grid);
  write_heatmap_figure(heatmap, out.file("heatmap.png"));
  write_heatmap_figure(heatmap, out.file("heatmap.svg"));
  const Table cells = query_cells(grid);
  write_text_file(out.file("cells.csv"), format_table(cells, Format::csv));
  f.grid_facts = grid_facts(heatmap, cells);
}

// u(t) and pc(t) plots and validation.csv.
void write_validation_files(Store& validation, Output& out, ReportFindings& f) {
  f.validation = summarize(validation);
  f.validation_rows = validation_rows(validation);
  if (f.validation_rows.empty()) {
    throw std::invalid_argument(validation.path() +
                                " has no results with a time series yet: nothing to plot.");
  }
  write_validation_figure(f.validation_rows, false, out.file("validation_u.png"));
  write_validation_figure(f.validation_rows, true, out.file("validation_pc.png"));
  write_text_file(out.file("validation.csv"), validation_csv(f.validation_rows));
}

// Per method search: its best candidates and convergence; one figure with every method's curve
// and the grid's references.
void write_method_files(std::vector<Store>& methods, Output& out, ReportFindings& f) {
  std::vector<ConvergenceLine> lines;
  for (Store& store : methods) {
    MethodFindings m;
    m.summary = summarize(store);
    m.top = query_best(store, 10);
    m.all = query_best(store, 0);
    const auto col = std::find(m.all.columns.begin(), m.all.columns.end(), "strategy_best") -
                     m.all.columns.begin();
    for (size_t i = 0; i < m.all.rows.size(); ++i) {
      if (m.all.rows[i][static_cast<size_t>(col)] == 1) m.best_row = i;
    }
    m.curve = convergence_curve(store.convergence_steps());
    lines.push_back({store.spec().method_search()->method_name() + " (" +
                         fs::path(store.path()).filename().string() + ")",
                     m.curve});
    f.methods.push_back(std::move(m));
  }
  write_convergence_figure(lines, f.references, out.file("convergence.png"));
  write_convergence_figure(lines, f.references, out.file("convergence.svg"));
}

// The controllers a comparison's verdicts name: P, the grid's best cell, and each method
// search's answer with its mirror image.
void name_controllers(Inputs& in, ComparisonFindings& c) {
  c.names.push_back({"P (the paper's)", kPaperController});
  if (in.heatmap && in.heatmap->best_x >= 0) {
    sim::Controller g = in.grid->spec().base.controller;
    g.vl2 = in.heatmap->x_values[static_cast<size_t>(in.heatmap->best_x)].to_double();
    g.vr2 = in.heatmap->y_values[static_cast<size_t>(in.heatmap->best_y)].to_double();
    c.names.push_back({"G (the grid's best cell)", g});
  }
  for (Store& method : in.methods) {
    const std::optional<sim::Controller> best = method_best_controller(method);
    if (!best) continue;
    // An unfinished search has an incumbent, not an answer: its label says so, and every
    // verdict about it is "incomplete".
    const std::optional<StepRow> last = method.last_step();
    const bool finished = last && last->finished;
    const std::string label = (finished ? "best of " : "best so far of ") + method.spec().name;
    c.names.push_back({label, *best});
    c.names.push_back({"mirror of " + label, mirrored(*best)});
    c.bests.push_back({label, method.spec().method_search()->method_name(), *best, finished});
  }
}

// Per comparison database: its controllers' runs, named, and confirmation.csv (one
// configuration) or generalisation.csv (several).
void write_comparison_files(Inputs& in, Output& out, ReportFindings& f) {
  bool confirmation_seen = false, generalisation_seen = false;
  for (Store& store : in.comparisons) {
    ComparisonFindings c;
    c.summary = summarize(store);
    c.runs = controller_runs(store);
    if (std::all_of(c.runs.begin(), c.runs.end(),
                    [](const ControllerRuns& r) { return r.runs.empty(); })) {
      throw std::invalid_argument(store.path() + " has no results yet: nothing to compare.");
    }
    name_controllers(in, c);
    const bool one = std::all_of(c.runs.begin(), c.runs.end(), [&](const ControllerRuns& r) {
      return r.configuration == c.runs.front().configuration;
    });
    bool& seen = one ? confirmation_seen : generalisation_seen;
    if (seen) {
      throw std::invalid_argument(std::string("two ") + (one ? "confirmation" : "generalisation") +
                                  " databases given; give at most one of each.");
    }
    seen = true;
    write_text_file(out.file(one ? "confirmation.csv" : "generalisation.csv"), comparison_csv(c));
    f.comparisons.push_back(std::move(c));
  }
}

// Fig. 2: one run of the snapshot scenario, drawn at the snapshot times.
void write_snapshots(const ReportOptions& o, Output& out) {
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
  write_arena_panels(frames, out.file("snapshots.png"), o.snapshot_panel_px, 3,
                     std::to_string(s.groups) + " groups x " + std::to_string(s.robots_per_group) +
                         " robots" + (s.bollards ? ", bollards" : "") + ", best controller, seed " +
                         std::to_string(o.snapshot_seed));
}

}  // namespace

ReportKind detect_kind(const Spec& spec, const std::string& path) {
  // First: a method search's space, or a comparison's zip, may hold controller.vl2 and vr2 too.
  if (spec.method_search() != nullptr) return ReportKind::method;
  if (is_controller_comparison(spec)) return ReportKind::comparison;
  if (spec.find_field("controller.vl2") != nullptr &&
      spec.find_field("controller.vr2") != nullptr) {
    return ReportKind::grid;
  }
  if (spec.series_every > 0) return ReportKind::validation;
  throw std::invalid_argument(
      path + " holds search \"" + spec.name +
      "\", which is neither a controller grid (axes controller.vl2 and controller.vr2) nor a "
      "validation with a time series (series_every), nor a method search, nor controllers zipped "
      "in one axis, so there is nothing to report from it.");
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
    out << ',' << (s.mean ? shortest_text(*s.mean) : "") << ','
        << (s.std ? shortest_text(*s.std) : "");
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
  check_options(o);
  const std::string notes = read_notes(o.notes_file);
  Inputs in = open_inputs(o.dbs);
  Output out = make_output_dir(o.out_dir);
  ReportFindings findings;
  if (in.grid) write_grid_files(*in.grid, *in.heatmap, out, findings);
  if (in.validation) write_validation_files(*in.validation, out, findings);
  if (!in.methods.empty()) {
    if (in.heatmap) findings.references = grid_references(*in.heatmap);
    write_method_files(in.methods, out, findings);
  }
  if (!in.comparisons.empty()) write_comparison_files(in, out, findings);
  if (o.snapshots) write_snapshots(o, out);
  write_text_file(out.file("report.md"), report_markdown(o, findings, notes));
  return out.written;
}

}  // namespace swarmgrid
