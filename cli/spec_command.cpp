// `swarmgrid spec show NAME|FILE`: a preset or spec file as the full, canonical spec JSON.

#include <algorithm>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.h"
#include "search/scenario_json.h"
#include "search/spec.h"

namespace swarmgrid::cli {
namespace {

// The canonical spec with keys in reading order (nlohmann::json would sort them).
nlohmann::ordered_json ordered_spec(const Spec& spec) {
  const nlohmann::json j = spec_show_json(spec);
  nlohmann::ordered_json out;
  for (const char* key : {"name", "description", "scenario", "axes", "space", "method", "seeds",
                          "series_every", "cells", "jobs"}) {
    if (!j.contains(key)) continue;
    if (std::string(key) == "scenario") {
      out[key] = scenario_to_ordered_json(spec.base);
    } else {
      out[key] = nlohmann::ordered_json::parse(j[key].dump());
    }
  }
  return out;
}

// Pretty JSON with lists of plain values on one line, so that a 21-value axis stays readable.
void print(const nlohmann::ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<size_t>(indent) * 2, ' ');
  const std::string inner(static_cast<size_t>(indent + 1) * 2, ' ');
  if (j.is_object() && !j.empty()) {
    out += "{\n";
    size_t i = 0;
    for (const auto& [key, value] : j.items()) {
      out += inner + nlohmann::ordered_json(key).dump() + ": ";
      print(value, indent + 1, out);
      out += ++i < j.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (j.is_array() && !j.empty() &&
             std::any_of(j.begin(), j.end(), [](const auto& v) { return v.is_structured(); })) {
    out += "[\n";
    for (size_t i = 0; i < j.size(); ++i) {
      out += inner;
      print(j[i], indent + 1, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else if (j.is_array()) {
    out += "[";
    for (size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + j[i].dump();
    out += "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

Command add_spec_command(CLI::App& app) {
  CLI::App* sub = app.add_subcommand("spec", "Inspect search specs.");
  sub->require_subcommand(1);
  auto name = std::make_shared<std::string>();
  CLI::App* show = sub->add_subcommand(
      "show",
      "Print a preset or spec file as the full spec JSON, with \"cells\" and \"jobs\" totals.");
  show->add_option("spec", *name, "Preset name (see 'swarmgrid presets') or spec JSON file")
      ->required()
      ->type_name("NAME|FILE");
  show->footer("The output is itself a valid spec file (docs/spec.md).");
  return Command{sub, [name] {
                   const Spec spec = load_spec(*name);
                   std::string text;
                   print(ordered_spec(spec), 0, text);
                   std::cout << text << '\n';
                   return 0;
                 }};
}

}  // namespace swarmgrid::cli
