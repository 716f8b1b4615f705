#include "serve/snapshot.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/decimal.h"
#include "render/render.h"
#include "serve/api.h"
#include "sim/world.h"

namespace swarmgrid::serve {

std::vector<int64_t> parse_snapshot_times(const std::string& text, double duration) {
  const std::string usage =
      "at must be comma-separated times in seconds, multiples of 0.1 (e.g. at=0,600,2400), not "
      "\"" +
      text + "\".";
  std::vector<int64_t> steps;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    Decimal t;
    try {
      t = Decimal::parse(item);
    } catch (const std::invalid_argument&) {
      throw ApiError(400, usage);
    }
    // Exact: a tenth of a second is a control step, so 10·t must be a whole number.
    const Decimal tenths = t.times(10);
    if (t.is_negative() || !tenths.is_integer()) throw ApiError(400, usage);
    if (t.to_double() > duration) {
      std::ostringstream s;
      s << "at=" << item << " is after the end of the run (" << duration << " s).";
      throw ApiError(400, s.str());
    }
    steps.push_back(tenths.to_int());
  }
  if (steps.empty() || text.back() == ',') throw ApiError(400, usage);
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  if (steps.size() > static_cast<size_t>(kMaxSnapshotTimes)) {
    throw ApiError(400, "at takes at most " + std::to_string(kMaxSnapshotTimes) + " times, not " +
                            std::to_string(steps.size()) + ".");
  }
  return steps;
}

std::string snapshot_png(const Spec& spec, const Job& job, const std::vector<int64_t>& steps,
                         int panel_px, const std::string& scratch_dir) {
  std::vector<ArenaFrame> frames;
  sim::World world(job_scenario(spec, job), job.seed);
  for (int64_t target : steps) {
    while (world.step_index() < target) world.step();
    frames.push_back(capture_frame(world));
  }
  const std::filesystem::path path =
      std::filesystem::path(scratch_dir) / ("job-" + std::to_string(job.index) + ".png");
  write_arena_panels(frames, path.string(), panel_px, static_cast<int>(frames.size()));
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::filesystem::remove(path);
  return bytes;
}

}  // namespace swarmgrid::serve
