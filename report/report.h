#pragma once

// `swarmgrid report`: reads grid, validation, method-search and controller-comparison databases
// and writes the paper's figures, tables and a markdown report into one directory. What each file
// holds is documented in docs/report.md.

#include <string>
#include <vector>

#include "analysis/validation.h"
#include "report/options.h"
#include "search/spec.h"

namespace swarmgrid {

// The kinds a database can be, detected from the axes of its stored spec.
enum class ReportKind {
  grid,        // sweeps controller.vl2 and controller.vr2 (the paper's Fig. 1)
  validation,  // stores a time series (series_every > 0) and sweeps no wheel speed
  method,      // a method search (the spec has a method and a space)
  comparison,  // controllers listed in a zipped axis, run on the same seeds (a confirmation or
               // a generalisation)
};
// Throws std::invalid_argument (one sentence) when the spec is neither.
ReportKind detect_kind(const Spec& spec, const std::string& path);

// validation.csv: one line per configuration (columns in docs/report.md).
std::string validation_csv(const std::vector<ValidationRow>& rows);

// Writes every file it has data for; returns their names (relative to out_dir), in order.
// Throws std::invalid_argument with one sentence for bad input.
std::vector<std::string> write_report(const ReportOptions& options);

}  // namespace swarmgrid
