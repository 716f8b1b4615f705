#pragma once

// The page's files, compiled into the binary from serve/assets/ (serve/embed.cmake): nothing is
// read from disk or fetched at run time.

#include <string_view>
#include <vector>

namespace swarmgrid::serve {

struct Asset {
  std::string_view path;  // URL path: "/", "/app.js", …
  std::string_view type;  // Content-Type
  std::string_view body;
};
const std::vector<Asset>& assets();

}  // namespace swarmgrid::serve
