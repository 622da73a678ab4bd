#pragma once
// `motionkb bench plan`: the timing half of scene planning on random crowds (fixed seeds):
// ScheduleScene and SynchronizeSchedules (the priority-ordered reservation, docs/scene.md "How
// conflicts are solved"), as median ms and us per character-second, beside a baseline measured
// in the same run: sampling every schedule once at the scene's fps (the least any sampled
// conflict search does). The whole plan (PlanJob, the baking) is not in it.

namespace motionkb {

struct BenchPlanArgs {
  int repeat = 5;  // runs per scene (median reported)
};

int RunPlanBenchmark(const BenchPlanArgs& args);

}  // namespace motionkb
