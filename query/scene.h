#pragma once
// A scene (docs/scene.md), the paper's visual script: for each character a path drawn on the
// floor, a motion type per stretch, optional speeds, arrival times and waits, and the
// constraints that keep several characters consistent in time. This is the parsed, typed form;
// app/scene_document.h reads it from JSON and says which field is wrong. Units: metres,
// seconds, radians in memory (the document's `*_deg` fields are degrees); floor points are
// (x, z), Y up; heading = atan2(x, z), turns positive to the left.

#include <array>
#include <cstdint>
#include <glm/vec2.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "base/status.h"
#include "query/search.h"

namespace motionkb {

// One stretch of a path: from the previous point (the start, or the previous stretch's `to`)
// to `to`, in `motion`.
struct SceneStretch {
  glm::dvec2 to{0.0};               // m, floor point (x, z)
  std::string motion;               // a motion type as --type reads it (group path + descendants)
  std::optional<double> speed;      // m/s, > 0: the stretch's speed
  std::optional<double> arrive_at;  // s, scene time at which the character passes `to`
  double wait = 0.0;                // s, >= 0: held standing at `to` before the next stretch
  std::optional<double> face;       // rad: heading turned to while waiting (or stopped) at `to`
};

// Where a character is at a scene time. A plan reports one per character per second; a scene
// may start a character from one (replanning), and the result continues without a pop.
struct CharacterState {
  double time = 0.0;         // s, scene time
  glm::dvec2 position{0.0};  // m, the pelvis on the floor
  double heading = 0.0;      // rad, the body's facing
  glm::dvec2 velocity{0.0};  // m/s, the pelvis on the floor
  std::string motion;        // the motion type being played ("stand" when at rest)
  int64_t clip_id = 0;       // the library clip being played (0: none, e.g. a held pose)
  double phase = 0.0;        // gait phase in [0, 1) of that clip's cycle
  int stretch = -1;          // the stretch being walked; -1 before the first
};

struct SceneCharacter {
  enum class End { kStop, kContinue };

  std::string name;                  // unique in the scene
  std::vector<TagFilter> tags;       // "motions": {"tags": ...}: every clip chosen carries these
  std::optional<std::string> stand;  // the standing motion type; default: see docs/scene.md
  glm::dvec2 start_position{0.0};    // m
  double start_heading = 0.0;        // rad
  double start_time = 0.0;           // s
  std::optional<CharacterState> from_state;  // replanning: start from a reported state
  std::vector<SceneStretch> path;            // at least one stretch
  End end = End::kStop;
  int priority = 0;  // higher keeps its timing; lower yields
};

// A point of a character's path: `waypoint` indexes `path` (0 = the first stretch's `to`).
struct WaypointRef {
  std::string character;
  int waypoint = 0;
};

struct ArriveTogether {
  std::vector<WaypointRef> waypoints;  // two or more; the latest sets the time
};
struct Meet {
  std::array<std::string, 2> characters;
  glm::dvec2 at{0.0};     // m, the meeting point (midway between the two at rest)
  double distance = 1.0;  // m, > 0: between the two pelvises, facing each other
};
struct StartAfter {
  std::string character;  // starts moving when `after` is reached
  WaypointRef after;
};
using SyncConstraint = std::variant<ArriveTogether, Meet, StartAfter>;

struct Scene {
  double fps = 30.0;
  std::vector<SceneCharacter> characters;
  std::vector<SyncConstraint> sync;

  // The scene's own consistency, before any library is looked at: fps in (0, 240], unique
  // non-empty names, finite numbers, no zero-length stretch, waypoints and characters that
  // exist, arrival times that increase along a path. kInvalidArgument naming the field as the
  // document spells it ("characters[1].path[0].to").
  Status Validate() const;
};

}  // namespace motionkb
