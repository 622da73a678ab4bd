#include "app/scene_document.h"

#include <cmath>
#include <limits>
#include <utility>

#include "base/angles.h"
#include "base/file_bytes.h"
#include "base/json_document.h"

namespace motionkb {
namespace {

using nlohmann::json;

std::string Over(const std::string& what, size_t count, size_t limit) {
  return what + ": " + std::to_string(count) + " is above the limit of " + std::to_string(limit);
}

// The scene's fields; every error is "label: path: what" (base/json_document.h).
class SceneReader : public JsonFieldReader {
 public:
  SceneReader(std::string label, const SceneLimits& limits)
      : JsonFieldReader(std::move(label)), limits_(limits) {}

  Status ReadScene(const json& root, Scene* scene) const {
    const JsonPath top;
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(root, top, {"fps", "characters", "sync", "description"}, {"characters"}));
    if (root.contains("fps")) {
      MOTIONKB_RETURN_IF_ERROR(GetPositive(root["fps"], top.Field("fps"), &scene->fps));
    }
    if (root.contains("description")) {
      std::string ignored;
      MOTIONKB_RETURN_IF_ERROR(GetString(root["description"], top.Field("description"), &ignored));
    }
    const JsonPath characters_path = top.Field("characters");
    const json& characters = root["characters"];
    if (!characters.is_array()) return Expected(characters_path, "an array", characters);
    if (characters.size() > limits_.max_characters) {
      return Error(characters_path, Over("characters", characters.size(), limits_.max_characters));
    }
    size_t stretches = 0;
    for (const json& character : characters) {
      if (character.is_object() && character.contains("path") && character["path"].is_array()) {
        stretches += character["path"].size();
      }
    }
    if (stretches > limits_.max_stretches) {
      return Error(characters_path,
                   Over("stretches over every path", stretches, limits_.max_stretches));
    }
    scene->characters.resize(characters.size());
    for (size_t c = 0; c < characters.size(); ++c) {
      MOTIONKB_RETURN_IF_ERROR(
          ReadCharacter(characters[c], characters_path.At(c), &scene->characters[c]));
    }
    if (root.contains("sync")) {
      const JsonPath sync_path = top.Field("sync");
      const json& sync = root["sync"];
      if (!sync.is_array()) return Expected(sync_path, "an array", sync);
      if (sync.size() > limits_.max_sync) {
        return Error(sync_path, Over("sync constraints", sync.size(), limits_.max_sync));
      }
      for (size_t i = 0; i < sync.size(); ++i) {
        MOTIONKB_RETURN_IF_ERROR(ReadSync(sync[i], sync_path.At(i), scene));
      }
    }
    return Status::Ok();
  }

 private:
  // [x, z]: exactly two finite numbers.
  Status GetPoint(const json& value, const JsonPath& path, glm::dvec2* out) const {
    constexpr const char* kPoint = "[x, z] (two numbers, metres)";
    if (!value.is_array()) return Expected(path, kPoint, value);
    if (value.size() != 2) {
      return Error(path, std::string("expected ") + kPoint + ", found " +
                             std::to_string(value.size()) + " values");
    }
    for (size_t i = 0; i < 2; ++i) {
      if (!value[i].is_number()) {
        return Error(path, std::string("expected ") + kPoint + ", found " + JsonTypeName(value[i]) +
                               " at [" + std::to_string(i) + "]");
      }
      (*out)[static_cast<int>(i)] = value[i].get<double>();
      if (!std::isfinite((*out)[static_cast<int>(i)])) {
        return Error(path, std::string("expected ") + kPoint + ", found a number out of range");
      }
    }
    return Status::Ok();
  }

  Status GetInt(const json& value, const JsonPath& path, int* out) const {
    if (!value.is_number_integer()) {
      const bool whole =
          value.is_number_float() && std::trunc(value.get<double>()) == value.get<double>();
      if (!whole) return Expected(path, "a whole number", value);
    }
    const double number = value.get<double>();
    if (!(std::abs(number) <= std::numeric_limits<int>::max())) {
      return Error(path, NumberText(number) + " is out of range");
    }
    *out = static_cast<int>(number);
    return Status::Ok();
  }

