// The published results (docs/results/) stay reproducible: jobs of the paper presets, run again
// by this build, give the numbers the committed databases hold, bit for bit. A change that moves
// a trajectory fails here and must bump sim::kSimVersion (and rerun the searches).

#include <gtest/gtest.h>

#include <string>

#include "sim/run.h"
#include "sim/version.h"
#include "spec/spec.h"

namespace swarmgrid {
namespace {

struct Published {
  const char* preset;
  const char* key;  // job_key of the job
  double cost, d, u, pc;
};

// Copied from the results tables of docs/results/paper-validation.db and of the paper-grid run
// (sim_version 1), written here as hexadecimal floats so that every bit is visible.
const Published kPublished[] = {
    {"paper-grid", "controller.vl2=-0.7;controller.vr2=-1;seed=1", 0x1.2ef93fcf0463cp+35,
     0x1.25ea3c1bad690p+7, 0x1.419c5d8e7762fp+8, 1.0},
    {"paper-grid", "controller.vl2=-1;controller.vr2=0;seed=1", 0x1.df4a466e53a20p+37,
     0x1.cca96ac012e92p+9, 0x1.7cedb84505af6p+13, 0x1.a740da740da74p-2},
    {"paper-validation", "groups=5;robots_per_group=30;bollards=true;seed=1", 0x1.45dd06cb95fd7p+36,
     0x1.f0db9b6d57501p+7, 0x1.7def1bdf55138p+9, 1.0},
};

TEST(PublishedResults, PaperJobsReproduceBitForBit) {
  ASSERT_EQ(sim::kSimVersion, 1) << "a new sim_version: rerun the searches and update the table";
  for (const Published& p : kPublished) {
    SCOPED_TRACE(std::string(p.preset) + " " + p.key);
    const Spec spec = load_preset(p.preset);
    bool found = false;
    for (const Job& job : enumerate_jobs(spec)) {
      if (job_key(spec, job) != p.key) continue;
      found = true;
      const sim::RunResult r = sim::run(job_scenario(spec, job), job.seed);
      // EXPECT_EQ on doubles is exact; %a shows a difference in the last bit.
      EXPECT_EQ(r.cost, p.cost) << std::hexfloat << r.cost;
      EXPECT_EQ(r.final.d, p.d) << std::hexfloat << r.final.d;
      EXPECT_EQ(r.final.u, p.u) << std::hexfloat << r.final.u;
      EXPECT_EQ(r.final.pc, p.pc) << std::hexfloat << r.final.pc;
      EXPECT_EQ(r.steps, 24000);
    }
    EXPECT_TRUE(found) << "the preset no longer has this job";
  }
}

}  // namespace
}  // namespace swarmgrid
