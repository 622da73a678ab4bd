// TEST-ONLY reference reader; see tests/assimp_reference.h for what Assimp does with BVH files.

#include "tests/support/assimp_reference.h"

#include <assimp/config.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <unordered_map>

namespace motionkb::testing {
namespace {

struct Node {
  const aiNode* node;
  int parent;               // index into the node list, -1 for the scene root
  const aiNodeAnim* track;  // nullptr for End Sites (and any node that is not a BVH joint)
};

// Depth-first, children in file order: the order of the joints in the BVH file.
void Flatten(const aiNode* node, int parent,
             const std::unordered_map<std::string, const aiNodeAnim*>& tracks,
             std::vector<Node>* nodes) {
  auto it = tracks.find(node->mName.C_Str());
  nodes->push_back({node, parent, it == tracks.end() ? nullptr : it->second});
  const int self = static_cast<int>(nodes->size()) - 1;
  for (unsigned i = 0; i < node->mNumChildren; ++i)
    Flatten(node->mChildren[i], self, tracks, nodes);
}

glm::dmat4 ToGlm(const aiMatrix4x4& m) {  // Assimp is row-major, glm column-major
  glm::dmat4 out;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[c][r] = m[r][c];
  return out;
}

// Key `frame` of a track, or key 0 of a constant track (one key: the joint's OFFSET). Fails if
// the keys are not one per frame with time = frame index, which is what Assimp 5.2 emits.
template <class Key>
const Key* KeyAt(const Key* keys, unsigned count, int frame) {
  if (count == 1) return &keys[0];
  if (static_cast<unsigned>(frame) >= count || keys[frame].mTime != frame) return nullptr;
  return &keys[frame];
}

}  // namespace

bool ReadAssimpWorldPositions(const std::string& path, int frame_step, AssimpWorldPositions* out,
                              std::string* error) {
  *out = {};
  if (frame_step <= 0) {
    *error = "frame_step must be positive";
    return false;
  }
  Assimp::Importer importer;
  // The BVH loader's only property; it just skips building a dummy skeleton mesh.
  importer.SetPropertyInteger(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, 1);
  // Flags 0: no post-processing, so hierarchy, axes and units stay as in the file.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    *error = "Assimp failed to read " + path + ": " + importer.GetErrorString();
    return false;
  }
  if (scene->mNumAnimations != 1) {
    *error = "expected exactly one animation in " + path;
    return false;
  }
  const aiAnimation& anim = *scene->mAnimations[0];

  std::unordered_map<std::string, const aiNodeAnim*> tracks;
  unsigned num_frames = 0;
  for (unsigned i = 0; i < anim.mNumChannels; ++i) {
    const aiNodeAnim* track = anim.mChannels[i];
    if (!tracks.emplace(track->mNodeName.C_Str(), track).second) {
      *error = std::string("duplicate joint name ") + track->mNodeName.C_Str();
      return false;
    }
    num_frames = std::max(num_frames, track->mNumRotationKeys);  // every joint: one key a frame
  }
  // mDuration is Frames - 1 in ticks (= frames). With "Frames: 0" it underflows to 2^32 - 1 and
  // Assimp's scene preprocessor pads every track with one rest-pose key: reject that.
  if (num_frames == 0 || anim.mDuration + 1 != num_frames) {
    *error = "animation of " + path + " has no frames or an unexpected key layout";
    return false;
  }

  std::vector<Node> nodes;
  Flatten(scene->mRootNode, -1, tracks, &nodes);
  for (const Node& n : nodes) {
    if (n.track != nullptr) out->joint_names.push_back(n.node->mName.C_Str());
  }
  if (out->joint_names.size() != tracks.size()) {
    *error = "some animation tracks name no node in the hierarchy";
    return false;
  }

  std::vector<glm::dmat4> world(nodes.size());
  for (unsigned frame = 0; frame < num_frames; frame += frame_step) {
    const int f = static_cast<int>(frame);
    out->frames.push_back(f);
    for (size_t i = 0; i < nodes.size(); ++i) {
      const Node& n = nodes[i];
      glm::dmat4 local;
      if (n.track == nullptr) {
        local = ToGlm(n.node->mTransformation);  // End Site: its OFFSET
      } else {
        const aiVectorKey* t = KeyAt(n.track->mPositionKeys, n.track->mNumPositionKeys, f);
        const aiQuatKey* r = KeyAt(n.track->mRotationKeys, n.track->mNumRotationKeys, f);
        if (t == nullptr || r == nullptr) {
          *error = "unexpected key layout for joint " + std::string(n.node->mName.C_Str());
          return false;
        }
        // local = T * R; the track replaces the node's static transform (no scale in BVH).
        local = glm::mat4_cast(glm::dquat(r->mValue.w, r->mValue.x, r->mValue.y, r->mValue.z));
        local[3] = glm::dvec4(t->mValue.x, t->mValue.y, t->mValue.z, 1.0);
      }
      world[i] = n.parent < 0 ? local : world[n.parent] * local;
      if (n.track != nullptr) out->positions.push_back(glm::vec3(world[i][3]));
    }
  }
  return true;
}

}  // namespace motionkb::testing
