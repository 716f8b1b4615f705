#include "search/scenario_json.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace swarmgrid {
namespace {

using nlohmann::json;

// One table drives both directions, so a key cannot be written without being readable.
enum class Kind { count, number, flag };

struct Field {
  const char* key;
  Kind kind;
  int sim::Scenario::*count = nullptr;
  double sim::Scenario::*number = nullptr;
  bool sim::Scenario::*flag = nullptr;
};

const Field kFields[] = {
    {"groups", Kind::count, &sim::Scenario::groups},
    {"robots_per_group", Kind::count, &sim::Scenario::robots_per_group},
    {"arena", Kind::number, nullptr, &sim::Scenario::arena},
    {"duration", Kind::number, nullptr, &sim::Scenario::duration},
    {"bollards", Kind::flag, nullptr, nullptr, &sim::Scenario::bollards},
    {"bollard_radius", Kind::number, nullptr, &sim::Scenario::bollard_radius},
    {"bollard_circle", Kind::number, nullptr, &sim::Scenario::bollard_circle},
    {"motor_noise", Kind::number, nullptr, &sim::Scenario::motor_noise},
    {"footprint", Kind::number, nullptr, &sim::Scenario::footprint},
};

struct Wheel {
  const char* key;
  double sim::Controller::*value;
};

const Wheel kWheels[] = {
    {"vl0", &sim::Controller::vl0}, {"vr0", &sim::Controller::vr0}, {"vl1", &sim::Controller::vl1},
    {"vr1", &sim::Controller::vr1}, {"vl2", &sim::Controller::vl2}, {"vr2", &sim::Controller::vr2},
};

constexpr const char* kControllerKey = "controller";

std::string join(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : ", ") + w;
  return out;
}

// "a string", "an array", "2.5": what the user wrote, for the error sentence.
std::string describe(const json& value) {
  if (value.is_number() || value.is_boolean()) return value.dump();
  if (value.is_null()) return "null";
  if (value.is_array() && value.empty()) return "an empty list";
  const std::string type = value.type_name();
  return (type == "array" || type == "object" ? "an " : "a ") + type;
}

[[noreturn]] void fail(const std::string& key, const std::string& what, const json& value) {
  throw std::invalid_argument("scenario key \"" + key + "\" " + what + ", not " + describe(value) +
                              ".");
}

double to_number(const json& value, const std::string& key) {
  if (!value.is_number()) fail(key, "must be a number", value);
  return value.get<double>();
}

int to_count(const json& value, const std::string& key) {
  constexpr auto kMax = static_cast<double>(std::numeric_limits<int>::max());
  constexpr auto kMin = static_cast<double>(std::numeric_limits<int>::min());
  if (!value.is_number()) fail(key, "must be a whole number", value);
  if (value.is_number_unsigned()) {
    if (value.get<uint64_t>() > static_cast<uint64_t>(std::numeric_limits<int>::max())) {
      fail(key, "is out of range", value);
    }
    return static_cast<int>(value.get<uint64_t>());
  }
  if (value.is_number_integer()) {
    const auto v = value.get<int64_t>();
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      fail(key, "is out of range", value);
    }
    return static_cast<int>(v);
  }
  // A float that is a whole number (3.0) is accepted: generated specs may write counts so.
  const double v = value.get<double>();
  if (std::floor(v) != v) fail(key, "must be a whole number", value);
  if (v < kMin || v > kMax) fail(key, "is out of range", value);
  return static_cast<int>(v);
}

bool to_flag(const json& value, const std::string& key) {
  if (!value.is_boolean()) fail(key, "must be true or false", value);
  return value.get<bool>();
}

template <class Json>
Json to_json_impl(const sim::Scenario& s) {
  Json out = Json::object();
  for (const Field& f : kFields) {
    switch (f.kind) {
      case Kind::count:
        out[f.key] = s.*f.count;
        break;
      case Kind::number:
        out[f.key] = s.*f.number;
        break;
      case Kind::flag:
        out[f.key] = s.*f.flag;
        break;
    }
  }
  Json controller = Json::object();
  for (const Wheel& w : kWheels) controller[w.key] = s.controller.*w.value;
  out[kControllerKey] = std::move(controller);
  return out;
}

void apply_controller(const json& value, sim::Controller& controller) {
  if (!value.is_object()) {
    fail(kControllerKey, "must be an object with keys " + join(controller_keys()), value);
  }
  for (const auto& [key, v] : value.items()) {
    const Wheel* wheel = nullptr;
    for (const Wheel& w : kWheels) {
      if (key == w.key) wheel = &w;
    }
    if (wheel == nullptr) {
      throw std::invalid_argument("unknown scenario key \"controller." + key +
                                  "\"; the controller's keys are " + join(controller_keys()) + ".");
    }
    controller.*wheel->value = to_number(v, std::string(kControllerKey) + "." + key);
  }
}

}  // namespace

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const Field& f : kFields) k.emplace_back(f.key);
    k.emplace_back(kControllerKey);
    return k;
  }();
  return keys;
}

const std::vector<std::string>& controller_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const Wheel& w : kWheels) k.emplace_back(w.key);
    return k;
  }();
  return keys;
}

nlohmann::json scenario_to_json(const sim::Scenario& scenario) {
  return to_json_impl<nlohmann::json>(scenario);
}

nlohmann::ordered_json scenario_to_ordered_json(const sim::Scenario& scenario) {
  return to_json_impl<nlohmann::ordered_json>(scenario);
}

sim::Scenario scenario_from_json(const nlohmann::json& json, const sim::Scenario& base) {
  if (!json.is_object()) {
    throw std::invalid_argument("a scenario must be a JSON object, not " + describe(json) + ".");
  }
  sim::Scenario s = base;
  for (const auto& [key, value] : json.items()) {
    if (key == kControllerKey) {
      apply_controller(value, s.controller);
      continue;
    }
    const Field* field = nullptr;
    for (const Field& f : kFields) {
      if (key == f.key) field = &f;
    }
    if (field == nullptr) {
      throw std::invalid_argument("unknown scenario key \"" + key + "\"; the keys are " +
                                  join(scenario_keys()) + ".");
    }
    switch (field->kind) {
      case Kind::count:
        s.*field->count = to_count(value, key);
        break;
      case Kind::number:
        s.*field->number = to_number(value, key);
        break;
      case Kind::flag:
        s.*field->flag = to_flag(value, key);
        break;
    }
  }
  if (std::string problem = sim::validate(s); !problem.empty()) {
    throw std::invalid_argument(problem);
  }
  return s;
}

void set_scenario_field(nlohmann::json& scenario, const std::string& dotted_path,
                        nlohmann::json value) {
  nlohmann::json* node = &scenario;
  size_t start = 0;
  for (size_t dot = dotted_path.find('.'); dot != std::string::npos;
       dot = dotted_path.find('.', start)) {
    node = &(*node)[dotted_path.substr(start, dot - start)];
    start = dot + 1;
  }
  (*node)[dotted_path.substr(start)] = std::move(value);
}

}  // namespace swarmgrid
