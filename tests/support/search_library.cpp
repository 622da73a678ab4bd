#include "tests/support/search_library.h"

#include "base/angles.h"

namespace motionkb::testing {
namespace {

GaitSpec Walk(double speed, double turn_deg = 0.0, double direction_deg = 0.0) {
  GaitSpec spec;
  spec.speed = speed;
  spec.turn_rate = turn_deg * kDeg;
  spec.travel_direction = direction_deg * kDeg;
  spec.initial_heading = 20.0 * kDeg;
  return spec;
}

GaitSpec Run(double speed, double turn_deg = 0.0) {
  GaitSpec spec = Walk(speed, turn_deg);
  spec.run = true;
  spec.cadence = 170.0;
  spec.seconds = 5.0;
  return spec;
}

}  // namespace

std::vector<Planned> PlannedClips() {
  GaitSpec side = Walk(0.6, 0.0, 90.0);
  side.cadence = 100.0;
  return {
      {"walk-straight-normal",
       "locomotion/walk",
       MakeGait(Walk(1.3)),
       {{"style", "normal"}},
       "a plain walk across the room"},
      {"walk-straight-tired",
       "locomotion/walk",
       MakeGait(Walk(1.0)),
       {{"style", "tired"}},
       "slow, dragging the feet"},
      {"walk-left-curve", "locomotion/walk", MakeGait(Walk(1.2, 30.0)), {{"style", "normal"}}},
      {"walk-right-curve", "locomotion/walk", MakeGait(Walk(1.2, -30.0)), {{"style", "tired"}}},
      {"walk-back", "locomotion/walk/back", MakeGait(Walk(0.8, 0.0, 180.0)), {{"style", "tired"}}},
      {"walk-back-brisk",
       "locomotion/walk/back",
       MakeGait(Walk(1.2, 0.0, 180.0)),
       {{"style", "normal"}}},
      {"walk-side-left", "locomotion/walk/side", MakeGait(side), {{"style", "normal"}}},
      {"walkfast", "locomotion/walk-fast", MakeGait(Walk(1.8)), {{"style", "proud"}}},
      {"run-2.6", "locomotion/run", MakeGait(Run(2.6)), {{"style", "normal"}}},
      {"run-3.4", "locomotion/run", MakeGait(Run(3.4)), {{"style", "tired"}}},
      {"run-left-40", "locomotion/run", MakeGait(Run(2.8, 40.0)), {{"style", "happy"}}},
      {"stand", "idle", MakeStanding(4.0), {{"style", "tired"}, {"gait", "idle"}}},
      {"jumps", "jump", testing::MakeJumps(3), {}},
  };
}

void SearchWriteTest::SetUp() {
  path_ = dir_.File("write.mkb");
  auto library = Library::Open(path_);
  ASSERT_TRUE(library.ok());
  library_ = std::move(library).value();
  for (Planned& p : PlannedClips()) {
    if (std::string(p.name).rfind("walk-", 0) != 0) continue;
    auto skeleton = library_->PutSkeleton(p.gait.skeleton);
    ASSERT_TRUE(skeleton.ok());
    p.gait.clip.name = p.name;
    p.gait.clip.group = p.group;
    p.gait.clip.tags = p.tags;
    p.gait.clip.description = p.description;
    p.gait.clip.skeleton_id = *skeleton;
    ASSERT_TRUE(library_->PutClip(p.gait.clip).ok());
  }
}

}  // namespace motionkb::testing
