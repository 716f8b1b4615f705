#include "analysis/paper.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "common/text.h"

namespace swarmgrid {
namespace {

bool is_paper_cell(double x, double y) {
  return std::abs(x - kPaperBestVl2) < 1e-9 && std::abs(y - kPaperBestVr2) < 1e-9;
}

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

const char* agrees(bool ok) {
  return ok ? "agrees" : "differs";
}

// ---- The grid (Fig. 1) -------------------------------------------------------------------

Comparison best_cell(const GridFacts& g) {
  Comparison c{"Best cell (vl2, vr2)", "(−0.7, −1.0)", {}, {}};
  c.ours = g.best + ", ln(mean cost) " + fixed_text(g.best_ln, 3) + "; the paper's cell ranks " +
           (g.paper_rank > 0 ? std::to_string(g.paper_rank) + " of " + std::to_string(g.cells)
                             : std::string("— (not in the grid)"));
  if (!g.best_is_paper && g.paper_excess) {
    c.ours += ", its mean cost " + fixed_text(*g.paper_excess * 100, 1) + " % higher";
    if (g.paper_z)
      c.ours += " (" + fixed_text(*g.paper_z, 1) + " standard errors of the difference)";
  }
  // A different best cell whose lead over the paper's is within two standard errors (the rule
  // used for pc below) is a tie within the seed-to-seed noise, and said so.
  const bool tie = !g.best_is_paper && g.paper_z && *g.paper_z <= 2;
  c.verdict = g.best_is_paper ? "agrees"
              : tie           ? "agrees within noise (≤ 2 standard errors)"
                              : "differs";
  return c;
}

Comparison low_cost_region(const GridFacts& g) {
  Comparison c{
      "Where the cost is low", "the region vl2 > vr2, sharp cut-off along vl2 = vr2", {}, {}};
  c.ours = std::to_string(g.low_above) + " of the " + std::to_string(g.low_cells) +
           " lowest-cost cells (lowest quarter) have vl2 > vr2; mean ln(cost) " +
           fixed_text(g.mean_above, 2) + " for vl2 > vr2, " + fixed_text(g.mean_diag, 2) +
           " on vl2 = vr2, " + fixed_text(g.mean_below, 2) + " for vl2 < vr2";
  // Agreement: nine in ten of the lowest-cost cells above the diagonal, and the region above
  // cheaper on average than the region below.
  const bool low_above = g.low_cells > 0 && g.low_above * 10 >= g.low_cells * 9;
  const bool cut = g.n_above > 0 && g.n_below > 0 && g.mean_above < g.mean_below;
  c.verdict = agrees(low_above && cut);
  return c;
}

// ---- Validation (time series) --------------------------------------------------------------

Comparison pc_1800(const PaperPc& paper, const std::vector<ValidationRow>* rows) {
  Comparison c{"pc at 1800 s, " + std::to_string(paper.groups) + " groups × 30, bollards",
               fixed_text(paper.pc_percent, 2) + " %",
               "not in these databases",
               {}};
  const ValidationRow* r = rows ? find_row(*rows, paper.groups, 30, true) : nullptr;
  if (r && r->pc_1800.mean) {
    // Agreement: within two standard errors of the paper's value, or within 1 point.
    const double m = *r->pc_1800.mean * 100, sd = *r->pc_1800.std * 100;
    const double sem = r->trials > 0 ? sd / std::sqrt(static_cast<double>(r->trials)) : 0;
    c.ours = percent_text(r->pc_1800) + " (" + std::to_string(r->trials) + " trials)";
    c.verdict = agrees(std::abs(m - paper.pc_percent) <= std::max(1.0, 2 * sem));
  }
  return c;
}

std::vector<int> group_counts(const std::vector<ValidationRow>& rows) {
  std::vector<int> groups;
  for (const ValidationRow& r : rows) {
    if (std::find(groups.begin(), groups.end(), r.groups) == groups.end())
      groups.push_back(r.groups);
  }
  std::sort(groups.begin(), groups.end());
  return groups;
}

// Bollards slow convergence (mean time to steady state with vs without, per group count), and
// more so with 5 groups than with 3.
std::pair<Comparison, Comparison> bollard_delay(const std::vector<ValidationRow>& rows) {
  std::string slow_text;
  bool slow_all = true, have = false;
  std::map<int, double> delay;
  for (int g : group_counts(rows)) {
    const auto with = mean_steady(rows, g, true), without = mean_steady(rows, g, false);
    if (!with || !without) continue;
    have = true;
    delay[g] = *with - *without;
    slow_all = slow_all && *with > *without;
    slow_text += (slow_text.empty() ? "" : "; ") + std::to_string(g) +
                 " groups: " + fixed_text(*without, 0) + " s without, " + fixed_text(*with, 0) +
                 " s with";
  }
  Comparison slow{"Bollards slow convergence", "yes",
                  have ? "mean time to steady state " + slow_text
                       : std::string("needs runs with and without bollards"),
                  have ? agrees(slow_all) : ""};
  Comparison more{
      "… more so with 5 groups", "yes", "needs 3- and 5-group runs with and without bollards", {}};
  if (delay.count(3) && delay.count(5)) {
    more.ours = "delay from bollards " + fixed_text(delay[3], 0) + " s with 3 groups, " +
                fixed_text(delay[5], 0) + " s with 5";
    more.verdict = agrees(delay[5] > delay[3]);
  }
  return {slow, more};
}

Comparison steady_state(const std::vector<ValidationRow>& rows) {
  int reached = 0, total = 0;
  for (const ValidationRow& r : rows) {
    ++total;
    // Reached: the steady tail covers at least the last quarter of the run.
    if (r.t_steady.mean && !r.t.empty() && *r.t_steady.mean <= 0.75 * r.t.back()) ++reached;
  }
  std::string band = shortest_text(kSteadyBand);
  return {"Steady state reached", "yes",
          std::to_string(reached) + " of " + std::to_string(total) +
              " configurations settle (pc within " + band +
              " of its final value) before the last quarter of the run",
          agrees(reached == total)};
}

// Larger groups take slightly longer: t_steady at the largest vs the smallest group size.
Comparison larger_groups(const std::vector<ValidationRow>& rows) {
  int longer = 0, pairs = 0;
  std::string sizes;
  for (int g : group_counts(rows)) {
    for (bool b : {false, true}) {
      const ValidationRow* lo = nullptr;
      const ValidationRow* hi = nullptr;
      for (const ValidationRow& r : rows) {
        if (r.groups != g || r.bollards != b || !r.t_steady.mean) continue;
        if (!lo || r.robots_per_group < lo->robots_per_group) lo = &r;
        if (!hi || r.robots_per_group > hi->robots_per_group) hi = &r;
      }
      if (!lo || lo == hi) continue;
      ++pairs;
      if (*hi->t_steady.mean > *lo->t_steady.mean) ++longer;
      sizes += (sizes.empty() ? "" : "; ") + std::to_string(g) + "g" + (b ? "+b" : "") + ": " +
               fixed_text(*lo->t_steady.mean, 0) + " s (" + std::to_string(lo->robots_per_group) +
               "/group) → " + fixed_text(*hi->t_steady.mean, 0) + " s (" +
               std::to_string(hi->robots_per_group) + "/group)";
    }
  }
  return {"Larger groups take slightly longer", "yes",
          pairs ? std::to_string(longer) + " of " + std::to_string(pairs) +
                      " (groups, bollards) settings take longer at the largest size: " + sizes
                : std::string("needs several group sizes"),
          pairs ? agrees(longer * 2 > pairs) : ""};
}

}  // namespace

GridFacts grid_facts(const Heatmap& h, const Table& cells_table) {
  GridFacts f;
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
    f.best_is_paper = is_paper_cell(bx, by);
    const auto best = cell_cost(cells_table, h, bx, by);
    const auto paper = cell_cost(cells_table, h, kPaperBestVl2, kPaperBestVr2);
    if (best && paper && best->first > 0) {
      f.paper_excess = paper->first / best->first - 1;
      const double se = std::hypot(best->second, paper->second);
      if (se > 0) f.paper_z = (paper->first - best->first) / se;
    }
  }
  std::vector<Cell> sorted = cells;
  std::sort(sorted.begin(), sorted.end(), [](const Cell& a, const Cell& b) { return a.ln < b.ln; });
  for (size_t i = 0; i < sorted.size(); ++i) {
    if (is_paper_cell(sorted[i].x, sorted[i].y)) {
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

std::string percent_text(const ValidationRow::Stat& s) {
  if (!s.mean) return "no series row at that time";
  return fixed_text(*s.mean * 100, 2) + " % ± " + fixed_text(*s.std * 100, 2);
}

std::vector<Comparison> compare_with_paper(const std::optional<GridFacts>& grid,
                                           const std::vector<ValidationRow>* validation) {
  const std::string missing = "not in these databases";
  std::vector<Comparison> out;
  if (grid) {
    out.push_back(best_cell(*grid));
    out.push_back(low_cost_region(*grid));
  } else {
    out.push_back({"Best cell (vl2, vr2)", "(−0.7, −1.0)", missing, {}});
    out.push_back({"Where the cost is low",
                   "the region vl2 > vr2, sharp cut-off along vl2 = vr2",
                   missing,
                   {}});
  }
  for (const PaperPc& p : kPaperPc1800) out.push_back(pc_1800(p, validation));
  out.push_back({"Predecessor controller, pc at 1800 s (3 / 5 groups)",
                 "40.22 % / 38.53 %",
                 "not run (reference figures of the predecessor's controller, quoted by the paper)",
                 {}});
  if (validation) {
    auto [slow, more] = bollard_delay(*validation);
    out.push_back(std::move(slow));
    out.push_back(std::move(more));
    out.push_back(steady_state(*validation));
    out.push_back(larger_groups(*validation));
  } else {
    for (const char* q : {"Bollards slow convergence", "… more so with 5 groups",
                          "Steady state reached", "Larger groups take slightly longer"}) {
      out.push_back({q, "yes", missing, {}});
    }
  }
  return out;
}

}  // namespace swarmgrid
