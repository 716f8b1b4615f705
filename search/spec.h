#pragma once

// Search specs: a base scenario, axes over scenario fields, seeds; jobs are the cartesian
// product, numbered deterministically but identified by their axis values and seed (job_key;
// docs/design.md, "Job identity"). The JSON format is documented in docs/spec.md. Reading is
// in spec_reader.cpp and method_spec.cpp, writing in spec_writer.cpp, jobs and resume/extend
// rules in jobs.cpp, the presets in presets.cpp.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "common/decimal.h"
#include "sim/scenario.h"
#include "strategy/strategy.h"

namespace swarmgrid {

// The JSON type of a scenario field, taken from scenario_to_json of the base scenario:
// integer ("groups"), real ("arena", "controller.vl2") or boolean ("bollards").
enum class FieldKind { integer, real, boolean };

// One value of an axis: an exact decimal (integer and real fields) or a boolean.
struct Value {
  bool is_bool = false;
  bool flag = false;  // the value when is_bool
  Decimal number;     // the value otherwise

  static Value of(Decimal d) { return Value{false, false, d}; }
  static Value of_bool(bool b) { return Value{true, b, {}}; }
  // "−0.9", "3", "true", "false": used in job keys, tables and terminal output.
  std::string str() const;
  // The JSON value for a field of the given kind (real fields always give a JSON float).
  nlohmann::json to_json(FieldKind kind) const;
  // Booleans give 0 or 1.
  double to_double() const;

  friend bool operator==(const Value&, const Value&) = default;
  // Booleans sort before numbers (never mixed within one field); false < true.
  friend bool operator<(const Value& a, const Value& b);
};

// One swept scenario field.
struct AxisField {
  std::string field;   // dotted scenario path, e.g. "controller.vl2", "groups"
  std::string column;  // its column in the jobs table and in query output, e.g. "vl2"
  FieldKind kind = FieldKind::real;
  std::vector<Value> values;
};

// An axis: one field, or several zipped fields whose values advance together (all the same
// length). size() values along the axis.
struct Axis {
  std::vector<AxisField> fields;
  size_t size() const { return fields.empty() ? 0 : fields.front().values.size(); }
  bool zipped() const { return fields.size() > 1; }
  // The values of every field at position i (one value unless zipped).
  std::vector<Value> values_at(size_t i) const;
  // "groups" or, zipped, "robots_per_group+arena".
  std::string field_names() const;
};
// "3" for one value, "(3, 100)" for a zipped tuple.
std::string tuple_text(const std::vector<Value>& values);

// A searched field of a method search: a real scenario field and its bounds.
struct SpaceField {
  AxisField axis;  // field, column and kind (always real); no values
  double min = 0;
  double max = 0;
};

// Candidates of a method search are rounded to this many decimals, so that each one is exactly
// the decimal its jobs carry (1e-6 of full wheel speed is far below the motor noise).
inline constexpr int kSpaceDecimals = 6;

// A grid search: every job is known in advance, the cartesian product of the axes' values and
// the seeds (enumerate_jobs). Its resume rule lets a stored grid gain values and seeds
// (search/grid_spec.cpp).
struct GridSearch {
  std::vector<Axis> axes;       // in spec order; the first is the outermost loop
  std::vector<uint64_t> seeds;  // distinct; "seeds": N means 1..N
  int64_t cells() const;        // product of the axis sizes (1 with no axes)
  int64_t jobs() const { return cells() * static_cast<int64_t>(seeds.size()); }
};

// A method search (docs/spec.md "Method searches"): a method (strategy/strategy.h) proposes the
// jobs batch by batch over `space`, drawing its seeds in order from seed_first .. seed_first +
// seed_count - 1. Nothing of it may change once stored (search/method_spec.cpp).
struct MethodSearch {
  std::vector<SpaceField> space;
  nlohmann::json method;  // an object with at least "name" and "budget"
  uint64_t seed_first = 0;
  uint64_t seed_count = 0;
  std::string method_name() const { return method.value("name", std::string()); }
};

// The kind of a search: what decides how its jobs come about, how they are stored, when it may
// be resumed or extended, and which report section reads it. Code that behaves differently per
// kind visits this variant (or asks grid() / method_search()); everything else is shared.
using SearchKind = std::variant<GridSearch, MethodSearch>;

struct Spec {
  std::string name;         // [A-Za-z0-9._-]+
  std::string description;  // free text, optional
  sim::Scenario base;       // the base scenario (spec key "scenario" applied to the defaults)
  double series_every = 0;  // simulated seconds between time-series rows; 0: no series
  SearchKind kind;          // a grid unless the spec names a method

