// `swarmgrid render`: draws the arena of one simulation (simulate's scenario flags and seed) at
// chosen times (--at … --out FILE.png|.svg), as numbered PNG frames (--frames DIR --every S),
// or as a video (--out FILE.mp4, assembled by ffmpeg).

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/scenario_flags.h"
#include "render/render.h"
#include "sim/world.h"

namespace swarmgrid::cli {
namespace {

namespace fs = std::filesystem;

struct RenderOptions {
  ScenarioFlags scenario;
  std::string at, out, frames;
  double every = 0;
  int size = 600;
  CLI::Option* every_opt = nullptr;
};

// Control steps of a time in seconds; throws when it is not a whole number of 0.1 s periods.
int64_t step_of(double t, const std::string& flag) {
  const double k = std::round(t * 10.0);
  if (!std::isfinite(t) || t < 0 || std::abs(k - t * 10.0) > 1e-6) {
    std::ostringstream s;
    s << flag << " needs non-negative times that are multiples of 0.1 s, not " << t << ".";
    throw InputError(s.str());
  }
  return static_cast<int64_t>(k);
}

std::vector<int64_t> parse_times(const std::string& text) {
  const std::string usage =
      "--at needs comma-separated times in seconds, e.g. --at 0,300,600, not \"" + text + "\".";
  std::vector<int64_t> steps;
  for (double v : parse_number_list(text, usage)) steps.push_back(step_of(v, "--at"));
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

// The frames of one run at the given (ascending) control steps.
template <typename Visit>
void simulate_frames(const sim::Scenario& scenario, uint64_t seed,
                     const std::vector<int64_t>& steps, Visit visit) {
  sim::World world(scenario, seed);
  for (int64_t target : steps) {
    while (world.step_index() < target) world.step();
    visit(capture_frame(world));
  }
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / program;
    if (access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string frame_name(int64_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%05lld.png", static_cast<long long>(i));
  return buf;
}

// Which of the three outputs the flags ask for; every conflicting or missing flag is refused
// with one sentence before anything is simulated.
void check_render_flags(const RenderOptions& o) {
  const std::string ext = file_extension(o.out);
  const bool video = ext == ".mp4";
  const bool has_at = !o.at.empty();
  const bool has_frames = !o.frames.empty();
  const bool has_every = o.every_opt->count() > 0;
  if (o.size < 64 || o.size > 8000) {
    throw InputError("--size must be between 64 and 8000 pixels, not " + std::to_string(o.size) +
                     ".");
  }
  if (!o.out.empty() && !video && ext != ".png" && ext != ".svg") {
    throw InputError("--out must end in .png, .svg or .mp4, not \"" + o.out + "\".");
  }
  if (has_at && (video || has_frames || has_every)) {
    throw InputError(
        "--at draws still panels into --out FILE.png|.svg; frames and videos take --every "
        "instead.");
  }
  if (has_at && o.out.empty()) {
    throw InputError("--at needs --out FILE.png or FILE.svg to draw into.");
  }
  if (!has_at && !has_frames && !video) {
    throw InputError(
        "say what to draw: --at T1,T2,... --out FILE.png|.svg, --frames DIR --every S, or --out "
        "FILE.mp4 --every S.");
  }
  if (!has_at && !has_every) {
    throw InputError("--frames and --out FILE.mp4 need --every S (simulated seconds per frame).");
  }
  if (!has_at && !o.out.empty() && !video) {
    throw InputError("with --every, --out must be a .mp4 video (use --at for still images).");
  }
  if (video && !on_path("ffmpeg")) {
    throw InputError(
        "ffmpeg is not installed (not found on PATH), so no .mp4 can be made; install it or "
        "write PNG frames with --frames DIR --every S.");
  }
}

// --at: one image of panels at the given times.
int render_panels(const RenderOptions& o, const sim::Scenario& scenario, uint64_t seed) {
  const std::vector<int64_t> steps = parse_times(o.at);
  if (steps.back() > scenario.steps()) {
    std::ostringstream s;
    s << "--at " << static_cast<double>(steps.back()) / 10.0
      << " s is after the end of the run (--duration " << scenario.duration << " s).";
    throw InputError(s.str());
  }
  std::vector<ArenaFrame> frames;
  simulate_frames(scenario, seed, steps, [&](ArenaFrame f) { frames.push_back(std::move(f)); });
  write_arena_panels(frames, o.out, o.size);
  std::cout << "wrote " << o.out << " (" << frames.size() << " panel"
            << (frames.size() == 1 ? "" : "s") << ")\n";
  return 0;
}

// The frames directory: --frames DIR, or a temporary one (removed afterwards) for a video.
struct FramesDir {
  fs::path dir;
  bool temporary = false;
  explicit FramesDir(const std::string& frames) {
    if (frames.empty()) {
      std::string tmpl = (fs::temp_directory_path() / "swarmgrid-frames-XXXXXX").string();
      if (mkdtemp(tmpl.data()) == nullptr) throw InputError("cannot create a temporary directory.");
      dir = tmpl;
      temporary = true;
      return;
    }
    dir = frames;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw InputError("cannot create the frames directory " + frames + ": " + ec.message() + ".");
    }
  }
  FramesDir(const FramesDir&) = delete;
  FramesDir& operator=(const FramesDir&) = delete;
  ~FramesDir() {
    std::error_code ec;
    if (temporary) fs::remove_all(dir, ec);
  }
};

// 10 frames per second of video; even dimensions for yuv420p players.
void encode_video(const fs::path& dir, const std::string& out) {
  const std::string pattern = (dir / "frame_%05d.png").string();
  std::vector<std::string> args = {
      "ffmpeg",   "-y",      "-loglevel", "error", "-framerate",
      "10",       "-i",      pattern,     "-vf",   "pad=ceil(iw/2)*2:ceil(ih/2)*2",
      "-pix_fmt", "yuv420p", out};
  const pid_t pid = fork();
  if (pid < 0) throw InputError("cannot start ffmpeg.");
  if (pid == 0) {
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execvp("ffmpeg", argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw InputError("ffmpeg could not write " + out + " (its message is above).");
  }
}

// --every: numbered PNG frames, and a video of them for --out FILE.mp4.
int render_frames(const RenderOptions& o, const sim::Scenario& scenario, uint64_t seed) {
  const int64_t every = step_of(o.every, "--every");
  if (every <= 0) throw InputError("--every must be a positive multiple of 0.1 s.");
  std::vector<int64_t> steps;
  for (int64_t k = 0; k <= scenario.steps(); k += every) steps.push_back(k);
  const FramesDir frames(o.frames);
  int64_t index = 0;
  simulate_frames(scenario, seed, steps, [&](const ArenaFrame& f) {
    write_arena_panels({f}, (frames.dir / frame_name(index++)).string(), o.size);
  });
  if (!o.frames.empty()) std::cout << "wrote " << index << " frames to " << o.frames << '\n';
  if (file_extension(o.out) != ".mp4") return 0;
  encode_video(frames.dir, o.out);
  std::cout << "wrote " << o.out << " (" << index << " frames)\n";
  return 0;
}

int run_render(const RenderOptions& o) {
  check_render_flags(o);
  const sim::Scenario scenario = build_scenario(o.scenario);
  const uint64_t seed = parse_seed(o.scenario.seed);
  return o.at.empty() ? render_frames(o, scenario, seed) : render_panels(o, scenario, seed);
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand(
      "render", "Draw the arena of one simulation at chosen times, as frames or as a video.");
  sub->footer(
      "Scenario flags as for `swarmgrid simulate` (docs/scenario.md). Examples:\n"
      "  swarmgrid render --groups 5 --robots-per-group 30 --bollards --at 0,300,2400 --out a.png\n"
      "  swarmgrid render --duration 600 --frames frames/ --every 5");
  add_scenario_flags(sub, o->scenario);
  sub->add_option("--at", o->at, "Times to draw, seconds (one panel each)")->type_name("T1,T2,...");
  sub->add_option("--out", o->out,
                  "Output: FILE.png or FILE.svg (with --at), FILE.mp4 (with --every)")
      ->type_name("FILE");
  sub->add_option("--frames", o->frames, "Write frame_00000.png, ... into DIR (with --every)")
      ->type_name("DIR");
  o->every_opt =
      sub->add_option("--every", o->every, "Simulated seconds between frames")->type_name("S");
  sub->add_option("--size", o->size, "Panel size in pixels (default 600)")->type_name("PX");
  return Command{sub, [o] { return run_render(*o); }};
}

}  // namespace swarmgrid::cli