  Status GetDegrees(const json& value, const JsonPath& path, double* radians) const {
    double degrees = 0.0;
    MOTIONKB_RETURN_IF_ERROR(GetDouble(value, path, &degrees));
    *radians = Radians(degrees);
    return Status::Ok();
  }

  // "motions": {"tags": {"key": "value" | null}}: every clip chosen carries the tags (null:
  // the key with any value).
  Status ReadMotions(const json& value, const JsonPath& path, std::vector<TagFilter>* tags) const {
    MOTIONKB_RETURN_IF_ERROR(CheckObject(value, path, {"tags"}, {}));
    if (!value.contains("tags")) return Status::Ok();
    const JsonPath tags_path = path.Field("tags");
    const json& object = value["tags"];
    if (!object.is_object()) return Expected(tags_path, "an object of \"key\": \"value\"", object);
    for (const auto& item : object.items()) {
      TagFilter tag;
      tag.key = item.key();
      if (tag.key.empty()) return Error(tags_path, "a tag needs a key");
      if (!item.value().is_null()) {
        std::string text;
        MOTIONKB_RETURN_IF_ERROR(GetString(item.value(), tags_path.Field(item.key()), &text));
        tag.value = std::move(text);
      }
      tags->push_back(std::move(tag));
    }
    return Status::Ok();
  }

  // A state as a plan reports it (app/plan_views.h CharacterStateJson).
  Status ReadState(const json& value, const JsonPath& path, CharacterState* state) const {
    MOTIONKB_RETURN_IF_ERROR(CheckObject(
        value, path,
        {"time", "position", "heading_deg", "velocity", "motion", "clip_id", "phase", "stretch"},
        {"time", "position", "heading_deg"}));
    MOTIONKB_RETURN_IF_ERROR(GetDouble(value["time"], path.Field("time"), &state->time));
    MOTIONKB_RETURN_IF_ERROR(GetPoint(value["position"], path.Field("position"), &state->position));
    MOTIONKB_RETURN_IF_ERROR(
        GetDegrees(value["heading_deg"], path.Field("heading_deg"), &state->heading));
    if (value.contains("velocity")) {
      MOTIONKB_RETURN_IF_ERROR(
          GetPoint(value["velocity"], path.Field("velocity"), &state->velocity));
    }
    if (value.contains("motion")) {
      MOTIONKB_RETURN_IF_ERROR(GetString(value["motion"], path.Field("motion"), &state->motion));
    }
    if (value.contains("clip_id")) {
      int id = 0;
      MOTIONKB_RETURN_IF_ERROR(GetInt(value["clip_id"], path.Field("clip_id"), &id));
      state->clip_id = id;
    }
    if (value.contains("phase")) {
      MOTIONKB_RETURN_IF_ERROR(GetDouble(value["phase"], path.Field("phase"), &state->phase));
    }
    if (value.contains("stretch")) {
      MOTIONKB_RETURN_IF_ERROR(GetInt(value["stretch"], path.Field("stretch"), &state->stretch));
    }
    return Status::Ok();
  }

  // {"position", "heading_deg", "time"} or {"state": a reported state}. Without a heading the
  // character faces its first point.
  Status ReadStart(const json& value, const JsonPath& path, SceneCharacter* character,
                   bool* heading_given) const {
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(value, path, {"position", "heading_deg", "time", "state"}, {}));
    if (value.contains("state")) {
      if (value.size() != 1) {
        return Error(path.Field("state"),
                     "give the state alone (it holds the position, heading and time)");
      }
      CharacterState state;
      MOTIONKB_RETURN_IF_ERROR(ReadState(value["state"], path.Field("state"), &state));
      character->start_position = state.position;
      character->start_heading = state.heading;
      character->start_time = state.time;
      character->from_state = std::move(state);
      *heading_given = true;
      return Status::Ok();
    }
    if (!value.contains("position")) {
      return Error(path.Field("position"), "missing (give position, or a reported state)");
    }
    MOTIONKB_RETURN_IF_ERROR(
        GetPoint(value["position"], path.Field("position"), &character->start_position));
    if (value.contains("heading_deg")) {
      MOTIONKB_RETURN_IF_ERROR(
          GetDegrees(value["heading_deg"], path.Field("heading_deg"), &character->start_heading));
      *heading_given = true;
    }
    if (value.contains("time")) {
      MOTIONKB_RETURN_IF_ERROR(
          GetDouble(value["time"], path.Field("time"), &character->start_time));
    }
    return Status::Ok();
  }

