#include "exporters/gltf_writer.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>

#include "base/json_text.h"
#include "importers/gltf_extras.h"

namespace motionkb {
namespace {

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;

std::vector<double> Doubles(const glm::vec3& v) { return {v.x, v.y, v.z}; }

class Writer {
 public:
  explicit Writer(const GltfExportOptions& options) : options_(options) {
    model_.asset.version = "2.0";
    model_.asset.generator = "motionkb";
    model_.asset.extras = gltf_extras::AssetExtras();
    model_.buffers.emplace_back();
    model_.scenes.emplace_back();
    model_.defaultScene = 0;
  }

  void Reserve(size_t bytes) { data().reserve(bytes); }
  Status AddCharacter(const GltfCharacter& character);
  Status Serialize(std::string& out, std::string* external_buffer);

 private:
  std::vector<unsigned char>& data() { return model_.buffers[0].data; }

  int AddView(const void* bytes, size_t size, int target) {
    std::vector<unsigned char>& d = data();
    d.resize((d.size() + 3) & ~size_t{3}, 0);  // every view starts 4-byte aligned
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = d.size();
    view.byteLength = size;
    view.target = target;
    d.insert(d.end(), static_cast<const unsigned char*>(bytes),
             static_cast<const unsigned char*>(bytes) + size);
    model_.bufferViews.push_back(std::move(view));
    return static_cast<int>(model_.bufferViews.size()) - 1;
  }

  int AddAccessor(int view, int component_type, int type, size_t count,
                  std::vector<double> min = {}, std::vector<double> max = {}) {
    tinygltf::Accessor accessor;
    accessor.bufferView = view;
    accessor.byteOffset = 0;
    accessor.componentType = component_type;
    accessor.type = type;
    accessor.count = count;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    model_.accessors.push_back(std::move(accessor));
    return static_cast<int>(model_.accessors.size()) - 1;
  }

  int AddFloats(const std::vector<float>& values, int type, int components, int target = 0) {
    const int view = AddView(values.data(), values.size() * sizeof(float), target);
    return AddAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, type, values.size() / components);
  }

  int Material() {
    if (material_ < 0) {
      tinygltf::Material material;
      material.name = "motionkb body";
      material.pbrMetallicRoughness.baseColorFactor = {0.72, 0.74, 0.78, 1.0};
      material.pbrMetallicRoughness.metallicFactor = 0.0;
      material.pbrMetallicRoughness.roughnessFactor = 0.65;
      model_.materials.push_back(std::move(material));
      material_ = static_cast<int>(model_.materials.size()) - 1;
    }
    return material_;
  }

  int AddMesh(const BodyMesh& body, const std::string& name);
  void AddAnimation(const Skeleton& skeleton, const Clip& clip, const ClipAnalysis* analysis,
                    int first_joint_node);

