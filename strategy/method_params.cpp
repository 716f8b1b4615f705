#include "strategy/method_params.h"

#include <algorithm>
#include <stdexcept>

namespace swarmgrid::strategy::detail {

using nlohmann::json;

void check_keys(const json& method, const std::vector<std::string>& known) {
  for (const auto& [key, value] : method.items()) {
    if (key == "name" || key == "budget" || key == "seed") continue;
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw std::invalid_argument("method key " + key + " is not known to method " +
                                  method["name"].get<std::string>() + ".");
    }
  }
}

int64_t int_param(json& params, const char* key, int64_t fallback, int64_t min, int64_t max) {
  int64_t value = fallback;
  if (params.contains(key)) {
    const json& j = params[key];
    if (!j.is_number_integer()) {
      throw std::invalid_argument(std::string("method key ") + key + " must be an integer.");
    }
    value = j.get<int64_t>();
  }
  if (value < min || value > max) {
    throw std::invalid_argument(std::string("method key ") + key + " must be between " +
                                std::to_string(min) + " and " + std::to_string(max) + ".");
  }
  params[key] = value;
  return value;
}

double real_param(json& params, const char* key, double fallback, double min, double max) {
  double value = fallback;
  if (params.contains(key)) {
    const json& j = params[key];
    if (!j.is_number()) {
      throw std::invalid_argument(std::string("method key ") + key + " must be a number.");
    }
    value = j.get<double>();
  }
  if (!(value >= min && value <= max)) {
    throw std::invalid_argument(std::string("method key ") + key + " must be between " +
                                json(min).dump() + " and " + json(max).dump() + ".");
  }
  params[key] = value;
  return value;
}

}  // namespace swarmgrid::strategy::detail
