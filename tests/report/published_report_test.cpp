// The README's report command, run as a new user runs it on a fresh clone, rebuilds the
// committed cells.csv and validation.csv byte for byte. The command is read from README.md
// itself, and its input files are copied into a temp directory first, so that nothing in the
// repository is written.

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "spawn.h"

namespace swarmgrid {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = SWARMGRID_SOURCE_DIR;

// The words of the README's `build/swarmgrid report ...` command (continuation lines joined),
// without the executable; empty when the README has none.
std::vector<std::string> readme_report_command() {
  std::istringstream readme(test::read_file(kSource / "README.md"));
  std::string command;
  for (std::string line; std::getline(readme, line);) {
    if (command.empty() && line.rfind("build/swarmgrid report ", 0) != 0) continue;
    const bool continued = !line.empty() && line.back() == '\\';
    command += continued ? line.substr(0, line.size() - 1) : line;
    if (!continued) break;
  }
  std::istringstream words(command);
  std::vector<std::string> out;
  for (std::string w; words >> w;) out.push_back(w);
  if (!out.empty()) out.erase(out.begin());  // build/swarmgrid
  return out;
}

TEST(PublishedReport, ReadmeCommandRebuildsCellsAndValidationCsv) {
  const std::vector<std::string> args = readme_report_command();
  ASSERT_FALSE(args.empty()) << "README.md has no `build/swarmgrid report` command";
  const std::string joined = [&] {
    std::string s;
    for (const auto& a : args) s += a + " ";
    return s;
  }();
  // The command this test promises to keep working: both committed databases, the notes.
  for (const char* part :
       {"report ", "--db docs/results/paper-grid.db ", "--db docs/results/paper-validation.db ",
        "--out docs/results ", "--notes docs/results/notes.md "}) {
    EXPECT_NE(joined.find(part), std::string::npos) << "README's command: " << joined;
  }

  // Every file the command reads, at the same relative path under a scratch root.
  test::TempDir root;
  for (size_t i = 0; i + 1 < args.size(); ++i) {
    if (args[i] != "--db" && args[i] != "--notes") continue;
    const fs::path rel = args[i + 1];
    ASSERT_TRUE(fs::exists(kSource / rel)) << rel << " is not committed";
    fs::create_directories((root.path() / rel).parent_path());
    fs::copy_file(kSource / rel, root.path() / rel);
  }
  test::Limits in_root;
  in_root.cwd = root.path();
  in_root.timeout_s = 600;
  const test::Outcome o = test::run_limited(args, root / "report.log", in_root);
  ASSERT_EQ(o.code, 0) << o.output;
  for (const char* file : {"docs/results/cells.csv", "docs/results/validation.csv"}) {
    ASSERT_TRUE(fs::exists(root.path() / file)) << file << " not written: " << o.output;
    EXPECT_TRUE(test::read_file(root.path() / file) == test::read_file(kSource / file))
        << file << " rebuilt by the README's command differs from the committed one";
  }
}

}  // namespace
}  // namespace swarmgrid
