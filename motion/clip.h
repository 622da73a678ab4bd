#pragma once
// A clip: dense frames of one skeleton at a fixed frame rate.

#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>
#include <map>
#include <string>
#include <vector>

#include "base/status.h"
#include "motion/skeleton.h"

namespace motionkb {

struct Clip {
  int64_t id = 0;           // library record id; 0 until stored
  std::string name;         // unique within a library
  std::string group;        // group path, "" for the top level (see motion/group_path.h)
  int64_t skeleton_id = 0;  // the skeleton record these frames animate
  int joint_count = 0;      // joints per frame; equals the skeleton's
  double fps = 30.0;        // frames per second; time t is frame t * fps

  std::vector<glm::vec3> root_positions;  // [frame]: joint 0's translation in the world, metres
  std::vector<glm::quat> rotations;       // [frame * joint_count + joint]: local to the parent
  // [frame * joint_count + joint]: local translation from the parent, metres, for files that
  // animate joints other than the root. Empty when only the root moves; entries for joint 0
  // are unused (zero) because root_positions holds them.
  std::vector<glm::vec3> translations;

  std::map<std::string, std::string> tags;  // key=value; a bare key has an empty value
  std::string description;
  std::string source_file;   // file name the clip was imported from, without folders
  std::string content_hash;  // "xxh3-128:" + hex of the source file's bytes

  int frame_count() const { return static_cast<int>(root_positions.size()); }
  double duration_seconds() const { return frame_count() > 0 ? (frame_count() - 1) / fps : 0.0; }
  bool has_translations() const { return !translations.empty(); }
  // Local translation of `joint` at `frame`, whichever array holds it.
  glm::vec3 LocalTranslation(const Skeleton& skeleton, int frame, int joint) const;
  // Array sizes agree with frame and joint counts, every value finite, quaternions unit length.
  Status Validate(const Skeleton& skeleton) const;
};

// Metadata of a stored clip without its frames.
struct ClipInfo {
  int64_t id = 0;
  std::string name;
  std::string group;
  int64_t skeleton_id = 0;
  int joint_count = 0;
  int frame_count = 0;
  double fps = 30.0;
  bool has_translations = false;
  std::map<std::string, std::string> tags;
  std::string description;
  std::string source_file;
  std::string content_hash;
  int64_t frames_bytes = 0;  // size of the stored frames BLOB

  double duration_seconds() const { return frame_count > 0 ? (frame_count - 1) / fps : 0.0; }
};

}  // namespace motionkb