  Status ReadStretch(const json& value, const JsonPath& path, SceneStretch* stretch) const {
    MOTIONKB_RETURN_IF_ERROR(CheckObject(
        value, path, {"to", "motion", "speed", "arrive_at", "wait", "face_deg"}, {"to", "motion"}));
    MOTIONKB_RETURN_IF_ERROR(GetPoint(value["to"], path.Field("to"), &stretch->to));
    MOTIONKB_RETURN_IF_ERROR(GetString(value["motion"], path.Field("motion"), &stretch->motion));
    if (value.contains("speed")) {
      double speed = 0.0;
      MOTIONKB_RETURN_IF_ERROR(GetPositive(value["speed"], path.Field("speed"), &speed));
      stretch->speed = speed;
    }
    if (value.contains("arrive_at")) {
      double time = 0.0;
      MOTIONKB_RETURN_IF_ERROR(GetDouble(value["arrive_at"], path.Field("arrive_at"), &time));
      stretch->arrive_at = time;
    }
    if (value.contains("wait")) {
      MOTIONKB_RETURN_IF_ERROR(GetDouble(value["wait"], path.Field("wait"), &stretch->wait));
    }
    if (value.contains("face_deg")) {
      double face = 0.0;
      MOTIONKB_RETURN_IF_ERROR(GetDegrees(value["face_deg"], path.Field("face_deg"), &face));
      stretch->face = face;
    }
    return Status::Ok();
  }

