// The README's report commands, run as a new user runs them on a fresh clone, rebuild the
// committed CSVs byte for byte: cells.csv and validation.csv of the paper, confirmation.csv and
// generalisation.csv of the six-parameter study, and its follow-up's generalisation.csv (that
// command is in the study's README). The commands are read from the READMEs themselves, and
// their input files are copied into a temp directory first, so that nothing in the repository
// is written.

#include <gtest/gtest.h>

#include <algorithm>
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

// The words of each `build/swarmgrid report ...` command of a README (continuation lines
// joined), without the executable.
std::vector<std::vector<std::string>> readme_report_commands(const fs::path& readme_path) {
  std::istringstream readme(test::read_file(kSource / readme_path));
  std::vector<std::vector<std::string>> commands;
  std::string command;
  for (std::string line; std::getline(readme, line);) {
    if (command.empty() && line.rfind("build/swarmgrid report ", 0) != 0) continue;
    const bool continued = !line.empty() && line.back() == '\\';
    command += continued ? line.substr(0, line.size() - 1) : line;
    if (continued) continue;
    std::istringstream words(command);
    std::vector<std::string> out;
    for (std::string w; words >> w;) out.push_back(w);
    out.erase(out.begin());  // build/swarmgrid
    commands.push_back(out);
    command.clear();
  }
  return commands;
}

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += a + " ";
  return s;
}

// Runs `args` in a scratch root holding a copy of every file it reads (at the same relative
// path) and requires each of `csvs` (relative paths) to equal the committed file byte for byte.
void expect_rebuilds(const std::vector<std::string>& args, const std::vector<std::string>& csvs) {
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
  for (const std::string& file : csvs) {
    ASSERT_TRUE(fs::exists(root.path() / file)) << file << " not written: " << o.output;
    EXPECT_TRUE(test::read_file(root.path() / file) == test::read_file(kSource / file))
        << file << " rebuilt by the README's command differs from the committed one";
  }
}

// The command of `readme` whose words contain every one of `parts`; empty when there is none.
std::vector<std::string> command_with(const std::vector<const char*>& parts,
                                      const fs::path& readme = "README.md") {
  for (const auto& args : readme_report_commands(readme)) {
    const std::string text = joined(args);
    if (std::all_of(parts.begin(), parts.end(),
                    [&](const char* p) { return text.find(p) != std::string::npos; })) {
      return args;
    }
  }
  return {};
}

TEST(PublishedReport, ReadmeCommandRebuildsCellsAndValidationCsv) {
  // The command this test promises to keep working: both committed databases, the notes.
  const std::vector<std::string> args = command_with(
      {"report ", "--db docs/results/paper-grid.db ", "--db docs/results/paper-validation.db ",
       "--out docs/results ", "--notes docs/results/notes.md "});
  ASSERT_FALSE(args.empty()) << "README.md has no report command over the paper's databases";
  expect_rebuilds(args, {"docs/results/cells.csv", "docs/results/validation.csv"});
}

TEST(PublishedReport, ReadmeCommandRebuildsTheSixParameterConfirmation) {
  const std::vector<std::string> args = command_with(
      {"report ", "--db docs/results/controller-6d/headline-cmaes.db ",
       "--db docs/results/controller-6d/compare-cmaes.db ",
       "--db docs/results/controller-6d/compare-race.db ",
       "--db docs/results/controller-6d/compare-random.db ",
       "--db docs/results/controller-6d/confirmation.db ",
       "--db docs/results/controller-6d/generalisation.db ", "--out docs/results/controller-6d "});
  ASSERT_FALSE(args.empty()) << "README.md has no report command over the six-parameter study";
  expect_rebuilds(args, {"docs/results/controller-6d/confirmation.csv",
                         "docs/results/controller-6d/generalisation.csv"});
}

// The follow-up on R's generalisation has its own report, its command in the study's README.
TEST(PublishedReport, StudyReadmeCommandRebuildsTheFollowUp) {
  const std::vector<std::string> args =
      command_with({"report ", "--db docs/results/controller-6d/compare-race.db ",
                    "--db docs/results/controller-6d/generalisation-r.db ",
                    "--out docs/results/controller-6d/followup-r "},
                   "docs/results/controller-6d/README.md");
  ASSERT_FALSE(args.empty()) << "docs/results/controller-6d/README.md has no follow-up command";
  expect_rebuilds(args, {"docs/results/controller-6d/followup-r/generalisation.csv"});
}

}  // namespace
}  // namespace swarmgrid