  const GridSearch* grid() const { return std::get_if<GridSearch>(&kind); }
  const MethodSearch* method_search() const { return std::get_if<MethodSearch>(&kind); }

  // A grid's cells and jobs; 0 for a method search, whose jobs come batch by batch.
  int64_t cells() const;
  int64_t jobs() const;
  // Every swept field in spec order (zipped fields in their zip order), or the space's fields.
  std::vector<const AxisField*> fields() const;
  // The field whose `field` or `column` equals `name`, nullptr when none.
  const AxisField* find_field(std::string_view name) const;
};

// Parses and validates a spec. Throws std::invalid_argument with one sentence naming the
// offending key (e.g. "spec key axes[1].step must be positive."); `origin` (a file name or
// "preset demo") prefixes the sentence when not empty.
Spec parse_spec(const nlohmann::json& json, std::string_view origin = {});
// The canonical JSON of a spec: every scenario key, axes with explicit "values" lists, seeds as
// a count when they are 1..N (else a list), series_every when not 0. parse_spec(spec_to_json(s))
// gives s back.
nlohmann::json spec_to_json(const Spec& spec);
// spec_to_json plus top-level "cells" and "jobs" totals (`swarmgrid spec show`). parse_spec
// accepts these keys and checks that they match.
nlohmann::json spec_show_json(const Spec& spec);

// Built-in presets (search/presets.cpp).
struct PresetInfo {
  std::string name;
  std::string description;
};
std::vector<PresetInfo> presets();
bool is_preset(std::string_view name);
// Throws std::invalid_argument "unknown preset NAME; `swarmgrid presets` lists them." otherwise.
Spec load_preset(std::string_view name);
// Reads and parses a JSON spec file; a missing or unreadable file or bad JSON is an
// std::invalid_argument sentence naming the file.
Spec load_spec_file(const std::string& path);
// A preset name when it is one, otherwise a file path.
Spec load_spec(const std::string& name_or_path);

// One job: index in enumeration order, one value per swept field (spec.fields() order), seed.
// Enumeration: axes in spec order, first axis outermost, seeds innermost:
//   index = ((i_0 · n_1 + i_1) · n_2 + …) · n_seeds + seed_position.
struct Job {
  int64_t index = 0;
  std::vector<Value> values;
  uint64_t seed = 0;
};

std::vector<Job> enumerate_jobs(const Spec& spec);  // none for a method search
// The box a method search searches (its space), candidates rounded to kSpaceDecimals.
strategy::Box search_box(const MethodSearch& search);
// Job `index` of enumerate_jobs(spec) without building the others. Throws std::out_of_range.
Job job_at(const Spec& spec, int64_t index);
// Canonical identity of a job: "controller.vl2=-0.9;controller.vr2=1;seed=3" (fields in spec
// order, values as Value::str()). Jobs keep their key when a spec is extended.
std::string job_key(const Spec& spec, std::span<const Value> values, uint64_t seed);
inline std::string job_key(const Spec& spec, const Job& job) {
  return job_key(spec, job.values, job.seed);
}
// The job key of a method search: "candidate=C;" and the job_key of its values and seed (two
// candidates may coincide, e.g. both projected onto the same corner of the box).
std::string method_job_key(const Spec& spec, int64_t candidate, const Job& job);
// The scenario JSON of a job (base scenario with the job's axis values applied), as
// scenario_to_json writes it: what a worker receives.
nlohmann::json job_scenario_json(const Spec& spec, std::span<const Value> values);
// The sim::Scenario of a job: run it with sim::run(job_scenario(spec, job), job.seed,
// {.series_every = spec.series_every}).
sim::Scenario job_scenario(const Spec& spec, std::span<const Value> values);
inline sim::Scenario job_scenario(const Spec& spec, const Job& job) {
  return job_scenario(spec, job.values);
}

// Why `stored` cannot be continued with `given`: empty when they are equal or `given` only adds
// axis values or seeds; otherwise one sentence saying what differs.
std::string spec_change_error(const Spec& stored, const Spec& given);
// "a grid" or "a method search", for sentences.
std::string kind_text(const Spec& spec);
// True when `given` has values or seeds that `stored` lacks (and spec_change_error is empty).
bool spec_extends(const Spec& stored, const Spec& given);

}  // namespace swarmgrid
