// report.md's sections for controllers compared on the same seeds: per database a table of its
// controllers against the paper's, then the verdicts of docs/results/controller-6d/rules.md —
// with one configuration (a confirmation): "better than the paper's", the mirror check and
// "beats random"; with several (a generalisation): pc at 1800 s against the paper's in each.

#include <algorithm>
#include <iomanip>
#include <optional>
#include <sstream>

#include "common/text.h"
#include "report/markdown.h"

namespace swarmgrid {
namespace {

// The configurations of `runs` in their first-seen (job) order.
std::vector<std::string> configurations(const std::vector<ControllerRuns>& runs) {
  std::vector<std::string> out;
  for (const ControllerRuns& r : runs) {
    if (std::find(out.begin(), out.end(), r.configuration) == out.end())
      out.push_back(r.configuration);
  }
  return out;
}

const ControllerRuns* find_runs(const std::vector<ControllerRuns>& runs,
                                const std::string& configuration, const sim::Controller& c) {
  for (const ControllerRuns& r : runs) {
    if (r.configuration == configuration && r.controller == c) return &r;
  }
  return nullptr;
}

// Every label of `c`, joined by "; " (a method's best can also be the grid's cell).
std::string label_of(const ComparisonFindings& f, const sim::Controller& c) {
  std::string text;
  for (const NamedController& n : f.names) {
    if (n.controller == c) text += (text.empty() ? "" : "; ") + n.label;
  }
  return text;
}

std::vector<double> values_of(const ControllerRuns& r, double PairedRun::*field) {
  std::vector<double> v;
  for (const PairedRun& run : r.runs) v.push_back(run.*field);
  return v;
}

std::vector<double> pc_1800_of(const ControllerRuns& r) {
  std::vector<double> v;
  for (const PairedRun& run : r.runs) {
    if (run.pc_1800) v.push_back(*run.pc_1800);
  }
  return v;
}

// One row of the section's table and its CSV: a controller in a configuration, its statistics
// (pc as a fraction), and the paired comparison with P in the same configuration.
struct Row {
  const ControllerRuns* runs = nullptr;
  MeanSem cost, pc, u, pc_1800;
  std::optional<PairedComparison> vs_paper;  // unset for P itself, or without P
};

// Every row, in the order of f.runs (each bootstrap computed once).
std::vector<Row> table_rows(const ComparisonFindings& f) {
  std::vector<Row> rows;
  for (const ControllerRuns& r : f.runs) {
    Row row{&r,
            mean_sem(values_of(r, &PairedRun::cost)),
            mean_sem(values_of(r, &PairedRun::pc)),
            mean_sem(values_of(r, &PairedRun::u)),
            mean_sem(pc_1800_of(r)),
            std::nullopt};
    const ControllerRuns* paper = find_runs(f.runs, r.configuration, kPaperController);
    if (paper != nullptr && paper != &r && !r.runs.empty() && !paper->runs.empty()) {
      row.vs_paper = compare_costs(r, *paper);
    }
    rows.push_back(row);
  }
  return rows;
}

// A fraction's mean and sem in percent.
MeanSem percent(MeanSem m) {
  m.mean *= 100;
  m.sem *= 100;
  return m;
}

std::string mean_sem_text(const MeanSem& m, int digits) {
  if (m.n == 0) return "—";
  return fixed_text(m.mean, digits) + " ± " + fixed_text(m.sem, digits);
}

// Mean costs are ~1e10: three significant digits in scientific notation read best.
std::string cost_text(const MeanSem& m) {
  if (m.n == 0) return "—";
  std::ostringstream s;
  s.precision(3);
  s << std::scientific << m.mean << " ± " << m.sem;
  return s.str();
}

// Two decimals down to 0.01, then two significant digits ("2.0e-03", not "0.00": the smallest
// exact p of 10 paired seeds is 2 / 2^10).
std::string p_text(double p) {
  std::ostringstream s;
  if (p >= 0.01) {
    s << std::fixed << std::setprecision(2) << p;
  } else {
    s << std::scientific << std::setprecision(1) << p;
  }
  return s.str();
}

std::string ratio_text(const PairedComparison& c) {
  return fixed_text(c.ratio.ratio, 4) + " [" + fixed_text(c.ratio.lo, 4) + ", " +
         fixed_text(c.ratio.hi, 4) + "]";
}

void controllers_table(std::ostream& md, const ComparisonFindings& f,
                       const std::vector<std::string>& configs) {
  const bool several = configs.size() > 1;
  md << '|' << (several ? " configuration |" : "")
     << " controller | label | n | mean cost ± sem | ratio to P [95 % CI] | Wilcoxon p vs P | pc "
        "at end (%) | u at end | pc at 1800 s (%) |\n|"
     << (several ? "---|" : "") << "---|---|---|---|---|---|---|---|---|\n";
  const std::vector<Row> rows = table_rows(f);
  for (const std::string& config : configs) {
    for (const Row& row : rows) {
      const ControllerRuns& r = *row.runs;
      if (r.configuration != config) continue;
      md << '|' << (several ? " " + config + " |" : "") << ' ' << controller_text(r.controller)
         << " | " << label_of(f, r.controller) << " | " << r.runs.size() << " | "
         << cost_text(row.cost) << " | ";
      if (row.vs_paper) {
        md << ratio_text(*row.vs_paper) << " | " << p_text(row.vs_paper->wilcoxon.p_value);
      } else {
        md << " | ";
      }
      md << " | " << mean_sem_text(percent(row.pc), 2) << " | " << mean_sem_text(row.u, 2) << " | "
         << mean_sem_text(percent(row.pc_1800), 2) << " |\n";
    }
  }
  md << "\nMeans ± standard errors over the seeds; the ratio, its interval and the Wilcoxon test "
        "pair the runs by seed with P = "
     << controller_text(kPaperController) << " in the same configuration.\n\n";
}

// Why a verdict on `runs` about the answer of `b` cannot be given yet: its search has not
// finished, or a controller lacks runs. Empty when nothing is missing.
std::string missing_text(const ComparisonFindings::Best& b,
                         const std::vector<std::pair<std::string, const ControllerRuns*>>& runs) {
  std::string text = b.finished ? "" : "the search " + b.method + " has not finished";
  for (const auto& [name, r] : runs) {
    if (r->complete()) continue;
    text += (text.empty() ? "" : "; ") + name +
            (r->configuration.empty() ? "" : " in " + r->configuration) + " has " +
            std::to_string(r->runs.size()) + " of " + std::to_string(r->jobs) + " runs";
  }
  return text;
}

// One configuration: is each method's answer better than P, does its mirror score alike, and
// does each method beat random's answer. A verdict needs every run of the controllers it
// compares and finished searches; otherwise it says "incomplete" and what is missing.
void confirmation_verdicts(std::ostream& md, const ComparisonFindings& f,
                           const std::string& config) {
  const ControllerRuns* paper = find_runs(f.runs, config, kPaperController);
  const ComparisonFindings::Best* random = nullptr;
  for (const auto& b : f.bests) {
    if (b.method == "random") random = &b;
  }
  md << "Verdicts (rules fixed before the runs):\n\n";
  for (const ComparisonFindings::Best& b : f.bests) {
    const ControllerRuns* x = find_runs(f.runs, config, b.controller);
    if (x == nullptr) {
      md << "- " << b.label << ": not in this database.\n";
      continue;
    }
    if (paper != nullptr) {
      const PairedComparison c = compare_costs(*x, *paper);
      const std::string missing = missing_text(b, {{b.label, x}, {"P", paper}});
      md << "- " << b.label << " against P: "
         << (!missing.empty() ? "**incomplete**: " + missing + ";"
             : is_better(c)   ? "**a better controller than the paper's**"
                              : "**not shown better than the paper's**")
         << " (mean cost ratio " << ratio_text(c) << ", Wilcoxon p = " << p_text(c.wilcoxon.p_value)
         << ", n = " << c.n << "; better means a lower mean with p < " << kBetterAlpha
         << ", the signed ranks pointing the same way).\n";
    }
    if (const ControllerRuns* m = find_runs(f.runs, config, mirrored(b.controller))) {
      const PairedComparison c = compare_costs(*m, *x);
      const std::string missing = missing_text(b, {{"the mirror", m}, {b.label, x}});
      md << "- Mirror of " << b.label << ": "
         << (!missing.empty()            ? "**incomplete**: " + missing + ";"
             : symmetric_within_noise(c) ? "symmetric within noise"
                                         : "**asymmetric**")
         << " (mean(mirror) / mean = " << ratio_text(c) << ").\n";
    }
    if (random != nullptr && &b != random) {
      if (const ControllerRuns* r = find_runs(f.runs, config, random->controller)) {
        const PairedComparison c = compare_costs(*x, *r);
        std::string missing = missing_text(b, {{b.label, x}, {random->label, r}});
        if (!random->finished) {
          missing += (missing.empty() ? "" : "; ") + missing_text(*random, {});
        }
        md << "- " << b.label << " against " << random->label << ": "
           << (!missing.empty() ? "**incomplete**: " + missing + ";"
               : is_better(c)   ? "beats random"
                                : "does not beat random")
           << " (ratio " << ratio_text(c) << ", Wilcoxon p = " << p_text(c.wilcoxon.p_value)
           << ").\n";
      }
    }
  }
  md << '\n';
}

// Several configurations: in each, each method's answer against P on pc at 1800 s. The rule
// needs every configuration: one that lacks either, or their row at 1800 s, makes it
// "incomplete".
void generalisation_verdicts(std::ostream& md, const ComparisonFindings& f,
                             const std::vector<std::string>& configs) {
  md << "Verdicts (rules fixed before the runs): the multitask claim holds for a controller when "
        "in every configuration its mean pc at 1800 s is at least P's minus max("
     << shortest_text(kPcSlackPoints) << " point, " << shortest_text(kPcSlackErrors)
     << " standard errors of the difference).\n\n";
  for (const ComparisonFindings::Best& b : f.bests) {
    int present = 0, checked = 0;
    std::vector<std::string> failed;
    std::vector<std::pair<std::string, const ControllerRuns*>> compared;
    for (const std::string& config : configs) {
      const ControllerRuns* x = find_runs(f.runs, config, b.controller);
      const ControllerRuns* paper = find_runs(f.runs, config, kPaperController);
      if (x != nullptr) ++present;
      if (x == nullptr || paper == nullptr) continue;
      compared.insert(compared.end(), {{b.label, x}, {"P", paper}});
      const std::optional<PcCheck> check = pc_1800_check(*x, *paper);
      if (!check) continue;
      ++checked;
      if (!check->holds) {
        failed.push_back(config + " (" + fixed_text(check->x.mean, 2) + " % against " +
                         fixed_text(check->ref.mean, 2) + " %, allowed drop " +
                         fixed_text(check->allowed_drop, 2) + ")");
      }
    }
    md << "- " << b.label << ": ";
    std::string missing = missing_text(b, compared);
    if (present > 0 && static_cast<size_t>(checked) < configs.size()) {
      missing += (missing.empty() ? "" : "; ") + std::to_string(configs.size() - checked) + " of " +
                 std::to_string(configs.size()) +
                 " configurations lack it or P with a row at 1800 s";
    }
    if (present == 0) {
      md << "not in this database.\n";
    } else if (!missing.empty()) {
      md << "**incomplete**: " << missing << " (the rule needs every configuration);";
      if (failed.empty()) {
        md << " none of the " << checked << " checked fails.\n";
      } else {
        md << " fails in " << failed.size() << " of " << checked << ": ";
        for (size_t i = 0; i < failed.size(); ++i) md << (i ? "; " : "") << failed[i];
        md << ".\n";
      }
    } else if (failed.empty()) {
      md << "**holds** in all " << count_text(checked, "configuration", "configurations") << ".\n";
    } else {
      md << "**does not hold** in " << failed.size() << " of " << checked << ": ";
      for (size_t i = 0; i < failed.size(); ++i) md << (i ? "; " : "") << failed[i];
      md << ".\n";
    }
  }
  md << '\n';
}

}  // namespace

std::string comparison_section(const std::vector<ComparisonFindings>& comparisons) {
  std::ostringstream md;
  for (const ComparisonFindings& f : comparisons) {
    const std::vector<std::string> configs = configurations(f.runs);
    const bool confirmation = configs.size() == 1;
    md << "## " << (confirmation ? "Confirmation" : "Generalisation") << ": " << f.summary.name
       << "\n\n";
    what_was_run(md, f.summary);
    controllers_table(md, f, configs);
    if (confirmation) {
      confirmation_verdicts(md, f, configs.front());
    } else {
      generalisation_verdicts(md, f, configs);
    }
  }
  return md.str();
}

std::string comparison_csv(const ComparisonFindings& f) {
  std::ostringstream out;
  out << "configuration,vl0,vr0,vl1,vr1,vl2,vr2,label,n,mean_cost,sem_cost,ratio_to_paper,"
         "ratio_lo,ratio_hi,wilcoxon_p,pc_mean,pc_sem,u_mean,u_sem,pc_1800_mean,pc_1800_sem\n";
  const auto put = [&out](const MeanSem& m) {
    out << ',' << (m.n ? shortest_text(m.mean) : "") << ',' << (m.n ? shortest_text(m.sem) : "");
  };
  for (const Row& row : table_rows(f)) {
    const sim::Controller& c = row.runs->controller;
    out << '"' << row.runs->configuration << '"';
    for (double v : {c.vl0, c.vr0, c.vl1, c.vr1, c.vl2, c.vr2}) out << ',' << shortest_text(v);
    out << ",\"" << label_of(f, c) << "\"," << row.runs->runs.size();
    put(row.cost);
    if (row.vs_paper) {
      const PairedComparison& p = *row.vs_paper;
      out << ',' << shortest_text(p.ratio.ratio) << ',' << shortest_text(p.ratio.lo) << ','
          << shortest_text(p.ratio.hi) << ',' << shortest_text(p.wilcoxon.p_value);
    } else {
      out << ",,,,";
    }
    put(row.pc);
    put(row.u);
    put(row.pc_1800);
    out << '\n';
  }
  return out.str();
}

}  // namespace swarmgrid
