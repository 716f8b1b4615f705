#include "analysis/heatmap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarmgrid {
namespace {

// Resolves an axis name (column or field) to its field, or throws naming the choices.
const AxisField& resolve_field(const Spec& spec, const std::string& name) {
  if (const AxisField* f = spec.find_field(name)) return *f;
  std::string names;
  for (const AxisField* f : spec.fields()) names += (names.empty() ? "" : ", ") + f->column;
  throw std::invalid_argument("search \"" + spec.name + "\" has no axis \"" + name +
                              "\" (axes: " + (names.empty() ? "none" : names) + ").");
}

// The axes a heatmap may draw and pin: a grid's (a method search has none).
const std::vector<Axis>& axes_of(const Spec& spec) {
  static const std::vector<Axis> none;
  const GridSearch* grid = spec.grid();
  return grid ? grid->axes : none;
}

size_t axis_of(const Spec& spec, const AxisField& field) {
  for (size_t a = 0; a < axes_of(spec).size(); ++a) {
    for (const AxisField& f : axes_of(spec)[a].fields) {
      if (&f == &field) return a;
    }
  }
  return axes_of(spec).size();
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

struct PlotAxes {
  const AxisField* x = nullptr;
  const AxisField* y = nullptr;
  size_t x_axis = 0, y_axis = 0;  // indices into the grid's axes
};

// The two axes drawn: as named, or the first two; never two fields of one zipped axis.
PlotAxes choose_axes(const Spec& spec, const std::string& x_name, const std::string& y_name) {
  if (axes_of(spec).size() < 2 && (x_name.empty() || y_name.empty())) {
    throw std::invalid_argument("search \"" + spec.name +
                                "\" has fewer than two axes; a heatmap needs two.");
  }
  PlotAxes p;
  p.x = &resolve_field(spec, x_name.empty() ? axes_of(spec)[0].fields[0].column : x_name);
  p.y = &resolve_field(spec, y_name.empty() ? axes_of(spec)[1].fields[0].column : y_name);
  p.x_axis = axis_of(spec, *p.x);
  p.y_axis = axis_of(spec, *p.y);
  if (p.x_axis == p.y_axis) {
    throw std::invalid_argument(
        "--x " + p.x->column + " and --y " + p.y->column +
        " are the same axis (zipped fields advance together); pick two axes.");
  }
  return p;
}

// The --fix pins, checked; every other axis must have one value or be pinned.
std::vector<AxisPin> pin_other_axes(const Spec& spec, const PlotAxes& p,
                                    const std::vector<std::pair<std::string, std::string>>& fixed) {
  std::vector<AxisPin> pins;
  std::vector<bool> pinned(axes_of(spec).size(), false);
  for (const auto& [name, text] : fixed) {
    const AxisField& f = resolve_field(spec, name);
    const size_t a = axis_of(spec, f);
    if (a == p.x_axis || a == p.y_axis) {
      throw std::invalid_argument("--fix " + name + " pins an axis of the heatmap itself.");
    }
    pins.push_back({&f, parse_fix_value(f, text)});
    pinned[a] = true;
  }
  for (size_t a = 0; a < axes_of(spec).size(); ++a) {
    if (a == p.x_axis || a == p.y_axis || pinned[a] || axes_of(spec)[a].size() <= 1) continue;
    const AxisField& f = axes_of(spec)[a].fields[0];
    throw std::invalid_argument("axis " + f.column + " has " +
                                std::to_string(axes_of(spec)[a].size()) +
                                " values; pin it with --fix " + f.column + "=" + f.values[0].str() +
                                " (or another of its values).");
  }
  return pins;
}

// "name: ln(mean cost), 30 seeds per cell, groups = 5".
std::string heatmap_title(const Spec& spec, const Heatmap& h, const std::vector<AxisPin>& pins) {
  int64_t nmin = std::numeric_limits<int64_t>::max(), nmax = 0;
  for (const auto& row : h.n) {
    for (int64_t n : row) {
      if (n == 0) continue;
      nmin = std::min(nmin, n);
      nmax = std::max(nmax, n);
    }
  }
  std::string title =
      spec.name + ": ln(mean cost), " +
      (nmin == nmax ? std::to_string(nmin) : std::to_string(nmin) + "-" + std::to_string(nmax)) +
      " seed" + (nmax == 1 ? "" : "s") + " per cell";
  for (const AxisPin& pin : pins) title += ", " + pin.field->column + " = " + pin.value.str();
  return title;
}

}  // namespace

Heatmap build_heatmap(Store& store, const std::string& x_axis, const std::string& y_axis,
                      const std::vector<std::pair<std::string, std::string>>& fixed) {
  const Spec& spec = store.spec();
  const PlotAxes axes = choose_axes(spec, x_axis, y_axis);
  const std::vector<AxisPin> pins = pin_other_axes(spec, axes, fixed);
  Heatmap h = heatmap_grid(*axes.x, *axes.y, store.cost_samples(*axes.x, *axes.y, pins));
  int64_t results = 0;
  for (const auto& row : h.n) {
    for (int64_t n : row) results += n;
  }
  if (results == 0) {
    throw std::invalid_argument(store.path() + " has no results for this heatmap yet.");
  }
  h.title = heatmap_title(spec, h, pins);
  return h;
}

Heatmap heatmap_grid(const AxisField& x, const AxisField& y, const std::vector<CostSample>& costs) {
  Heatmap h;
  h.x_label = x.column;
  h.y_label = y.column;
  h.x_values = x.values;
  h.y_values = y.values;
  std::sort(h.x_values.begin(), h.x_values.end());
  std::sort(h.y_values.begin(), h.y_values.end());
  const size_t nx = h.x_values.size(), ny = h.y_values.size();
  std::vector<std::vector<double>> sum(ny, std::vector<double>(nx, 0.0));
  h.n.assign(ny, std::vector<int64_t>(nx, 0));
  for (const CostSample& c : costs) {
    const auto ix = static_cast<size_t>(
        std::lower_bound(h.x_values.begin(), h.x_values.end(), c.x) - h.x_values.begin());
    const auto iy = static_cast<size_t>(
        std::lower_bound(h.y_values.begin(), h.y_values.end(), c.y) - h.y_values.begin());
    if (ix >= nx || iy >= ny) continue;
    sum[iy][ix] += c.cost;
    ++h.n[iy][ix];
  }
  h.ln_cost.assign(ny, std::vector<std::optional<double>>(nx));
  double best = std::numeric_limits<double>::infinity();
  for (size_t iy = 0; iy < ny; ++iy) {
    for (size_t ix = 0; ix < nx; ++ix) {
      if (h.n[iy][ix] == 0) continue;
      const double mean = sum[iy][ix] / static_cast<double>(h.n[iy][ix]);
      if (mean > 0) h.ln_cost[iy][ix] = std::log(mean);
      if (mean < best) {
        best = mean;
        h.best_x = static_cast<int>(ix);
        h.best_y = static_cast<int>(iy);
      }
    }
  }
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
