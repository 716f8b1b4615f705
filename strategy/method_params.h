#pragma once

// Reading a method object's parameters, with one-sentence errors that name the key. Each
// reader writes the value in force (given or default) back into `params`, so that a state shows
// every parameter the method ran with.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace swarmgrid::strategy::detail {

int64_t int_param(nlohmann::json& params, const char* key, int64_t fallback, int64_t min,
                  int64_t max);
double real_param(nlohmann::json& params, const char* key, double fallback, double min, double max);
// Rejects keys the method does not know (name, budget and seed are every method's).
void check_keys(const nlohmann::json& method, const std::vector<std::string>& known);

}  // namespace swarmgrid::strategy::detail
