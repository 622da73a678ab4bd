#pragma once
// The scene document (docs/scene.md, schema docs/scene.schema.json): JSON text -> Scene
// (query/scene.h). Every error is kInvalidArgument naming the field as the document spells it
// ("scene.json: characters[1].path[0].to: expected [x, z], found ..."), a syntax error its line
// and column ("scene.json:3:14: JSON syntax error: ..."); unknown fields are refused by name.
// After the JSON, Scene::Validate checks what is not about JSON (names, lengths, times,
// references), and its errors carry the same label.

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "base/status.h"
#include "query/scene.h"

namespace motionkb {

// How much work one document may ask for before any library is looked at; the errors name
// the limit. (Each character's frames are held to base/work_limits.h by the planner.)
struct SceneLimits {
  size_t max_bytes = 8u << 20;  // of the document's text
  // Of the scene: the crowd controller's cost grows with the square of the characters
  // (100 x 60 s on random paths takes seconds), and one request must not hold the service.
  size_t max_characters = 200;
  size_t max_stretches = 100'000;  // over every character's path (a dense polyline is many)
  size_t max_sync = 10'000;        // constraints
};

// A scene from its JSON text; `label` starts every message (the file name; "scene" for a
// request body).
Result<Scene> ParseSceneDocument(std::string_view text, const std::string& label,
                                 const SceneLimits& limits = {});

// A scene from an already parsed JSON value (a request's "scene" member). `bad_field`, when
// given, receives the field path of the error ("characters[1].path[0].to"), "" for the
// document itself.
Result<Scene> SceneFromJson(const nlohmann::json& document, const std::string& label,
                            const SceneLimits& limits = {}, std::string* bad_field = nullptr);

// The file's scene; its path is the label. kIoError when it cannot be read.
Result<Scene> ReadSceneFile(const std::string& path, const SceneLimits& limits = {});

}  // namespace motionkb
