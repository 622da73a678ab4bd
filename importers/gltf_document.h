#pragma once
// The glTF reader's parts (private to importers/; exposes tinygltf types). One Reader reads
// one skin's skeleton and the animations that animate it; its members are defined by concept:
//   gltf_model.cpp      the bytes to a tinygltf::Model (GLB container checks, file access)
//   gltf_accessors.cpp  accessor and buffer-view decoding, every index and range checked
//   gltf_skeleton.cpp   the node walk: hierarchy, the skin's joints, rest pose, end sites
//   gltf_animation.cpp  sampling the animations into clips
//   gltf_reader.cpp     Run, and the public entry points (one skin, or one per character)

#include <tiny_gltf.h>

#include <cstddef>
#include <glm/gtc/quaternion.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "base/status.h"
#include "importers/gltf_extras.h"
#include "importers/gltf_reader.h"

namespace motionkb::gltf_internal {

using tinygltf::Accessor;
using tinygltf::Model;

// x' = rotation * (scale * x) + translation, in double precision.
struct Similarity {
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 translation{0.0};
  double scale = 1.0;
};

struct LocalRest {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
  glm::dvec3 scale{1.0};
  bool given = false;  // the node states a translation, rotation or matrix
};

struct Track;            // an animation channel's keys (gltf_animation.cpp)
struct AnimationTracks;  // an animation's channels, read

// The parsed model of glTF bytes; errors name `label`. External URIs resolve inside
// `base_dir` only ("" refuses them all).
Status LoadModel(std::string_view bytes, const std::string& label, const std::string& base_dir,
                 Model& model);

class Reader {
 public:
  // `skin_index` >= 0 reads that skin whatever options.skin says, and only the animations
  // that animate it: those of other skins are left without a note, and a skin no animation
  // animates gives no clips rather than an error (ParseGltfCharacters reads every skin so).
  Reader(const Model& model, std::string_view label, std::string_view bytes,
         const GltfImportOptions& options, int skin_index = -1)
      : model_(model), label_(label), bytes_(bytes), options_(options), skin_index_(skin_index) {}

  Result<ImportedMotions> Run();
  // The animations Run made clips of, by index.
  const std::vector<int>& animations_read() const { return animations_read_; }

 private:
  Status Error(const std::string& message) const {
    return Status::InvalidArgument(label_ + ": " + message);
  }
  std::string NodeLabel(int node) const {
    const std::string& name = model_.nodes[node].name;
    return "node " + std::to_string(node) + (name.empty() ? "" : " ('" + name + "')");
  }

  Status ReadFloats(int index, int type, bool allow_normalized, const std::string& what,
                    std::vector<float>& out) const;
  Status ReadElements(int view, size_t byte_offset, size_t count, size_t element_size,
                      const std::string& what, const unsigned char** data, size_t* stride) const;
  Status BuildHierarchy();
  Status ChooseSeeds(std::vector<int>& seeds, int& skin);
  Status BuildJoints(const std::vector<int>& seeds, int skin);
  Result<LocalRest> NodeRest(int node) const;
  Status BuildRest(int skin);
  void BuildEndSites();
  // Animation `index` to a clip in `out` (or a note saying why none).
  Status ReadAnimation(int index, ImportedMotions& out);
  // The steps of ReadAnimation: the channels' tracks; one sampler's keys, checked, hashed as
  // stored and its rotations normalized; the tracks sampled at fps over the rest pose; the
  // clip's name, group, tags and source from the animation and its extras.
  Status ReadTracks(const tinygltf::Animation& animation, const std::string& label,
                    AnimationTracks& read) const;
  Status ReadTrack(const tinygltf::AnimationSampler& sampler, const std::string& sampler_label,
                   gltf_extras::MotionHasher& hasher, Track& track) const;
  Clip SampleTracks(const std::vector<Track>& tracks, double fps, double start, int frames) const;
  void NameClip(const tinygltf::Animation& animation, int index,
                const gltf_extras::ClipFacts& facts, const std::string& motion_hash, int frames,
                Clip& clip) const;

  const Model& model_;
  std::string label_;
  std::string_view bytes_;
  const GltfImportOptions& options_;
  const int skin_index_;
  std::vector<int> animations_read_;

  std::vector<int> parent_;                // [node]: parent node or -1
  std::vector<int> joint_nodes_;           // [joint]: node
  std::vector<int> joint_of_node_;         // [node]: joint or -1
  std::vector<bool> animated_;             // [node]: some channel targets it
  Similarity above_root_;                  // the root joint's ancestors, composed
  std::vector<glm::quat> rest_rotations_;  // [joint]: root's includes above_root_
  Skeleton skeleton_;
  std::vector<std::string> notes_;
};

}  // namespace motionkb::gltf_internal
