#pragma once

// What the files of the spec reader and writer share: the sentences and checks of
// search/spec_parse.cpp, the axis reader and writer every kind may use (search/spec_reader.cpp,
// search/spec_writer.cpp), and each kind's own part: search/grid_spec.cpp for a grid,
// search/method_spec.cpp for a method search, with the same sentences for the same mistakes.

#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "search/spec.h"

namespace swarmgrid::spec_detail {

// Every spec mistake is one of these: an std::invalid_argument holding the sentence.
[[noreturn]] void fail(const std::string& sentence);

// A JSON value as a sentence shows it: a scalar as written, else "an object", "an empty list".
std::string describe(const nlohmann::json& value);

// The scenario fields a spec may name, comma-separated, for a sentence.
std::string known_fields(const std::map<std::string, FieldKind>& fields);

// Refuses any key of `object` not in `allowed`, naming it and the keys that are.
void check_keys(const nlohmann::json& object, const std::string& where,
                std::initializer_list<const char*> allowed);

// Fields whose valid values depend on each other (sim::validate): the bollards must fit the
// arena. Every other field is valid or not on its own, whatever the others hold.
bool coupled_field(const std::string& field);

// Gives each field without a column its default name and refuses clashes.
void assign_columns(std::vector<Axis>& axes);

// The axes of a spec's "axes" list (each field swept once, every value valid, columns named):
// what a grid sweeps. `base` is the scenario the values apply to.
std::vector<Axis> parse_axes_list(const nlohmann::json& axes, const sim::Scenario& base);
// Their canonical JSON: explicit "values" lists, zips kept, columns only when not the default.
nlohmann::json axes_json(const std::vector<Axis>& axes);
// The scenario's leaf paths ("groups", "controller.vl2") with their kinds.
std::map<std::string, FieldKind> scenario_field_kinds(const sim::Scenario& base);

// A grid search (search/grid_spec.cpp): its axes (already read) and "seeds"; its canonical JSON
// into `j`; why a stored grid cannot be continued with `given` (both grids; empty when it can), and
// whether `given` adds values or seeds.
GridSearch parse_grid_search(const nlohmann::json& j, std::vector<Axis> axes);
void write_grid_search(const GridSearch& grid, nlohmann::json& j);
std::string grid_change_error(const Spec& stored, const Spec& given);
bool grid_extends(const GridSearch& stored, const GridSearch& given);

// A method search (search/method_spec.cpp): "space", "seeds" and "method" (`with_axes`: the spec
// also swept axes, which a method search refuses); its
// canonical JSON into `j`; why a stored method search cannot be continued with `given` (both
// method searches; nothing may change).
MethodSearch parse_method_search(const nlohmann::json& j, const sim::Scenario& base,
                                 bool with_axes);
void write_method_search(const MethodSearch& search, nlohmann::json& j);
std::string method_change_error(const Spec& stored, const Spec& given);

}  // namespace swarmgrid::spec_detail
