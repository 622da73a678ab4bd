#include "query/scene.h"

#include <cmath>
#include <glm/geometric.hpp>
#include <map>
#include <set>
#include <string>

#include "base/json_document.h"
#include "motion/names.h"

namespace motionkb {
namespace {

// How short a stretch may be: below a centimetre a stretch is a point drawn twice.
constexpr double kMinStretchLength = 0.01;  // m
constexpr double kMaxFps = 240.0;

bool Finite(glm::dvec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

std::string PointText(glm::dvec2 p) { return "[" + NumberText(p.x) + ", " + NumberText(p.y) + "]"; }

Status Bad(const std::string& field, const std::string& what) {
  return Status::InvalidArgument(field + ": " + what);
}

std::string CharacterField(size_t c) { return "characters[" + std::to_string(c) + "]"; }

Status ValidateState(const CharacterState& state, const std::string& field) {
  if (!std::isfinite(state.time) || state.time < 0.0) {
    return Bad(field + ".time", "expected a finite time >= 0 s");
  }
  if (!Finite(state.position)) return Bad(field + ".position", "expected finite [x, z]");
  if (!std::isfinite(state.heading)) return Bad(field + ".heading_deg", "expected a finite angle");
  if (!Finite(state.velocity)) return Bad(field + ".velocity", "expected finite [x, z]");
  if (!std::isfinite(state.phase) || state.phase < 0.0 || state.phase >= 1.0) {
    return Bad(field + ".phase", "expected a gait phase in [0, 1)");
  }
  if (state.clip_id < 0) return Bad(field + ".clip_id", "expected a clip id >= 0");
  return Status::Ok();
}

Status ValidateStretch(const SceneCharacter& character, size_t s, glm::dvec2 from,
                       const std::string& field) {
  const SceneStretch& stretch = character.path[s];
  if (!Finite(stretch.to)) return Bad(field + ".to", "expected [x, z], two finite numbers (m)");
  const double length = glm::length(stretch.to - from);
  if (length < kMinStretchLength) {
    return Bad(field + ".to", "the stretch from " + PointText(from) + " to " +
                                  PointText(stretch.to) + " has no length (" + character.name +
                                  "'s point is the one before it; at least 1 cm)");
  }
  if (stretch.motion.empty()) return Bad(field + ".motion", "a stretch needs a motion type");
  if (stretch.speed && !(std::isfinite(*stretch.speed) && *stretch.speed > 0.0)) {
    return Bad(field + ".speed", "expected a speed above 0 m/s");
  }
  if (stretch.arrive_at && !std::isfinite(*stretch.arrive_at)) {
    return Bad(field + ".arrive_at", "expected a finite time (s)");
  }
  if (stretch.speed && stretch.arrive_at) {
    return Bad(field, "give speed or arrive_at, not both (the time fixes the speed)");
  }
  if (!std::isfinite(stretch.wait) || stretch.wait < 0.0) {
    return Bad(field + ".wait", "expected a time >= 0 s");
  }
  if (stretch.face && !std::isfinite(*stretch.face)) {
    return Bad(field + ".face_deg", "expected a finite angle");
  }
  return Status::Ok();
}

Status ValidateCharacter(const SceneCharacter& character, size_t c) {
  const std::string field = CharacterField(c);
  if (!Finite(character.start_position)) {
    return Bad(field + ".start.position", "expected [x, z], two finite numbers (m)");
  }
  if (!std::isfinite(character.start_heading)) {
    return Bad(field + ".start.heading_deg", "expected a finite angle");
  }
  if (!std::isfinite(character.start_time) || character.start_time < 0.0) {
    return Bad(field + ".start.time", "expected a time >= 0 s");
  }
  if (character.from_state) {
    MOTIONKB_RETURN_IF_ERROR(ValidateState(*character.from_state, field + ".start.state"));
  }
  if (character.stand && character.stand->empty()) {
    return Bad(field + ".stand", "expected a motion type, not \"\"");
  }
  if (character.path.empty()) return Bad(field + ".path", "a character needs at least one stretch");
  glm::dvec2 from = character.start_position;
  // The latest time the path has fixed so far: the start, or the last timed point plus the
  // waits held since.
  double fixed = character.start_time;
  std::string fixed_by = "the start time";
  for (size_t s = 0; s < character.path.size(); ++s) {
    const std::string at = field + ".path[" + std::to_string(s) + "]";
    MOTIONKB_RETURN_IF_ERROR(ValidateStretch(character, s, from, at));
    const SceneStretch& stretch = character.path[s];
    if (stretch.arrive_at) {
      if (!(*stretch.arrive_at > fixed)) {
        return Bad(at + ".arrive_at", NumberText(*stretch.arrive_at) + " s is not after " +
                                          fixed_by + " (" + NumberText(fixed) +
                                          " s): arrival times must increase along a path");
      }
      fixed = *stretch.arrive_at;
      fixed_by = "path[" + std::to_string(s) + "].arrive_at";
    }
    if (stretch.wait > 0.0) {
      fixed += stretch.wait;
      fixed_by += " plus the waits after it";
    }
    from = stretch.to;
  }
  return Status::Ok();
}

// The character of `name` (its index), or an error naming `field`.
Result<size_t> FindCharacter(const std::map<std::string, size_t>& names, const std::string& name,
                             const std::string& field) {
  const auto it = names.find(name);
  if (it == names.end()) return Bad(field, "no character is named '" + name + "'");
  return it->second;
}

Status ValidateWaypoint(const Scene& scene, const std::map<std::string, size_t>& names,
                        const WaypointRef& ref, const std::string& field) {
  auto c = FindCharacter(names, ref.character, field + ".character");
  if (!c.ok()) return c.status();
  const size_t count = scene.characters[*c].path.size();
  if (ref.waypoint < 0 || static_cast<size_t>(ref.waypoint) >= count) {
    return Bad(field + ".waypoint", std::to_string(ref.waypoint) + " is not one of " +
                                        ref.character + "'s waypoints (0.." +
                                        std::to_string(count - 1) + ")");
  }
  return Status::Ok();
}

Status ValidateSync(const Scene& scene, const std::map<std::string, size_t>& names, size_t i) {
  const std::string field = "sync[" + std::to_string(i) + "]";
  const SyncConstraint& constraint = scene.sync[i];
  if (const auto* together = std::get_if<ArriveTogether>(&constraint)) {
    const std::string at = field + ".arrive_together";
    if (together->waypoints.size() < 2) return Bad(at, "expected two or more waypoints");
    std::set<std::string> seen;
    for (size_t w = 0; w < together->waypoints.size(); ++w) {
      const WaypointRef& ref = together->waypoints[w];
      const std::string item = at + "[" + std::to_string(w) + "]";
      MOTIONKB_RETURN_IF_ERROR(ValidateWaypoint(scene, names, ref, item));
      if (!seen.insert(ref.character).second) {
        return Bad(item + ".character",
                   ref.character + " is named twice: one point per character arrives together");
      }
    }
  } else if (const auto* meet = std::get_if<Meet>(&constraint)) {
    const std::string at = field + ".meet";
    for (size_t k = 0; k < 2; ++k) {
      auto c =
          FindCharacter(names, meet->characters[k], at + ".characters[" + std::to_string(k) + "]");
      if (!c.ok()) return c.status();
    }
    if (meet->characters[0] == meet->characters[1]) {
      return Bad(at + ".characters", "a character cannot meet itself");
    }
    if (!Finite(meet->at)) return Bad(at + ".at", "expected [x, z], two finite numbers (m)");
    if (!(std::isfinite(meet->distance) && meet->distance > 0.0)) {
      return Bad(at + ".distance", "expected a distance above 0 m");
    }
  } else if (const auto* after = std::get_if<StartAfter>(&constraint)) {
    const std::string at = field + ".start_after";
    auto c = FindCharacter(names, after->character, at + ".character");
    if (!c.ok()) return c.status();
    MOTIONKB_RETURN_IF_ERROR(ValidateWaypoint(scene, names, after->after, at + ".after"));
    if (after->after.character == after->character) {
      return Bad(at + ".after.character", "a character cannot start after its own waypoint");
    }
  }
  return Status::Ok();
}

}  // namespace

Status Scene::Validate() const {
  if (!(std::isfinite(fps) && fps > 0.0 && fps <= kMaxFps)) {
    return Bad("fps", NumberText(fps) + " is not in (0, 240]");
  }
  if (characters.empty()) return Bad("characters", "a scene needs at least one character");
  std::map<std::string, size_t> names;
  for (size_t c = 0; c < characters.size(); ++c) {
    const std::string& name = characters[c].name;
    if (name.empty()) return Bad(CharacterField(c) + ".name", "a character needs a name");
    // A character's result becomes a clip of that name and a file of that stem.
    Status named = CheckClipName(name);
    if (!named.ok()) {
      return Bad(CharacterField(c) + ".name",
                 named.message() + " (a character's name names its clip and its file)");
    }
    const auto [it, added] = names.emplace(name, c);
    if (!added) {
      return Bad(CharacterField(c) + ".name",
                 "'" + name + "' is already the name of " + CharacterField(it->second));
    }
    MOTIONKB_RETURN_IF_ERROR(ValidateCharacter(characters[c], c));
  }
  for (size_t i = 0; i < sync.size(); ++i) MOTIONKB_RETURN_IF_ERROR(ValidateSync(*this, names, i));
  return Status::Ok();
}

}  // namespace motionkb