  const GltfExportOptions& options_;
  tinygltf::Model model_;
  int material_ = -1;
  std::vector<float> scratch_;
};

int Writer::AddMesh(const BodyMesh& body, const std::string& name) {
  const size_t n = body.vertex_count();
  std::vector<float> floats(n * 3);
  std::vector<double> min(3, std::numeric_limits<double>::infinity());
  std::vector<double> max(3, -std::numeric_limits<double>::infinity());
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) {
      floats[v * 3 + a] = body.positions[v][a];
      min[a] = std::min<double>(min[a], body.positions[v][a]);
      max[a] = std::max<double>(max[a], body.positions[v][a]);
    }
  }
  tinygltf::Primitive primitive;
  primitive.mode = kTriangles;
  primitive.material = Material();
  int view = AddView(floats.data(), floats.size() * 4, kArrayBuffer);
  primitive.attributes["POSITION"] =
      AddAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, min, max);
  for (size_t v = 0; v < n; ++v) {
    for (int a = 0; a < 3; ++a) floats[v * 3 + a] = body.normals[v][a];
  }
  view = AddView(floats.data(), floats.size() * 4, kArrayBuffer);
  primitive.attributes["NORMAL"] =
      AddAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
  uint16_t most = 0;
  for (const auto& j : body.joints) most = std::max({most, j[0], j[1], j[2], j[3]});
  if (most < 256) {
    std::vector<uint8_t> joints(n * 4);
    for (size_t v = 0; v < n; ++v) {
      for (int k = 0; k < 4; ++k) joints[v * 4 + k] = static_cast<uint8_t>(body.joints[v][k]);
    }
    view = AddView(joints.data(), joints.size(), kArrayBuffer);
    primitive.attributes["JOINTS_0"] =
        AddAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, n);
  } else {
    view = AddView(body.joints.data(), n * 8, kArrayBuffer);
    primitive.attributes["JOINTS_0"] =
        AddAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, n);
  }
  view = AddView(body.weights.data(), n * sizeof(glm::vec4), kArrayBuffer);
  primitive.attributes["WEIGHTS_0"] =
      AddAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, n);
  if (n < 65535) {
    std::vector<uint16_t> indices(body.indices.begin(), body.indices.end());
    view = AddView(indices.data(), indices.size() * 2, kElementArrayBuffer);
    primitive.indices = AddAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                    TINYGLTF_TYPE_SCALAR, indices.size());
  } else {
    view = AddView(body.indices.data(), body.indices.size() * 4, kElementArrayBuffer);
    primitive.indices = AddAccessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                    TINYGLTF_TYPE_SCALAR, body.indices.size());
  }
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(std::move(primitive));
  model_.meshes.push_back(std::move(mesh));
  return static_cast<int>(model_.meshes.size()) - 1;
}

void Writer::AddAnimation(const Skeleton& skeleton, const Clip& clip, const ClipAnalysis* analysis,
                          int first_joint_node) {
  const int frames = clip.frame_count();
  const int joints = skeleton.joint_count();
  tinygltf::Animation animation;
  animation.name = clip.name;
  gltf_extras::MotionHasher hasher;

  std::vector<float> times(frames);
  for (int f = 0; f < frames; ++f) times[f] = static_cast<float>(f / clip.fps);
  const int view = AddView(times.data(), times.size() * 4, 0);
  const int input = AddAccessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, frames,
                                {times.front()}, {times.back()});
  const std::string interpolation =
      options_.interpolation == GltfInterpolation::kStep ? "STEP" : "LINEAR";
  auto add_channel = [&](const std::vector<float>& values, int type, int components, int joint,
                         const char* path) {
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = AddFloats(values, type, components);
    sampler.interpolation = interpolation;
    animation.samplers.push_back(std::move(sampler));
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = first_joint_node + joint;
    channel.target_path = path;
    animation.channels.push_back(std::move(channel));
    hasher.Add(times);
    hasher.Add(values);
  };

  std::vector<float>& values = scratch_;
  for (int j = 0; j < joints; ++j) {
    values.resize(static_cast<size_t>(frames) * 4);
    glm::quat previous(1.0f, 0.0f, 0.0f, 0.0f);
    for (int f = 0; f < frames; ++f) {
      glm::quat q = glm::normalize(clip.rotations[static_cast<size_t>(f) * joints + j]);
      // Keep consecutive keys in one hemisphere, for readers that interpolate componentwise.
      if (f > 0 && glm::dot(previous, q) < 0.0f) q = -q;
      previous = q;
      float* out = values.data() + static_cast<size_t>(f) * 4;
      out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
    }
    add_channel(values, TINYGLTF_TYPE_VEC4, 4, j, "rotation");
  }
  values.resize(static_cast<size_t>(frames) * 3);
  for (int f = 0; f < frames; ++f) {
    std::memcpy(values.data() + static_cast<size_t>(f) * 3, &clip.root_positions[f], 12);
  }
  add_channel(values, TINYGLTF_TYPE_VEC3, 3, 0, "translation");
  if (clip.has_translations()) {
    for (int j = 1; j < joints; ++j) {
      for (int f = 0; f < frames; ++f) {
        std::memcpy(values.data() + static_cast<size_t>(f) * 3,
                    &clip.translations[static_cast<size_t>(f) * joints + j], 12);
      }
      add_channel(values, TINYGLTF_TYPE_VEC3, 3, j, "translation");
    }
  }
  animation.extras = gltf_extras::AnimationExtras(clip, hasher.Finish(), analysis);
  model_.animations.push_back(std::move(animation));
}

