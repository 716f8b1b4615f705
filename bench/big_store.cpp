// Writes a large store for measuring `swarmgrid serve` (its overview, heatmap and cells on a
// 10^6-job search): 100 x 100 cells x 100 seeds of a small scenario, with results committed
// through Store::commit as a coordinator would (never simulated: the costs are a smooth
// function of the cell plus a seeded noise, so the heatmap has structure), a few workers, some
// failed jobs and the last 2 % of the jobs left pending, so rate and ETA have work to show.
//
//   build/bench/big_store OUT.db [SEEDS]     (SEEDS = 100: 1,000,000 jobs)
//   build/swarmgrid serve --db OUT.db --bind 127.0.0.1:8090 &
//   curl -s -o /dev/null -w '%{time_total}\n' http://127.0.0.1:8090/api/db/0/overview

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>

#include "proto/messages.h"
#include "search/spec.h"
#include "sim/version.h"
#include "store/store.h"

using namespace swarmgrid;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: big_store OUT.db [SEEDS]\n";
    return 2;
  }
  const std::string path = argv[1];
  const int seeds = argc > 2 ? std::stoi(argv[2]) : 100;
  if (std::filesystem::exists(path)) {
    std::cerr << path << " exists; give a new file.\n";
    return 2;
  }
  const Spec spec = parse_spec(nlohmann::json::parse(R"({"name": "big-store",
    "description": "100 x 100 cells x N seeds, results written by bench/big_store, not simulated",
    "scenario": {"groups": 3, "robots_per_group": 4, "arena": 100.0, "duration": 20.0},
    "axes": [{"field": "controller.vl2", "from": -0.99, "to": 1.0, "step": 0.02},
             {"field": "controller.vr2", "from": -0.99, "to": 1.0, "step": 0.02}],
    "seeds": )" + std::to_string(seeds) + "}"));
  const auto t0 = std::chrono::steady_clock::now();
  Store store =
      Store::open_for_spec(path, spec, current_provenance(proto::kProtocolVersion, "big_store"));
  const auto t1 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.15);
  const int64_t total = static_cast<int64_t>(store.jobs().size());
  const int64_t done = total - total / 50;
  Batch batch;
  for (int w = 0; w < 4; ++w) {
    batch.workers.push_back({"node" + std::to_string(w) + "/1", "node" + std::to_string(w), 8,
                             sim::kSimVersion, proto::kProtocolVersion, 0});
  }
  for (int64_t id = 0; id < done; ++id) {
    const Job& job = store.jobs()[static_cast<size_t>(id)];
    if (id % 9973 == 17) {  // a few failed for good
      for (int k = 0; k < 3; ++k) {
        batch.updates.push_back({JobUpdate::error, id, "the scenario cannot be placed"});
      }
      continue;
    }
    const double x = job.values[0].to_double(), y = job.values[1].to_double();
    ResultRecord r;
    r.job_id = id;
    r.run.cost = std::exp(22.0 + 1.5 * (y - x) * (y - x) + 0.8 * x + noise(rng));
    r.run.final.d = 50;
    r.run.final.u = 10;
    r.run.final.pc = 0.5 + 0.5 * std::tanh(x - y);
    r.run.final.d_groups.assign(3, 50.0 / 3);
    r.run.final.u_groups.assign(3, 10.0 / 3);
    r.run.final.pc_groups.assign(3, r.run.final.pc);
    r.run.steps = 200;
    r.run.seed = job.seed;
    r.run.sim_version = sim::kSimVersion;
    r.wall_seconds = 0.01;
    r.worker = "node" + std::to_string(id % 4) + "/1";
    r.worker_host = "node" + std::to_string(id % 4);
    batch.results.push_back(std::move(r));
    if (batch.results.size() == 20000) {
      store.commit(batch);
      batch = Batch{};
    }
  }
  store.commit(batch);
  const auto t2 = std::chrono::steady_clock::now();
  const Counts c = store.counts();
  std::printf(
      "%s: %lld jobs (%lld done, %lld failed, %lld pending); jobs inserted in %.1f s, "
      "results committed in %.1f s\n",
      path.c_str(), static_cast<long long>(c.total), static_cast<long long>(c.done),
      static_cast<long long>(c.failed), static_cast<long long>(c.pending),
      std::chrono::duration<double>(t1 - t0).count(),
      std::chrono::duration<double>(t2 - t1).count());
  return 0;
}
