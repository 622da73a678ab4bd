#include "tests/support/gltf_test_fixtures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>

#include "motion/euler.h"
#include "motion/forward_kinematics.h"
#include "tests/support/test_support.h"

namespace motionkb::testing {

namespace fs = std::filesystem;

ImportedMotion SyntheticClip(const std::string& name, int frames, double fps, bool translations) {
  ImportedMotion motion;
  Skeleton& s = motion.skeleton;
  s.name = "synthetic five";
  s.joints = {{"Hips", -1, {0.0f, 0.9f, 0.0f}, std::nullopt},
              {"Spine", 0, {0.0f, 0.2f, 0.01f}, std::nullopt},
              {"Head", 1, {0.0f, 0.35f, 0.0f}, std::nullopt},
              {"LeftLeg", 0, {0.1f, -0.05f, 0.0f}, std::nullopt},
              {"RightLeg", 0, {-0.1f, -0.05f, 0.0f}, std::nullopt}};
  s.joints[2].limits = JointLimits{EulerOrder::kZXY, {-0.5f, -0.4f, -0.3f}, {0.5f, 0.4f, 0.3f}};
  s.end_sites = {{2, {0.0f, 0.15f, 0.0f}}, {3, {0.0f, -0.85f, 0.05f}}, {4, {0.0f, -0.85f, 0.05f}}};
  s.unit_scale = 0.01f;
  Clip& c = motion.clip;
  c.name = name;
  c.group = "synthetic/walks";
  c.tags = {{"style", "brisk"}, {"take", "3"}, {"reviewed", ""}};
  c.description = "a synthetic walk, with \"quotes\" and a comma, for tests";
  c.source_file = name + ".bvh";
  c.content_hash = "xxh3-128:00112233445566778899aabbccddeeff";
  c.fps = fps;
  c.joint_count = 5;
  for (int f = 0; f < frames; ++f) {
    const float t = static_cast<float>(f / fps);
    c.root_positions.emplace_back(0.03f * std::sin(3.0f * t), 0.9f + 0.02f * std::sin(6.0f * t),
                                  1.3f * t);
    for (int j = 0; j < 5; ++j) {
      const float phase = 1.1f * static_cast<float>(j);
      c.rotations.push_back(QuatFromEuler(
          EulerOrder::kZXY, {0.5f * std::sin(2.0f * t + phase), 0.3f * std::sin(1.5f * t + phase),
                             0.4f * std::cos(2.5f * t + phase)}));
      // Every few frames a quaternion of the opposite sign: the same rotation.
      if ((f + j) % 7 == 3) c.rotations.back() = -c.rotations.back();
    }
    if (translations) {
      for (int j = 0; j < 5; ++j) {
        c.translations.push_back(
            j == 0 ? glm::vec3(0.0f) : s.joints[j].offset * (1.0f + 0.1f * std::sin(4.0f * t + j)));
      }
    }
  }
  return motion;
}

std::vector<glm::vec3> WorldPositions(const Skeleton& skeleton, const Clip& clip) {
  std::vector<JointTransform> world(static_cast<size_t>(clip.frame_count()) * clip.joint_count);
  EXPECT_TRUE(ComputeWorldPoses(skeleton, clip, world).ok());
  std::vector<glm::vec3> positions(world.size());
  for (size_t i = 0; i < world.size(); ++i) positions[i] = world[i].position;
  return positions;
}

double MaxWorldDistanceMm(const Skeleton& a_skeleton, const Clip& a, const Skeleton& b_skeleton,
                          const Clip& b) {
  EXPECT_EQ(a.frame_count(), b.frame_count());
  if (a.frame_count() != b.frame_count()) return std::numeric_limits<double>::infinity();
  const std::vector<glm::vec3> pa = WorldPositions(a_skeleton, a);
  const std::vector<glm::vec3> pb = WorldPositions(b_skeleton, b);
  double worst = 0.0;
  for (int j = 0; j < a_skeleton.joint_count(); ++j) {
    const int k = b_skeleton.FindJoint(a_skeleton.joints[j].name);
    EXPECT_GE(k, 0) << a_skeleton.joints[j].name;
    if (k < 0) return std::numeric_limits<double>::infinity();
    for (int f = 0; f < a.frame_count(); ++f) {
      const glm::vec3 d = pa[static_cast<size_t>(f) * a.joint_count + j] -
                          pb[static_cast<size_t>(f) * b.joint_count + k];
      worst = std::max(worst, 1000.0 * glm::length(d));
    }
  }
  return worst;
}

GltfBuilder::GltfBuilder() {
  json_ = {{"asset", {{"version", "2.0"}, {"generator", "motionkb test builder"}}},
           {"scene", 0},
           {"scenes", {{{"nodes", nlohmann::json::array()}}}},
           {"nodes", nlohmann::json::array()},
           {"accessors", nlohmann::json::array()},
           {"bufferViews", nlohmann::json::array()},
           {"animations", nlohmann::json::array()}};
}

int GltfBuilder::AddFloats(const std::vector<float>& values, const std::string& type,
                           bool with_min_max) {
  const int components = type == "SCALAR" ? 1 : type == "VEC3" ? 3 : type == "VEC4" ? 4 : 16;
  while (buffer_.size() % 4 != 0) buffer_.push_back(0);
  const size_t offset = buffer_.size();
  buffer_.resize(offset + values.size() * 4);
  std::memcpy(buffer_.data() + offset, values.data(), values.size() * 4);
  json_["bufferViews"].push_back(
      {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", values.size() * 4}});
  nlohmann::json accessor = {{"bufferView", json_["bufferViews"].size() - 1},
                             {"componentType", 5126},
                             {"count", values.size() / components},
                             {"type", type}};
  if (with_min_max) {
    float lo = values.front(), hi = values.front();
    for (float v : values) lo = std::min(lo, v), hi = std::max(hi, v);
    accessor["min"] = {lo};
    accessor["max"] = {hi};
  }
  json_["accessors"].push_back(accessor);
  return static_cast<int>(json_["accessors"].size()) - 1;
}

int GltfBuilder::AddNode(const std::string& name, std::vector<double> translation,
                         std::vector<int> children) {
  nlohmann::json node = {{"name", name}};
  if (!translation.empty()) node["translation"] = translation;
  if (!children.empty()) node["children"] = children;
  json_["nodes"].push_back(node);
  return static_cast<int>(json_["nodes"].size()) - 1;
}

void GltfBuilder::AddChannel(int node, const std::string& path, const std::vector<float>& times,
                             const std::vector<float>& values, const std::string& interpolation,
                             const std::string& animation_name, bool new_animation) {
  auto& animations = json_["animations"];
  if (animations.empty() || new_animation) {
    animations.push_back({{"name", animation_name},
                          {"samplers", nlohmann::json::array()},
                          {"channels", nlohmann::json::array()}});
  }
  auto& animation = animations.back();
  const int input = AddFloats(times, "SCALAR", true);
  const int output = AddFloats(values, path == "rotation" ? "VEC4" : "VEC3");
  animation["samplers"].push_back(
      {{"input", input}, {"output", output}, {"interpolation", interpolation}});
  animation["channels"].push_back({{"sampler", animation["samplers"].size() - 1},
                                   {"target", {{"node", node}, {"path", path}}}});
}

nlohmann::json GltfBuilder::Finished(bool embed) const {
  nlohmann::json out = json_;
  if (out["scenes"][0]["nodes"].empty()) {
    // Every node without a parent is a scene root.
    std::vector<bool> child(out["nodes"].size(), false);
    for (const auto& node : out["nodes"]) {
      if (node.contains("children")) {
        for (const auto& c : node["children"]) {
          if (c.is_number_integer() && c.get<int>() >= 0 && c.get<size_t>() < child.size()) {
            child[c.get<size_t>()] = true;
          }
        }
      }
    }
    for (size_t n = 0; n < child.size(); ++n) {
      if (!child[n]) out["scenes"][0]["nodes"].push_back(n);
    }
  }
  nlohmann::json buffer = {{"byteLength", buffer_.size()}};
  if (embed) {
    static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string text = "data:application/octet-stream;base64,";
    for (size_t i = 0; i < buffer_.size(); i += 3) {
      const uint32_t b = (buffer_[i] << 16) | (i + 1 < buffer_.size() ? buffer_[i + 1] << 8 : 0) |
                         (i + 2 < buffer_.size() ? buffer_[i + 2] : 0);
      text += kDigits[(b >> 18) & 63];
      text += kDigits[(b >> 12) & 63];
      text += i + 1 < buffer_.size() ? kDigits[(b >> 6) & 63] : '=';
      text += i + 2 < buffer_.size() ? kDigits[b & 63] : '=';
    }
    buffer["uri"] = text;
  }
  out["buffers"] = {buffer};
  if (out["animations"].empty()) out.erase("animations");
  return out;
}

std::string GltfBuilder::Gltf() const { return Finished(true).dump(1); }

std::string GltfBuilder::Glb() const {
  std::string json = Finished(false).dump();
  while (json.size() % 4 != 0) json += ' ';
  std::vector<uint8_t> bin = buffer_;
  while (bin.size() % 4 != 0) bin.push_back(0);
  auto u32 = [](std::string& out, uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  std::string out = "glTF";
  u32(out, 2);
  u32(out, static_cast<uint32_t>(12 + 8 + json.size() + 8 + bin.size()));
  u32(out, static_cast<uint32_t>(json.size()));
  u32(out, 0x4E4F534Au);
  out += json;
  u32(out, static_cast<uint32_t>(bin.size()));
  u32(out, 0x004E4942u);
  out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  return out;
}

}  // namespace motionkb::testing
