// report.md's "Method searches" section: per method database what was run, the strategy's
// answer, the ten best candidates, and the convergence figure.

#include <filesystem>
#include <sstream>

#include "common/text.h"
#include "render/render.h"
#include "report/markdown.h"

namespace swarmgrid {
namespace {

// A table cell as text: numbers in their shortest exact form, strings as they are.
std::string cell_text(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return shortest_text(v.get<double>());
  return v.dump();
}

void markdown_table(std::ostream& md, const Table& t) {
  md << '|';
  for (const std::string& c : t.columns) md << ' ' << c << " |";
  md << "\n|";
  for (size_t i = 0; i < t.columns.size(); ++i) md << "---|";
  md << '\n';
  for (const auto& row : t.rows) {
    md << '|';
    for (const auto& v : row) md << ' ' << cell_text(v) << " |";
    md << '\n';
  }
  md << '\n';
}

// A long list of seeds (a confirmation's 200) as its count and ends.
std::string seeds_text(const nlohmann::json& seeds) {
  constexpr size_t kListedSeeds = 10;
  // Appends, not "`" + dump(): GCC 12 at -O3 raises a false -Wrestrict on literal + string&&.
  if (!seeds.is_array() || seeds.size() <= kListedSeeds)
    return std::string("`").append(seeds.dump()).append("`");
  return std::to_string(seeds.size()) + " listed, the first `" + seeds.front().dump() +
         "`, the last `" + seeds.back().dump() + "`";
}

}  // namespace

void what_was_run(std::ostream& md, const DbSummary& s) {
  const nlohmann::json& spec = s.spec_json;
  md << "- Database: `" << std::filesystem::path(s.path).filename().string() << "`, search \""
     << s.name << "\", " << s.counts.done << " results, " << s.counts.failed << " failed\n";
  if (spec.contains("method"))
    md << "- Method (budget in simulations): `" << spec["method"].dump() << "`\n";
  if (spec.contains("space")) md << "- Space: `" << spec["space"].dump() << "`\n";
  if (spec.contains("axes")) md << "- Axes: `" << spec["axes"].dump() << "`\n";
  if (spec.contains("seeds")) md << "- Seeds: " << seeds_text(spec["seeds"]) << "\n";
  if (spec.contains("scenario")) md << "- Scenario: `" << spec["scenario"].dump() << "`\n";
  md << '\n';
}

std::string method_section(const std::vector<MethodFindings>& methods,
                           const std::vector<ConvergenceReference>& references) {
  if (methods.empty()) return {};
  std::ostringstream md;
  md << "## Method searches\n\n";
  for (const MethodFindings& m : methods) {
    const std::string name = m.summary.spec_json.contains("method")
                                 ? m.summary.spec_json["method"].value("name", std::string("?"))
                                 : std::string("?");
    md << "### " << name << ": " << m.summary.name << "\n\n";
    what_was_run(md, m.summary);
    md << "The strategy's answer (the candidate its last stored state names), with n, mean cost, "
          "ln(mean cost) and standard error over all its results:\n\n";
    if (m.best_row) {
      markdown_table(md, Table{m.all.columns, {m.all.rows[*m.best_row]}});
    } else {
      md << "None yet (no completed batch).\n\n";
    }
    md << "The ten candidates with the lowest mean cost (`swarmgrid query best --top 10`):\n\n";
    markdown_table(md, m.top);
    if (!m.curve.empty()) {
      const ConvergencePoint& last = m.curve.back();
      md << "Convergence: " << m.curve.size() << " completed batches; after the last ("
         << last.simulations << " simulations) the incumbent is candidate " << last.candidate
         << " with ln(mean cost) " << fixed_text(last.ln_mean_cost, 4) << " over " << last.n
         << " seeds.\n\n";
    }
  }
  md << "![Convergence of the method searches](convergence.png)\n\n"
     << "convergence.png / .svg: the best-so-far ln(mean cost) against simulations used, one line "
        "per method search: after each completed batch, the strategy's incumbent scored over the "
        "seeds it had been run on by then (docs/report.md).";
  if (!references.empty()) {
    md << " Dashed lines: ";
    for (size_t i = 0; i < references.size(); ++i) {
      md << (i ? "; " : "") << references[i].label << ", ln(mean cost) "
         << fixed_text(references[i].ln_mean_cost, 4);
    }
    md << " (from the grid database).";
  }
  md << "\n\n";
  return md.str();
}

}  // namespace swarmgrid
