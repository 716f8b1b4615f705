#pragma once

// What the files of the spec reader and writer share (defined in search/spec_parse.cpp):
// search/spec_reader.cpp reads grid searches, search/spec_writer.cpp writes any spec back, and
// search/method_spec.cpp reads and writes the space, seed range and method of a method search,
// with the same sentences for the same mistakes.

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

// "space", "seeds" and "method" of a method search into `spec` (its axes already parsed: they
// must be absent). `fields` are the scenario's leaf paths with their kinds.
void parse_method_search(const nlohmann::json& j, Spec& spec,
                         const std::map<std::string, FieldKind>& fields);

// The canonical JSON of a method search's space, method, seeds and series_every, into `j`
// (which holds its name, description and scenario already).
void write_method_search(const Spec& spec, nlohmann::json& j);

}  // namespace swarmgrid::spec_detail
