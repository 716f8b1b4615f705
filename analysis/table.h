#pragma once

// A generic result table: column names and rows of JSON scalars (numbers, strings, null). What
// `swarmgrid query` prints (render/render.h formats it as a table, CSV or JSON).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace swarmgrid {

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;
};

}  // namespace swarmgrid