  Status ReadCharacter(const json& value, const JsonPath& path, SceneCharacter* character) const {
    if (value.is_object() && value.contains("skeleton")) {
      return Error(path.Field("skeleton"),
                   "a character plays the library's own skeletons; retargeting a scene onto "
                   "another skeleton is issue 17 and is not built yet (leave it out)");
    }
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(value, path, {"name", "motions", "stand", "start", "path", "end", "priority"},
                    {"name", "start", "path"}));
    MOTIONKB_RETURN_IF_ERROR(GetString(value["name"], path.Field("name"), &character->name));
    if (value.contains("motions")) {
      MOTIONKB_RETURN_IF_ERROR(
          ReadMotions(value["motions"], path.Field("motions"), &character->tags));
    }
    if (value.contains("stand")) {
      std::string stand;
      MOTIONKB_RETURN_IF_ERROR(GetString(value["stand"], path.Field("stand"), &stand));
      character->stand = std::move(stand);
    }
    bool heading_given = false;
    MOTIONKB_RETURN_IF_ERROR(
        ReadStart(value["start"], path.Field("start"), character, &heading_given));
    const JsonPath path_path = path.Field("path");
    const json& stretches = value["path"];
    if (!stretches.is_array()) return Expected(path_path, "an array of stretches", stretches);
    character->path.resize(stretches.size());
    for (size_t s = 0; s < stretches.size(); ++s) {
      MOTIONKB_RETURN_IF_ERROR(ReadStretch(stretches[s], path_path.At(s), &character->path[s]));
    }
    if (!heading_given && !character->path.empty()) {
      const glm::dvec2 toward = character->path.front().to - character->start_position;
      // heading = atan2(x, z); a zero-length first stretch is Validate's to refuse.
      character->start_heading = std::atan2(toward.x, toward.y);
    }
    if (value.contains("end")) {
      std::string end;
      MOTIONKB_RETURN_IF_ERROR(GetString(value["end"], path.Field("end"), &end));
      if (end != "stop" && end != "continue") {
        return Error(path.Field("end"), "expected \"stop\" or \"continue\", found \"" + end + "\"");
      }
      character->end = end == "stop" ? SceneCharacter::End::kStop : SceneCharacter::End::kContinue;
    }
    if (value.contains("priority")) {
      MOTIONKB_RETURN_IF_ERROR(
          GetInt(value["priority"], path.Field("priority"), &character->priority));
    }
    return Status::Ok();
  }

  Status ReadWaypoint(const json& value, const JsonPath& path, WaypointRef* ref) const {
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(value, path, {"character", "waypoint"}, {"character", "waypoint"}));
    MOTIONKB_RETURN_IF_ERROR(
        GetString(value["character"], path.Field("character"), &ref->character));
    return GetInt(value["waypoint"], path.Field("waypoint"), &ref->waypoint);
  }

  Status ReadSync(const json& value, const JsonPath& path, Scene* scene) const {
    MOTIONKB_RETURN_IF_ERROR(
        CheckObject(value, path, {"arrive_together", "meet", "start_after"}, {}));
    if (value.size() != 1) {
      return Error(path, "expected exactly one of arrive_together, meet or start_after, found " +
                             std::to_string(value.size()));
    }
    if (value.contains("arrive_together")) {
      const JsonPath at = path.Field("arrive_together");
      const json& list = value["arrive_together"];
      if (!list.is_array()) return Expected(at, "an array of {character, waypoint}", list);
      ArriveTogether together;
      together.waypoints.resize(list.size());
      for (size_t w = 0; w < list.size(); ++w) {
        MOTIONKB_RETURN_IF_ERROR(ReadWaypoint(list[w], at.At(w), &together.waypoints[w]));
      }
      scene->sync.emplace_back(std::move(together));
    } else if (value.contains("meet")) {
      const JsonPath at = path.Field("meet");
      const json& object = value["meet"];
      MOTIONKB_RETURN_IF_ERROR(
          CheckObject(object, at, {"characters", "at", "distance"}, {"characters", "at"}));
      const JsonPath names_path = at.Field("characters");
      const json& names = object["characters"];
      if (!names.is_array() || names.size() != 2) {
        return Error(names_path, std::string("expected two character names, found ") +
                                     (names.is_array() ? std::to_string(names.size()) + " values"
                                                       : JsonTypeName(names)));
      }
      Meet meet;
      for (size_t k = 0; k < 2; ++k) {
        MOTIONKB_RETURN_IF_ERROR(GetString(names[k], names_path.At(k), &meet.characters[k]));
      }
      MOTIONKB_RETURN_IF_ERROR(GetPoint(object["at"], at.Field("at"), &meet.at));
      if (object.contains("distance")) {
        MOTIONKB_RETURN_IF_ERROR(
            GetPositive(object["distance"], at.Field("distance"), &meet.distance));
      }
      scene->sync.emplace_back(std::move(meet));
    } else {
      const JsonPath at = path.Field("start_after");
      const json& object = value["start_after"];
      MOTIONKB_RETURN_IF_ERROR(
          CheckObject(object, at, {"character", "after"}, {"character", "after"}));
      StartAfter after;
      MOTIONKB_RETURN_IF_ERROR(
          GetString(object["character"], at.Field("character"), &after.character));
      MOTIONKB_RETURN_IF_ERROR(ReadWaypoint(object["after"], at.Field("after"), &after.after));
      scene->sync.emplace_back(std::move(after));
    }
    return Status::Ok();
  }

  SceneLimits limits_;
};

}  // namespace

Result<Scene> SceneFromJson(const json& document, const std::string& label,
                            const SceneLimits& limits, std::string* bad_field) {
  const SceneReader reader(label, limits);
  Scene scene;
  Status read = reader.ReadScene(document, &scene);
  if (!read.ok()) {
    if (bad_field != nullptr) *bad_field = reader.error_field();
    return read;
  }
  Status valid = scene.Validate();
  if (!valid.ok()) {
    // Validate's messages begin with the field path ("characters[1].path[0].to: ...").
    if (bad_field != nullptr) {
      const size_t colon = valid.message().find(": ");
      *bad_field = colon == std::string::npos ? "" : valid.message().substr(0, colon);
    }
    return Status(valid.code(), label + ": " + valid.message());
  }
  return scene;
}

Result<Scene> ParseSceneDocument(std::string_view text, const std::string& label,
                                 const SceneLimits& limits) {
  if (text.size() > limits.max_bytes) {
    return Status::InvalidArgument(Over(label, text.size(), limits.max_bytes) + " bytes");
  }
  auto document = ParseJsonDocument(text, label);
  if (!document.ok()) return document.status();
  return SceneFromJson(*document, label, limits);
}

Result<Scene> ReadSceneFile(const std::string& path, const SceneLimits& limits) {
  auto bytes = ReadFileBytes(path, limits.max_bytes);
  if (!bytes.ok()) return bytes.status();
  return ParseSceneDocument(*bytes, path, limits);
}

}  // namespace motionkb