Status Writer::AddCharacter(const GltfCharacter& character) {
  if (character.skeleton == nullptr)
    return Status::InvalidArgument("a glTF character has no skeleton");
  const Skeleton& skeleton = *character.skeleton;
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  for (const Clip* clip : character.clips) {
    if (clip == nullptr) return Status::InvalidArgument("a glTF character has a null clip");
    MOTIONKB_RETURN_IF_ERROR(clip->Validate(skeleton));
    if (clip->skeleton_id != skeleton.id) {
      return Status::InvalidArgument("clip '" + clip->name + "' animates skeleton " +
                                     std::to_string(clip->skeleton_id) + ", not " +
                                     std::to_string(skeleton.id));
    }
  }
  if (!character.analyses.empty() && character.analyses.size() != character.clips.size()) {
    return Status::InvalidArgument("skeleton '" + skeleton.name +
                                   "': " + std::to_string(character.analyses.size()) +
                                   " analyses for " + std::to_string(character.clips.size()) +
                                   " clips (give one per clip, or none)");
  }
  for (size_t c = 0; c < character.analyses.size(); ++c) {
    const ClipAnalysis* analysis = character.analyses[c];
    if (analysis != nullptr && analysis->frame_count != character.clips[c]->frame_count()) {
      return Status::InvalidArgument(
          "clip '" + character.clips[c]->name + "': its analysis covers " +
          std::to_string(analysis->frame_count) + " frames, the clip has " +
          std::to_string(character.clips[c]->frame_count()));
    }
  }
  if (character.body != nullptr) {
    Status valid = character.body->Validate(skeleton.joint_count());
    if (!valid.ok())
      return Status::InvalidArgument("skeleton '" + skeleton.name + "': " + valid.message());
  }
  const std::string name = character.name.empty() ? skeleton.name : character.name;
  const int joints = skeleton.joint_count();
  const int first = static_cast<int>(model_.nodes.size());
  model_.nodes.resize(first + joints);
  for (int j = 0; j < joints; ++j) {
    tinygltf::Node& node = model_.nodes[first + j];
    node.name = skeleton.joints[j].name;
    node.translation = Doubles(skeleton.joints[j].offset);
    node.extras = gltf_extras::JointExtras(skeleton, j);
    if (j > 0) model_.nodes[first + skeleton.joints[j].parent].children.push_back(first + j);
  }
  for (size_t s = 0; s < skeleton.end_sites.size(); ++s) {
    const EndSite& site = skeleton.end_sites[s];
    tinygltf::Node node;
    node.name = skeleton.joints[site.parent].name + "_end";
    node.translation = Doubles(site.offset);
    node.extras = gltf_extras::EndSiteExtras(static_cast<int>(s));
    model_.nodes.push_back(std::move(node));
    model_.nodes[first + site.parent].children.push_back(static_cast<int>(model_.nodes.size()) - 1);
  }
  model_.scenes[0].nodes.push_back(first);

  // The skin: inverse bind matrices of the rest pose (a translation per joint).
  const std::vector<glm::vec3> rest = RestPositions(skeleton);
  std::vector<float> matrices(static_cast<size_t>(joints) * 16, 0.0f);
  tinygltf::Skin skin;
  skin.name = name;
  skin.skeleton = first;
  for (int j = 0; j < joints; ++j) {
    float* m = matrices.data() + static_cast<size_t>(j) * 16;
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    m[12] = -rest[j].x, m[13] = -rest[j].y, m[14] = -rest[j].z;
    skin.joints.push_back(first + j);
  }
  skin.inverseBindMatrices = AddFloats(matrices, TINYGLTF_TYPE_MAT4, 16);
  model_.skins.push_back(std::move(skin));
  const int skin_index = static_cast<int>(model_.skins.size()) - 1;

  if (character.body != nullptr) {
    tinygltf::Node node;
    node.name = name + " body";
    node.mesh = AddMesh(*character.body, name + " body");
    node.skin = skin_index;
    model_.nodes.push_back(std::move(node));
    model_.scenes[0].nodes.push_back(static_cast<int>(model_.nodes.size()) - 1);
  }
  for (size_t c = 0; c < character.clips.size(); ++c) {
    AddAnimation(skeleton, *character.clips[c],
                 character.analyses.empty() ? nullptr : character.analyses[c], first);
  }
  return Status::Ok();
}

