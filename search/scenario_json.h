#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/scenario.h"

namespace swarmgrid {

// The scenario's JSON form, documented key by key in docs/scenario.md. Every key is optional
// (missing keys keep their defaults); the controller is an object {vl0, vr0, vl1, vr1, vl2, vr2}
// so that a search can sweep e.g. "controller.vl2".
nlohmann::json scenario_to_json(const sim::Scenario& scenario);

// The same content with the keys in the documented order (groups first, controller last), for
// output a person reads.
nlohmann::ordered_json scenario_to_ordered_json(const sim::Scenario& scenario);

// Applies the keys of `json` on top of `base`, then checks the result with sim::validate.
// Throws std::invalid_argument with one sentence naming the offending key for unknown keys,
// wrong types and values out of range.
sim::Scenario scenario_from_json(const nlohmann::json& json, const sim::Scenario& base = {});

// Puts `value` at the dotted path of a scenario JSON object ("controller.vl2" sets
// scenario["controller"]["vl2"]), creating the objects on the way.
void set_scenario_field(nlohmann::json& scenario, const std::string& dotted_path,
                        nlohmann::json value);

// The top-level keys in documented order, and the controller's keys.
const std::vector<std::string>& scenario_keys();
const std::vector<std::string>& controller_keys();

}  // namespace swarmgrid