Status Writer::Serialize(std::string& out, std::string* external_buffer) {
  const bool binary = options_.container == GltfContainer::kGlb;
  const bool external = !binary && !options_.buffer_uri.empty();
  if (external && external_buffer == nullptr) {
    return Status::InvalidArgument("an external glTF buffer needs somewhere to put its bytes");
  }
  std::vector<unsigned char> moved;
  if (external) moved.swap(data());  // serialise without a data: URI, then name the file
  tinygltf::TinyGLTF writer;
  std::ostringstream stream;
  bool written = false;
  try {
    written = writer.WriteGltfSceneToStream(&model_, stream, /*prettyPrint=*/!binary, binary);
  } catch (const std::exception& e) {
    return Status::Internal(std::string("tinygltf failed to write: ") + e.what());
  }
  if (!written) return Status::Internal("tinygltf failed to write the glTF file");
  out = std::move(stream).str();
  if (external) {
    nlohmann::json document = nlohmann::json::parse(out, nullptr, false);
    if (document.is_discarded() || !document.contains("buffers")) {
      return Status::Internal("tinygltf wrote JSON motionkb cannot patch");
    }
    document["buffers"][0]["uri"] = options_.buffer_uri;
    document["buffers"][0]["byteLength"] = moved.size();
    out = JsonText(document, 2);
    external_buffer->assign(moved.begin(), moved.end());
  }
  return Status::Ok();
}

}  // namespace

std::string GltfFileUri(std::string_view file_name) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  out.reserve(file_name.size());
  for (const char c : file_name) {
    const auto byte = static_cast<unsigned char>(c);
    const bool unreserved = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') ||
                            (c >= '0' && c <= '9') || c == '-' || c == '.' || c == '_' || c == '~';
    if (unreserved) {
      out += c;
    } else {
      out += '%';
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    }
  }
  return out;
}

Status WriteGltf(std::span<const GltfCharacter> characters, const GltfExportOptions& options,
                 std::string& out, std::string* external_buffer) {
  if (characters.empty()) return Status::InvalidArgument("nothing to export: no characters");
  if (options.container == GltfContainer::kGlb && !options.buffer_uri.empty()) {
    return Status::InvalidArgument(
        "a .glb file holds its buffer; an external buffer URI is for .gltf");
  }
  Writer writer(options);
  // One allocation for the buffer: bytes of animation samples, skins and bodies, plus padding.
  size_t bytes = 0;
  for (const GltfCharacter& character : characters) {
    if (character.skeleton == nullptr) continue;
    const size_t joints = character.skeleton->joints.size();
    bytes += joints * 64 + 64;
    for (const Clip* clip : character.clips) {
      if (clip == nullptr) continue;
      const size_t frames = clip->root_positions.size();
      bytes += frames * (4 + joints * 16 + (clip->has_translations() ? joints : 1) * 12) +
               (2 * joints + 2) * 4;
    }
    if (character.body != nullptr) {
      bytes += character.body->vertex_count() * (12 + 12 + 8 + 16) +
               character.body->indices.size() * 4 + 32;
    }
  }
  writer.Reserve(bytes);
  for (const GltfCharacter& character : characters) {
    MOTIONKB_RETURN_IF_ERROR(writer.AddCharacter(character));
  }
  return writer.Serialize(out, external_buffer);
}

}  // namespace motionkb
