#include "importers/gltf_reader.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <set>
#include <sstream>
#include <unordered_set>

#include "base/content_hash.h"
#include "base/file_bytes.h"
#include "importers/gltf_extras.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;
using tinygltf::Accessor;
using tinygltf::Model;

constexpr size_t kMaxNodes = 100'000;
constexpr size_t kMaxElements = 100'000'000;   // per accessor
constexpr size_t kMaxZeroFilled = 16'000'000;  // floats of an accessor without a buffer view
constexpr double kDefaultFps = 30.0;

// ----------------------------------------------------------------- file access for tinygltf

// External URIs resolve inside the glTF file's folder only.
struct FsContext {
  fs::path base;  // empty: refuse every external file
};

bool InsideBase(const std::string& path, const FsContext& context) {
  if (context.base.empty()) return false;
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(context.base, ec);
  if (ec) return false;
  const fs::path target = fs::weakly_canonical(fs::path(path), ec);
  if (ec) return false;
  const auto [base_end, target_it] =
      std::mismatch(base.begin(), base.end(), target.begin(), target.end());
  return base_end == base.end() && target_it != target.end();
}

bool FileExistsInBase(const std::string& path, void* user) {
  const auto& context = *static_cast<const FsContext*>(user);
  std::error_code ec;
  return InsideBase(path, context) && fs::is_regular_file(path, ec);
}

std::string KeepPath(const std::string& path, void*) { return path; }

bool ReadFileInBase(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                    void* user) {
  const auto& context = *static_cast<const FsContext*>(user);
  if (!InsideBase(path, context)) {
    if (err) *err += "'" + path + "' is outside the glTF file's folder\n";
    return false;
  }
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) {
    if (err) *err += bytes.status().message() + "\n";
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}

bool RefuseWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the glTF reader writes no files\n";
  return false;
}

// Images are not needed for motion: accept them without decoding.
bool SkipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;
}

uint32_t ReadU32(const char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;  // GLB is little endian, as are the machines motionkb builds for
}

// The GLB container's header and chunk table, checked before tinygltf sees the bytes.
std::string GlbHeaderProblem(std::string_view bytes) {
  if (bytes.size() < 12)
    return "GLB header is truncated (" + std::to_string(bytes.size()) + " bytes)";
  const uint32_t version = ReadU32(bytes.data() + 4);
  if (version != 2) return "GLB version " + std::to_string(version) + " (motionkb reads version 2)";
  const uint64_t length = ReadU32(bytes.data() + 8);
  if (length != bytes.size()) {
    return "GLB header says " + std::to_string(length) + " bytes but the file has " +
           std::to_string(bytes.size()) + (length > bytes.size() ? " (truncated)" : "");
  }
  if (bytes.size() < 20) return "GLB file has no JSON chunk";
  const uint64_t json_length = ReadU32(bytes.data() + 12);
  if (ReadU32(bytes.data() + 16) != 0x4E4F534Au) return "GLB's first chunk is not JSON";
  if (20 + json_length > bytes.size()) {
    return "GLB JSON chunk of " + std::to_string(json_length) +
           " bytes runs past the end of the file";
  }
  uint64_t at = 20 + json_length;
  if (at == bytes.size()) return "";
  if (at + 8 > bytes.size()) return "GLB chunk header after the JSON chunk is truncated";
  const uint64_t bin_length = ReadU32(bytes.data() + at);
  if (ReadU32(bytes.data() + at + 4) != 0x004E4942u) return "GLB's second chunk is not BIN";
  if (at + 8 + bin_length > bytes.size()) {
    return "GLB BIN chunk of " + std::to_string(bin_length) +
           " bytes runs past the end of the file";
  }
  return "";
}

std::string FirstLine(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  return text;
}

// ----------------------------------------------------------------- math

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

glm::dmat4 ToMatrix(const LocalRest& rest) {
  glm::dmat4 m = glm::dmat4(glm::mat3_cast(rest.rotation));
  for (int c = 0; c < 3; ++c) m[c] *= rest.scale[c];
  m[3] = glm::dvec4(rest.translation, 1.0);
  return m;
}

bool Finite(const glm::dvec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Splits an affine matrix into translation, rotation and per-axis scale; false when it is not
// affine, is singular or mirrors.
bool Decompose(const glm::dmat4& m, LocalRest* out) {
  if (std::abs(m[0][3]) > 1e-6 || std::abs(m[1][3]) > 1e-6 || std::abs(m[2][3]) > 1e-6 ||
      std::abs(m[3][3] - 1.0) > 1e-6) {
    return false;
  }
  glm::dmat3 basis(m);
  const double det = glm::determinant(basis);
  if (!(det > 1e-12)) return false;
  for (int c = 0; c < 3; ++c) {
    out->scale[c] = glm::length(basis[c]);
    basis[c] /= out->scale[c];
  }
  out->rotation = glm::normalize(glm::quat_cast(basis));
  out->translation = glm::dvec3(m[3]);
  return Finite(out->translation) && Finite(out->scale);
}

glm::quat QuatFromXyzw(const float* v) { return glm::quat(v[3], v[0], v[1], v[2]); }

// ----------------------------------------------------------------- the reader

enum class Path { kTranslation, kRotation };
enum class Interpolation { kStep, kLinear, kCubic };

struct Track {
  int joint = 0;
  Path path = Path::kRotation;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  std::vector<float> values;  // 3 or 4 per key; CUBICSPLINE: in-tangent, value, out-tangent
  int components = 4;
};

const char* TypeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return "SCALAR";
    case TINYGLTF_TYPE_VEC2:
      return "VEC2";
    case TINYGLTF_TYPE_VEC3:
      return "VEC3";
    case TINYGLTF_TYPE_VEC4:
      return "VEC4";
    case TINYGLTF_TYPE_MAT2:
      return "MAT2";
    case TINYGLTF_TYPE_MAT3:
      return "MAT3";
    case TINYGLTF_TYPE_MAT4:
      return "MAT4";
    default:
      return "an unknown type";
  }
}

std::string ComponentTypeName(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return "BYTE (5120)";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return "UNSIGNED_BYTE (5121)";
    case TINYGLTF_COMPONENT_TYPE_SHORT:
      return "SHORT (5122)";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return "UNSIGNED_SHORT (5123)";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      return "UNSIGNED_INT (5125)";
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return "FLOAT (5126)";
    default:
      return std::to_string(type);
  }
}

int ComponentSize(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int ComponentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

// One component at `p` as a float; integer types are normalised per the glTF rules.
float ComponentValue(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE:
      return std::max(static_cast<float>(static_cast<int8_t>(*p)) / 127.0f, -1.0f);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return static_cast<float>(*p) / 255.0f;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return std::max(static_cast<float>(v) / 32767.0f, -1.0f);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return static_cast<float>(v) / 65535.0f;
    }
    default:
      return 0.0f;
  }
}

uint32_t IndexValue(const unsigned char* p, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    default: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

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
  Status ReadAnimation(int index, ImportedMotions& out);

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

Status Reader::ReadElements(int view_index, size_t byte_offset, size_t count, size_t element_size,
                            const std::string& what, const unsigned char** data,
                            size_t* stride) const {
  if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size())) {
    return Error(what + " refers to buffer view " + std::to_string(view_index) +
                 ", but the file has " + std::to_string(model_.bufferViews.size()));
  }
  const tinygltf::BufferView& view = model_.bufferViews[view_index];
  const std::string view_label = "buffer view " + std::to_string(view_index);
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size())) {
    return Error(view_label + " refers to buffer " + std::to_string(view.buffer) +
                 ", but the file has " + std::to_string(model_.buffers.size()));
  }
  const std::vector<unsigned char>& buffer = model_.buffers[view.buffer].data;
  if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset) {
    return Error(view_label + " (bytes " + std::to_string(view.byteOffset) + " to " +
                 std::to_string(view.byteOffset + view.byteLength) +
                 ") runs past the end of buffer " + std::to_string(view.buffer) + " (" +
                 std::to_string(buffer.size()) + " bytes)");
  }
  if (view.byteStride != 0 && (view.byteStride < 4 || view.byteStride > 252)) {
    return Error(view_label + " has byteStride " + std::to_string(view.byteStride) +
                 " (glTF allows 4 to 252)");
  }
  *stride = view.byteStride != 0 ? view.byteStride : element_size;
  if (*stride < element_size) {
    return Error(what + ": " + view_label + "'s stride of " + std::to_string(*stride) +
                 " bytes is shorter than one element (" + std::to_string(element_size) + " bytes)");
  }
  // count <= kMaxElements and stride <= 252, so this cannot overflow.
  const uint64_t end = static_cast<uint64_t>(byte_offset) + (count - 1) * *stride + element_size;
  if (byte_offset > view.byteLength || end > view.byteLength) {
    return Error(what + " needs bytes " + std::to_string(byte_offset) + " to " +
                 std::to_string(end) + " of " + view_label + ", which has " +
                 std::to_string(view.byteLength));
  }
  *data = buffer.data() + view.byteOffset + byte_offset;
  return Status::Ok();
}

Status Reader::ReadFloats(int index, int type, bool allow_normalized, const std::string& what,
                          std::vector<float>& out) const {
  if (index < 0 || index >= static_cast<int>(model_.accessors.size())) {
    return Error(what + " refers to accessor " + std::to_string(index) + ", but the file has " +
                 std::to_string(model_.accessors.size()) + " accessors");
  }
  const Accessor& accessor = model_.accessors[index];
  const std::string label = "accessor " + std::to_string(index) + " (" + what + ")";
  if (accessor.type != type) {
    return Error(label + " is " + TypeName(accessor.type) + ", expected " + TypeName(type));
  }
  const int component_type = accessor.componentType;
  const bool is_float = component_type == TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool normalized_int = allow_normalized && accessor.normalized &&
                              component_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT &&
                              ComponentSize(component_type) > 0;
  if (!is_float && !normalized_int) {
    return Error(
        label + " has component type " + ComponentTypeName(component_type) +
        (accessor.normalized ? " (normalized)" : "") + ", expected FLOAT" +
        (allow_normalized ? " or a normalized BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT" : ""));
  }
  if (accessor.count == 0) return Error(label + " has no elements");
  if (accessor.count > kMaxElements) {
    return Error(label + " has " + std::to_string(accessor.count) +
                 " elements (motionkb reads at most " + std::to_string(kMaxElements) + ")");
  }
  const int components = ComponentCount(type);
  const int component_size = ComponentSize(component_type);
  const size_t element_size = static_cast<size_t>(components) * component_size;
  if (accessor.bufferView >= 0) {
    const unsigned char* data = nullptr;
    size_t stride = 0;
    // Bounds first: the values then fit in the file, so the allocation is bounded by its size.
    MOTIONKB_RETURN_IF_ERROR(ReadElements(accessor.bufferView, accessor.byteOffset, accessor.count,
                                          element_size, label, &data, &stride));
    out.assign(accessor.count * components, 0.0f);
    for (size_t e = 0; e < accessor.count; ++e) {
      const unsigned char* element = data + e * stride;
      for (int c = 0; c < components; ++c) {
        out[e * components + c] = ComponentValue(element + c * component_size, component_type);
      }
    }
  } else if (!accessor.sparse.isSparse) {
    return Error(label + " has neither a buffer view nor sparse values");
  } else if (accessor.count * components > kMaxZeroFilled) {
    return Error(label + " has " + std::to_string(accessor.count) +
                 " elements that are mostly implicit zeros (motionkb reads at most " +
                 std::to_string(kMaxZeroFilled / components) + " without a buffer view)");
  } else {
    out.assign(accessor.count * components, 0.0f);
  }
  if (accessor.sparse.isSparse) {
    const auto& sparse = accessor.sparse;
    if (sparse.count < 1 || static_cast<size_t>(sparse.count) > accessor.count) {
      return Error(label + " has " + std::to_string(sparse.count) + " sparse values for " +
                   std::to_string(accessor.count) + " elements");
    }
    const int index_type = sparse.indices.componentType;
    if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
      return Error(label + " has sparse indices of component type " +
                   ComponentTypeName(index_type));
    }
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
      return Error(label + " has a negative sparse byteOffset");
    }
    const unsigned char* indices = nullptr;
    const unsigned char* values = nullptr;
    size_t index_stride = 0, value_stride = 0;
    const size_t index_size = static_cast<size_t>(ComponentSize(index_type));
    MOTIONKB_RETURN_IF_ERROR(ReadElements(sparse.indices.bufferView,
                                          static_cast<size_t>(sparse.indices.byteOffset),
                                          static_cast<size_t>(sparse.count), index_size,
                                          label + " sparse indices", &indices, &index_stride));
    MOTIONKB_RETURN_IF_ERROR(ReadElements(sparse.values.bufferView,
                                          static_cast<size_t>(sparse.values.byteOffset),
                                          static_cast<size_t>(sparse.count), element_size,
                                          label + " sparse values", &values, &value_stride));
    int64_t previous = -1;
    for (int s = 0; s < sparse.count; ++s) {
      // Sparse data is tightly packed: the views' strides do not apply.
      const uint32_t target = IndexValue(indices + s * index_size, index_type);
      if (target >= accessor.count || static_cast<int64_t>(target) <= previous) {
        return Error(label + " sparse index " + std::to_string(s) + " is " +
                     std::to_string(target) + "; indices must increase and stay below " +
                     std::to_string(accessor.count));
      }
      previous = target;
      for (int c = 0; c < components; ++c) {
        out[target * components + c] =
            ComponentValue(values + s * element_size + c * component_size, component_type);
      }
    }
  }
  for (size_t i = 0; i < out.size(); ++i) {
    if (!std::isfinite(out[i])) {
      return Error(label + " holds " + (std::isnan(out[i]) ? "NaN" : "an infinite value") +
                   " at element " + std::to_string(i / components));
    }
  }
  return Status::Ok();
}

Status Reader::BuildHierarchy() {
  const int nodes = static_cast<int>(model_.nodes.size());
  parent_.assign(nodes, -1);
  for (int n = 0; n < nodes; ++n) {
    for (int child : model_.nodes[n].children) {
      if (child < 0 || child >= nodes) {
        return Error(NodeLabel(n) + " lists child " + std::to_string(child) +
                     ", but the file has " + std::to_string(nodes) + " nodes");
      }
      if (child == n) return Error("cyclic hierarchy: " + NodeLabel(n) + " is its own child");
      if (parent_[child] != -1) {
        return Error(NodeLabel(child) + " has two parents, " + NodeLabel(parent_[child]) + " and " +
                     NodeLabel(n) + (parent_[child] == n ? " (listed twice)" : ""));
      }
      parent_[child] = n;
    }
  }
  for (int n = 0; n < nodes; ++n) {
    int steps = 0;
    for (int up = parent_[n]; up != -1; up = parent_[up]) {
      if (up == n || ++steps > nodes) {
        return Error("cyclic hierarchy: " + NodeLabel(n) + " is its own ancestor");
      }
    }
  }
  return Status::Ok();
}

Status Reader::ChooseSeeds(std::vector<int>& seeds, int& skin) {
  const int nodes = static_cast<int>(model_.nodes.size());
  animated_.assign(nodes, false);
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    const auto& animation = model_.animations[a];
    for (size_t c = 0; c < animation.channels.size(); ++c) {
      const int target = animation.channels[c].target_node;
      if (target == -1) continue;  // a target defined by an extension
      if (target < 0 || target >= nodes) {
        return Error("animation " + std::to_string(a) + " channel " + std::to_string(c) +
                     " targets node " + std::to_string(target) + ", but the file has " +
                     std::to_string(nodes) + " nodes");
      }
      const std::string& path = animation.channels[c].target_path;
      if (path == "translation" || path == "rotation" || path == "scale") animated_[target] = true;
    }
  }
  skin = -1;
  if (!model_.skins.empty()) {
    if (skin_index_ >= 0) {
      skin = skin_index_;
    } else if (options_.skin.empty()) {
      skin = 0;
      if (model_.skins.size() > 1) {
        std::string names;
        for (size_t s = 0; s < model_.skins.size(); ++s) {
          names += (s ? ", '" : "'") + model_.skins[s].name + "'";
        }
        notes_.push_back("the file has " + std::to_string(model_.skins.size()) + " skins (" +
                         names + "); imported the first, '" + model_.skins[0].name +
                         "' (choose another by name)");
      }
    } else {
      for (size_t s = 0; s < model_.skins.size() && skin < 0; ++s) {
        if (model_.skins[s].name == options_.skin) skin = static_cast<int>(s);
      }
      if (skin < 0) {
        std::string names;
        for (size_t s = 0; s < model_.skins.size(); ++s) {
          names += (s ? ", '" : "'") + model_.skins[s].name + "'";
        }
        return Error("no skin is named '" + options_.skin + "' (the file has " + names + ")");
      }
    }
    const tinygltf::Skin& chosen = model_.skins[skin];
    const std::string skin_label = "skin " + std::to_string(skin) + " ('" + chosen.name + "')";
    if (chosen.joints.empty()) return Error(skin_label + " has no joints");
    std::unordered_set<int> seen;
    for (int node : chosen.joints) {
      if (node < 0 || node >= nodes) {
        return Error(skin_label + " lists joint node " + std::to_string(node) +
                     ", but the file has " + std::to_string(nodes) + " nodes");
      }
      if (!seen.insert(node).second)
        return Error(skin_label + " lists " + NodeLabel(node) + " twice");
    }
    seeds = chosen.joints;
    return Status::Ok();
  }
  for (int n = 0; n < nodes; ++n) {
    if (animated_[n]) seeds.push_back(n);
  }
  if (seeds.empty()) {
    return Error("the file has no skin and no animated nodes: there is no skeleton to import");
  }
  // Without a skin, one animated hierarchy: the one holding the first animated node.
  auto top = [&](int n) {
    while (parent_[n] != -1) n = parent_[n];
    return n;
  };
  const int first_top = top(seeds.front());
  std::vector<int> kept;
  std::set<int> other_tops;
  for (int n : seeds) {
    if (top(n) == first_top) {
      kept.push_back(n);
    } else {
      other_tops.insert(top(n));
    }
  }
  if (!other_tops.empty()) {
    notes_.push_back("the file has no skin and its animated nodes form " +
                     std::to_string(other_tops.size() + 1) +
                     " separate hierarchies; imported the "
                     "one under " +
                     NodeLabel(first_top));
  }
  seeds = std::move(kept);
  return Status::Ok();
}

Status Reader::BuildJoints(const std::vector<int>& seeds, int skin) {
  auto is_ancestor_or_self = [&](int ancestor, int n) {
    for (; n != -1; n = parent_[n]) {
      if (n == ancestor) return true;
    }
    return false;
  };
  int root = seeds.front();
  for (int s : seeds) {
    while (root != -1 && !is_ancestor_or_self(root, s)) root = parent_[root];
    if (root == -1) {
      return Error(skin >= 0 ? "the joints of skin " + std::to_string(skin) + " ('" +
                                   model_.skins[skin].name + "') have no common root node"
                             : "the animated nodes have no common root node");
    }
  }
  // The joints: the seeds and every node between a seed and the common root.
  const int nodes = static_cast<int>(model_.nodes.size());
  std::vector<bool> in_skeleton(nodes, false);
  for (int s : seeds) {
    for (int n = s; n != -1; n = parent_[n]) {
      if (in_skeleton[n]) break;
      in_skeleton[n] = true;
      if (n == root) break;
    }
  }
  joint_of_node_.assign(nodes, -1);
  // Keep the skin's order when it is the whole joint set and lists parents first (motionkb's
  // own files do), so that a round trip keeps joint indices; else depth-first from the root.
  bool skin_order = skin >= 0 && seeds.front() == root;
  if (skin_order) {
    size_t count = std::count(in_skeleton.begin(), in_skeleton.end(), true);
    skin_order = count == seeds.size();
    for (size_t i = 0; skin_order && i < seeds.size(); ++i) {
      if (i > 0 && joint_of_node_[parent_[seeds[i]]] < 0) skin_order = false;
      joint_of_node_[seeds[i]] = static_cast<int>(i);
    }
    if (skin_order) joint_nodes_ = seeds;
  }
  if (!skin_order) {
    joint_of_node_.assign(nodes, -1);
    joint_nodes_.clear();
    std::vector<int> stack = {root};
    while (!stack.empty()) {
      const int n = stack.back();
      stack.pop_back();
      joint_of_node_[n] = static_cast<int>(joint_nodes_.size());
      joint_nodes_.push_back(n);
      const auto& children = model_.nodes[n].children;
      for (auto it = children.rbegin(); it != children.rend(); ++it) {
        if (in_skeleton[*it]) stack.push_back(*it);
      }
    }
  }
  // Names: the node's, made unique.
  std::unordered_set<std::string> names;
  if (Status s = options_.limits.CheckJoints(static_cast<int64_t>(joint_nodes_.size()), "skin");
      !s.ok()) {
    return Error(s.message());
  }
  skeleton_.joints.resize(joint_nodes_.size());
  for (size_t j = 0; j < joint_nodes_.size(); ++j) {
    const int n = joint_nodes_[j];
    std::string name = model_.nodes[n].name;
    if (name.empty()) name = "node_" + std::to_string(n);
    if (names.count(name)) {
      const std::string renamed = name + "_" + std::to_string(n);
      notes_.push_back("joint name '" + name + "' occurs twice; " + NodeLabel(n) + " became '" +
                       renamed + "'");
      name = renamed;
    }
    names.insert(name);
    skeleton_.joints[j].name = name;
    skeleton_.joints[j].parent = j == 0 ? -1 : joint_of_node_[parent_[n]];
    skeleton_.joints[j].limits = gltf_extras::ReadJointLimits(model_.nodes[n].extras);
  }
  return Status::Ok();
}

Result<LocalRest> Reader::NodeRest(int n) const {
  const tinygltf::Node& node = model_.nodes[n];
  LocalRest rest;
  auto finite = [](const std::vector<double>& values) {
    return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  };
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16 || !finite(node.matrix)) {
      return Error(NodeLabel(n) + " has a matrix that is not 16 finite numbers");
    }
    glm::dmat4 m;
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = node.matrix[i];
    if (!Decompose(m, &rest)) {
      return Error(NodeLabel(n) +
                   " has a matrix that is not an invertible, unmirrored "
                   "translation, rotation and scale");
    }
    rest.given = true;
    return rest;
  }
  if (!node.translation.empty()) {
    if (node.translation.size() != 3 || !finite(node.translation)) {
      return Error(NodeLabel(n) + " has a translation that is not 3 finite numbers");
    }
    rest.translation = {node.translation[0], node.translation[1], node.translation[2]};
    rest.given = true;
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4 || !finite(node.rotation)) {
      return Error(NodeLabel(n) + " has a rotation that is not 4 finite numbers");
    }
    const glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    if (glm::length(q) < 1e-6) return Error(NodeLabel(n) + " has a zero rotation quaternion");
    rest.rotation = glm::normalize(q);
    rest.given = true;
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3 || !finite(node.scale)) {
      return Error(NodeLabel(n) + " has a scale that is not 3 finite numbers");
    }
    rest.scale = {node.scale[0], node.scale[1], node.scale[2]};
  }
  return rest;
}

Status Reader::BuildRest(int skin) {
  const int joints = static_cast<int>(joint_nodes_.size());
  std::vector<LocalRest> local(joints);
  bool any_given = false;
  for (int j = 0; j < joints; ++j) {
    auto rest = NodeRest(joint_nodes_[j]);
    if (!rest.ok()) return rest.status();
    local[j] = *rest;
    any_given = any_given || rest->given;
  }
  // The root joint's ancestors: a fixed similarity applied to the root's motion.
  glm::dmat4 above(1.0);
  for (int n = parent_[joint_nodes_[0]]; n != -1; n = parent_[n]) {
    auto rest = NodeRest(n);
    if (!rest.ok()) return rest.status();
    above = ToMatrix(*rest) * above;
    if (animated_[n]) {
      notes_.push_back(NodeLabel(n) + " above the skeleton is animated; that animation is ignored");
    }
  }
  LocalRest above_parts;
  if (!Decompose(above, &above_parts)) {
    return Error("the nodes above the root joint " + NodeLabel(joint_nodes_[0]) +
                 " do not compose to an invertible, unmirrored transform");
  }
  const double mean_scale = (above_parts.scale.x + above_parts.scale.y + above_parts.scale.z) / 3.0;
  if (std::abs(above_parts.scale.x - mean_scale) > 1e-6 * mean_scale ||
      std::abs(above_parts.scale.y - mean_scale) > 1e-6 * mean_scale ||
      std::abs(above_parts.scale.z - mean_scale) > 1e-6 * mean_scale) {
    notes_.push_back("the nodes above the root joint scale unevenly; their mean scale " +
                     std::to_string(mean_scale) + " is used");
  }
  above_root_ = {above_parts.rotation, above_parts.translation, mean_scale};

  // Inverse bind matrices: checked, and the rest pose when no joint node states one.
  if (skin >= 0 && model_.skins[skin].inverseBindMatrices >= 0) {
    const tinygltf::Skin& chosen = model_.skins[skin];
    const std::string what =
        "skin " + std::to_string(skin) + " ('" + chosen.name + "') inverse bind matrices";
    std::vector<float> values;
    MOTIONKB_RETURN_IF_ERROR(
        ReadFloats(chosen.inverseBindMatrices, TINYGLTF_TYPE_MAT4, false, what, values));
    if (values.size() < chosen.joints.size() * 16) {
      return Error(what + ": " + std::to_string(values.size() / 16) + " matrices for " +
                   std::to_string(chosen.joints.size()) + " joints");
    }
    std::vector<glm::dmat4> bind_world(joints);
    std::vector<bool> has_bind(joints, false);
    for (size_t i = 0; i < chosen.joints.size(); ++i) {
      glm::dmat4 m;
      for (int k = 0; k < 16; ++k) m[k / 4][k % 4] = values[i * 16 + k];
      LocalRest check;
      if (!Decompose(m, &check)) {
        return Error(what + ": matrix " + std::to_string(i) + " (joint " +
                     NodeLabel(chosen.joints[i]) + ") is not an invertible affine transform");
      }
      const int j = joint_of_node_[chosen.joints[i]];
      bind_world[j] = glm::inverse(m);
      has_bind[j] = true;
    }
    const bool all_bound = std::all_of(has_bind.begin(), has_bind.end(), [](bool b) { return b; });
    if (!any_given && all_bound) {
      for (int j = 0; j < joints; ++j) {
        const glm::dmat4 m =
            j == 0 ? bind_world[0]
                   : glm::inverse(bind_world[skeleton_.joints[j].parent]) * bind_world[j];
        if (!Decompose(m, &local[j])) {
          return Error(what + " give joint '" + skeleton_.joints[j].name +
                       "' a rest transform that is not a rotation and translation");
        }
      }
      notes_.emplace_back(
          "no joint node states a rest transform; the rest pose comes from the "
          "inverse bind matrices");
    } else if (all_bound) {
      // Consistency: the bind pose may differ from the node rest pose, but say so.
      std::vector<glm::dmat4> world(joints);
      double worst = 0.0;
      int worst_joint = 0;
      for (int j = 0; j < joints; ++j) {
        world[j] =
            j == 0 ? ToMatrix(local[0]) : world[skeleton_.joints[j].parent] * ToMatrix(local[j]);
        const double d = glm::length(glm::dvec3(world[j][3]) - glm::dvec3(bind_world[j][3]));
        if (d > worst) {
          worst = d;
          worst_joint = j;
        }
      }
      if (worst > 1e-3) {
        char text[64];
        std::snprintf(text, sizeof text, "%.1f mm", worst * 1000.0);
        notes_.push_back("the inverse bind matrices put joint '" +
                         skeleton_.joints[worst_joint].name + "' " + text +
                         " from its node rest position; the nodes' rest pose is used");
      }
    }
  }

  rest_rotations_.resize(joints);
  std::vector<std::string> scaled;
  for (int j = 0; j < joints; ++j) {
    const LocalRest& rest = local[j];
    if (glm::length(rest.scale - glm::dvec3(1.0)) > 1e-6)
      scaled.push_back(skeleton_.joints[j].name);
    if (j == 0) {
      skeleton_.joints[0].offset = glm::vec3(
          above_root_.rotation * (above_root_.scale * rest.translation) + above_root_.translation);
      rest_rotations_[0] = glm::quat(glm::normalize(above_root_.rotation * rest.rotation));
    } else {
      skeleton_.joints[j].offset = glm::vec3(above_root_.scale * rest.translation);
      rest_rotations_[j] = glm::quat(rest.rotation);
    }
  }
  if (!scaled.empty()) {
    notes_.push_back("rest scale on " + std::to_string(scaled.size()) +
                     " joint(s) ignored (first: '" + scaled.front() + "')");
  }
  return Status::Ok();
}

void Reader::BuildEndSites() {
  struct Found {
    int order;  // the extras' end-site index, or a large number plus discovery order
    EndSite site;
  };
  std::vector<Found> found;
  for (size_t j = 0; j < joint_nodes_.size(); ++j) {
    for (int child : model_.nodes[joint_nodes_[j]].children) {
      const tinygltf::Node& node = model_.nodes[child];
      if (joint_of_node_[child] >= 0 || !node.children.empty() || node.mesh >= 0 ||
          node.camera >= 0 || node.skin >= 0 || animated_[child]) {
        continue;
      }
      auto rest = NodeRest(child);
      if (!rest.ok()) continue;  // not a point motionkb can place; leave it out
      const auto index = gltf_extras::ReadEndSiteIndex(node.extras);
      found.push_back({index ? *index : 1'000'000'000 + static_cast<int>(found.size()),
                       {static_cast<int>(j), glm::vec3(above_root_.scale * rest->translation)}});
    }
  }
  std::stable_sort(found.begin(), found.end(),
                   [](const Found& a, const Found& b) { return a.order < b.order; });
  for (const Found& f : found) skeleton_.end_sites.push_back(f.site);
}

// Sampler evaluation at time t; `cursor` only moves forward, so a clip is one pass per track.
void Evaluate(const Track& track, double t, size_t& cursor, float* out) {
  const size_t keys = track.times.size();
  const int c = track.components;
  const bool cubic = track.interpolation == Interpolation::kCubic;
  auto value = [&](size_t k) { return track.values.data() + (cubic ? 3 * k + 1 : k) * c; };
  // A key within a float's rounding of t counts as reached: frame times written as float32
  // must select their own key, not the one before.
  const double tolerance = 1e-6 * std::max(1.0, std::abs(t));
  while (cursor + 1 < keys && track.times[cursor + 1] <= t + tolerance) ++cursor;
  if (cursor + 1 == keys || t <= track.times[cursor] + tolerance ||
      track.interpolation == Interpolation::kStep) {
    std::memcpy(out, value(cursor), sizeof(float) * c);
    return;
  }
  const double t0 = track.times[cursor], t1 = track.times[cursor + 1];
  const double dt = t1 - t0;
  const float u = static_cast<float>(std::clamp((t - t0) / dt, 0.0, 1.0));
  const float* a = value(cursor);
  const float* b = value(cursor + 1);
  if (track.interpolation == Interpolation::kLinear) {
    if (c == 4) {
      const glm::quat q = glm::slerp(QuatFromXyzw(a), QuatFromXyzw(b), u);
      out[0] = q.x, out[1] = q.y, out[2] = q.z, out[3] = q.w;
    } else {
      for (int i = 0; i < c; ++i) out[i] = a[i] + (b[i] - a[i]) * u;
    }
    return;
  }
  // CUBICSPLINE (glTF 2.0, Appendix C): Hermite between v_k and v_k+1 with the out-tangent of
  // k and the in-tangent of k+1, both scaled by the key interval.
  const float* out_tangent = track.values.data() + (3 * cursor + 2) * c;
  const float* in_tangent = track.values.data() + (3 * (cursor + 1)) * c;
  const float s = u, s2 = s * s, s3 = s2 * s;
  const float h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
              h11 = s3 - s2;
  const float d = static_cast<float>(dt);
  for (int i = 0; i < c; ++i) {
    out[i] = h00 * a[i] + h10 * d * out_tangent[i] + h01 * b[i] + h11 * d * in_tangent[i];
  }
  if (c == 4) {
    const float norm =
        std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2] + out[3] * out[3]);
    if (norm > 1e-12f) {
      for (int i = 0; i < 4; ++i) out[i] /= norm;
    } else {
      std::memcpy(out, a, sizeof(float) * 4);
    }
  }
}

Status Reader::ReadAnimation(int index, ImportedMotions& out) {
  const tinygltf::Animation& animation = model_.animations[index];
  const std::string label = "animation " + std::to_string(index) +
                            (animation.name.empty() ? "" : " ('" + animation.name + "')");
  std::vector<Track> tracks;
  std::set<std::pair<int, int>> targets;
  std::vector<std::string> scaled;
  int ignored = 0;
  gltf_extras::MotionHasher hasher;
  for (size_t c = 0; c < animation.channels.size(); ++c) {
    const tinygltf::AnimationChannel& channel = animation.channels[c];
    const std::string channel_label = label + " channel " + std::to_string(c);
    if (channel.sampler < 0 || channel.sampler >= static_cast<int>(animation.samplers.size())) {
      return Error(channel_label + " uses sampler " + std::to_string(channel.sampler) +
                   ", but the animation has " + std::to_string(animation.samplers.size()));
    }
    if (channel.target_node == -1) {
      ++ignored;
      continue;
    }
    const std::string& path = channel.target_path;
    if (path != "translation" && path != "rotation" && path != "scale" && path != "weights") {
      return Error(channel_label + " has target path '" + path +
                   "' (expected translation, rotation, scale or weights)");
    }
    const int joint = joint_of_node_[channel.target_node];
    if (joint < 0 || path == "weights") {
      ++ignored;
      continue;
    }
    if (!targets.insert({joint, path == "translation" ? 0 : path == "rotation" ? 1 : 2}).second) {
      return Error(channel_label + " animates the " + path + " of " +
                   NodeLabel(channel.target_node) + " a second time");
    }
    if (path == "scale") {
      scaled.push_back(skeleton_.joints[joint].name);
      continue;
    }
    const tinygltf::AnimationSampler& sampler = animation.samplers[channel.sampler];
    const std::string sampler_label = label + " sampler " + std::to_string(channel.sampler);
    Track track;
    track.joint = joint;
    track.path = path == "rotation" ? Path::kRotation : Path::kTranslation;
    track.components = track.path == Path::kRotation ? 4 : 3;
    if (sampler.interpolation == "LINEAR") {
      track.interpolation = Interpolation::kLinear;
    } else if (sampler.interpolation == "STEP") {
      track.interpolation = Interpolation::kStep;
    } else if (sampler.interpolation == "CUBICSPLINE") {
      track.interpolation = Interpolation::kCubic;
    } else {
      return Error(sampler_label + " has interpolation '" + sampler.interpolation +
                   "' (expected LINEAR, STEP or CUBICSPLINE)");
    }
    MOTIONKB_RETURN_IF_ERROR(ReadFloats(sampler.input, TINYGLTF_TYPE_SCALAR, false,
                                        sampler_label + " input", track.times));
    for (size_t k = 1; k < track.times.size(); ++k) {
      if (!(track.times[k] > track.times[k - 1])) {
        return Error("accessor " + std::to_string(sampler.input) + " (" + sampler_label +
                     " input): times do not increase at key " + std::to_string(k) + " (" +
                     std::to_string(track.times[k]) + " after " +
                     std::to_string(track.times[k - 1]) + ")");
      }
    }
    MOTIONKB_RETURN_IF_ERROR(ReadFloats(
        sampler.output, track.path == Path::kRotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3,
        track.path == Path::kRotation, sampler_label + " output", track.values));
    const size_t keys = track.times.size();
    const size_t per_key = track.interpolation == Interpolation::kCubic ? 3 : 1;
    const size_t elements = track.values.size() / track.components;
    if (elements != keys * per_key) {
      return Error("accessor " + std::to_string(sampler.output) + " (" + sampler_label +
                   " output) has " + std::to_string(elements) + " elements for " +
                   std::to_string(keys) + " keys" +
                   (per_key == 3 ? " (CUBICSPLINE needs three per key)" : ""));
    }
    hasher.Add(track.times);
    hasher.Add(track.values);
    if (track.path == Path::kRotation) {
      for (size_t k = 0; k < keys; ++k) {
        float* q = track.values.data() + (k * per_key + (per_key == 3 ? 1 : 0)) * 4;
        const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(norm > 1e-6f)) {
          return Error("accessor " + std::to_string(sampler.output) + " (" + sampler_label +
                       " output): rotation key " + std::to_string(k) + " is a zero quaternion");
        }
        for (int i = 0; i < 4; ++i) q[i] /= norm;
      }
    }
    tracks.push_back(std::move(track));
  }
  if (tracks.empty() && skin_index_ >= 0) return Status::Ok();  // another skin's
  if (!scaled.empty()) {
    out.notes.push_back(label + ": scale tracks on " + std::to_string(scaled.size()) +
                        " joint(s) ignored (first: '" + scaled.front() + "')");
  }
  if (ignored > 0) {
    out.notes.push_back(label + ": " + std::to_string(ignored) +
                        " channel(s) animate nodes outside the skeleton or morph weights; ignored");
  }
  if (tracks.empty()) {
    out.notes.push_back(label + " animates no joint of the skeleton; skipped");
    return Status::Ok();
  }

  const gltf_extras::ClipFacts facts = gltf_extras::ReadAnimationExtras(animation.extras);
  const double fps = options_.fps > 0.0 ? options_.fps : facts.fps ? *facts.fps : kDefaultFps;
  double start = tracks.front().times.front(), end = tracks.front().times.back();
  for (const Track& track : tracks) {
    start = std::min<double>(start, track.times.front());
    end = std::max<double>(end, track.times.back());
  }
  if (Status s = options_.limits.CheckFps(fps, label); !s.ok()) return Error(s.message());
  const double frames_exact = (end - start) * fps;
  const int joints = skeleton_.joint_count();
  if (Status s = options_.limits.CheckFrames(std::floor(frames_exact + 1e-3) + 1, joints,
                                             label + " (" + std::to_string(end - start) + " s)");
      !s.ok()) {
    return Error(s.message());
  }
  const int frames = static_cast<int>(std::floor(frames_exact + 1e-3)) + 1;

  Clip clip;
  clip.fps = fps;
  clip.joint_count = joints;
  clip.root_positions.assign(frames, skeleton_.joints[0].offset);
  clip.rotations.resize(static_cast<size_t>(frames) * joints);
  for (int f = 0; f < frames; ++f) {
    std::copy(rest_rotations_.begin(), rest_rotations_.end(),
              clip.rotations.begin() + static_cast<ptrdiff_t>(f) * joints);
  }
  const bool joint_translations = std::any_of(tracks.begin(), tracks.end(), [](const Track& t) {
    return t.path == Path::kTranslation && t.joint != 0;
  });
  if (joint_translations) {
    clip.translations.resize(static_cast<size_t>(frames) * joints);
    for (int f = 0; f < frames; ++f) {
      clip.translations[static_cast<size_t>(f) * joints] = glm::vec3(0.0f);
      for (int j = 1; j < joints; ++j) {
        clip.translations[static_cast<size_t>(f) * joints + j] = skeleton_.joints[j].offset;
      }
    }
  }
  const glm::quat above_rotation(above_root_.rotation);
  const glm::vec3 above_translation(above_root_.translation);
  const float above_scale = static_cast<float>(above_root_.scale);
  for (const Track& track : tracks) {
    size_t cursor = 0;
    float v[4];
    for (int f = 0; f < frames; ++f) {
      const double t = start + f / fps;
      Evaluate(track, t, cursor, v);
      const size_t at = static_cast<size_t>(f) * joints + track.joint;
      if (track.path == Path::kRotation) {
        const glm::quat q = QuatFromXyzw(v);
        clip.rotations[at] = track.joint == 0 ? glm::normalize(above_rotation * q) : q;
      } else if (track.joint == 0) {
        clip.root_positions[f] =
            above_rotation * (above_scale * glm::vec3(v[0], v[1], v[2])) + above_translation;
      } else {
        clip.translations[at] = above_scale * glm::vec3(v[0], v[1], v[2]);
      }
    }
  }

  // Names and facts.
  const std::string stem = fs::path(label_).stem().string();
  clip.name = !animation.name.empty()         ? animation.name
              : facts.name                    ? *facts.name
              : model_.animations.size() == 1 ? stem
                                              : stem + "_" + std::to_string(index);
  if (facts.group) clip.group = *facts.group;
  if (facts.tags) clip.tags = *facts.tags;
  if (facts.description) clip.description = *facts.description;
  clip.source_file = fs::path(label_).filename().string();
  clip.content_hash = ContentHash(bytes_);
  // The original source survives a round trip only when the motion is what motionkb wrote.
  if (facts.source_file && facts.content_hash && facts.motion_hash &&
      *facts.motion_hash == hasher.Finish() && facts.fps && *facts.fps == fps &&
      facts.frame_count && *facts.frame_count == frames) {
    clip.source_file = *facts.source_file;
    clip.content_hash = *facts.content_hash;
  }
  out.clips.push_back(std::move(clip));
  animations_read_.push_back(index);
  return Status::Ok();
}

Result<ImportedMotions> Reader::Run() {
  if (model_.nodes.size() > kMaxNodes) {
    return Error("the file has " + std::to_string(model_.nodes.size()) +
                 " nodes (motionkb reads at most " + std::to_string(kMaxNodes) + ")");
  }
  MOTIONKB_RETURN_IF_ERROR(BuildHierarchy());
  std::vector<int> seeds;
  int skin = -1;
  MOTIONKB_RETURN_IF_ERROR(ChooseSeeds(seeds, skin));
  MOTIONKB_RETURN_IF_ERROR(BuildJoints(seeds, skin));
  MOTIONKB_RETURN_IF_ERROR(BuildRest(skin));
  BuildEndSites();

  // The rig's name: motionkb's extras, else the skin's name, else the root joint's (never the
  // file's: the record is shared by every file of the rig).
  skeleton_.name = skeleton_.joints.front().name;
  skeleton_.unit_scale = 1.0f;
  if (skin >= 0) {
    gltf_extras::SkeletonFacts facts = gltf_extras::ReadSkeletonExtras(model_.skins[skin].extras);
    if (!facts.name && !facts.unit_scale) {
      facts = gltf_extras::ReadSkeletonExtras(model_.nodes[joint_nodes_[0]].extras);
    }
    if (facts.name) {
      skeleton_.name = *facts.name;
    } else if (!model_.skins[skin].name.empty()) {
      skeleton_.name = model_.skins[skin].name;
    }
    if (facts.unit_scale) skeleton_.unit_scale = *facts.unit_scale;
  }
  Status valid = skeleton_.Validate();
  if (!valid.ok()) return Error(valid.message());

  ImportedMotions out;
  out.notes = std::move(notes_);
  for (size_t a = 0; a < model_.animations.size(); ++a) {
    MOTIONKB_RETURN_IF_ERROR(ReadAnimation(static_cast<int>(a), out));
  }
  if (out.clips.empty() && skin_index_ >= 0) {
    out.skeleton = std::move(skeleton_);
    return out;
  }
  if (out.clips.empty()) {
    return Error(model_.animations.empty() ? "the file has no animations"
                                           : "no animation of the file animates the skeleton");
  }
  std::unordered_set<std::string> names;
  for (Clip& clip : out.clips) {
    if (!names.insert(clip.name).second) {
      std::string renamed;
      for (int k = 2; renamed.empty() || names.count(renamed); ++k) {
        renamed = clip.name + "_" + std::to_string(k);
      }
      out.notes.push_back("two animations are named '" + clip.name + "'; the second became '" +
                          renamed + "'");
      clip.name = renamed;
      names.insert(renamed);
    }
    valid = clip.Validate(skeleton_);
    if (!valid.ok()) return Error(valid.message());
  }
  out.skeleton = std::move(skeleton_);
  return out;
}

// The parsed model of glTF bytes; errors name `label`.
Status LoadModel(std::string_view bytes, const std::string& label, const std::string& base_dir,
                 Model& model) {
  if (bytes.size() > std::numeric_limits<uint32_t>::max()) {
    return Status::InvalidArgument(label + ": glTF files of 4 GiB or more are not supported");
  }
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) {
    const std::string problem = GlbHeaderProblem(bytes);
    if (!problem.empty()) return Status::InvalidArgument(label + ": " + problem);
  }
  FsContext context{base_dir.empty() ? fs::path() : fs::path(base_dir)};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(SkipImage, nullptr);
  loader.SetFsCallbacks({FileExistsInBase, KeepPath, ReadFileInBase, RefuseWrite, &context});
  std::string error, warning;
  bool loaded = false;
  try {
    if (binary) {
      loaded = loader.LoadBinaryFromMemory(&model, &error, &warning,
                                           reinterpret_cast<const unsigned char*>(bytes.data()),
                                           static_cast<unsigned int>(bytes.size()), base_dir);
    } else {
      loaded = loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(),
                                          static_cast<unsigned int>(bytes.size()), base_dir);
    }
  } catch (const std::exception& e) {
    return Status::InvalidArgument(label + ": not a readable glTF file (" + e.what() + ")");
  }
  if (!loaded) {
    return Status::InvalidArgument(
        label + ": not a readable glTF file: " + FirstLine(error.empty() ? warning : error));
  }
  return Status::Ok();
}

}  // namespace

Result<ImportedMotions> ParseGltf(std::string_view bytes, std::string_view file_label,
                                  const std::string& base_dir, const GltfImportOptions& options) {
  const std::string label(file_label);
  Model model;
  MOTIONKB_RETURN_IF_ERROR(LoadModel(bytes, label, base_dir, model));
  Reader reader(model, label, bytes, options);
  return reader.Run();
}

Result<std::vector<ImportedMotions>> ParseGltfCharacters(std::string_view bytes,
                                                         std::string_view file_label,
                                                         const std::string& base_dir,
                                                         const GltfImportOptions& options) {
  const std::string label(file_label);
  Model model;
  MOTIONKB_RETURN_IF_ERROR(LoadModel(bytes, label, base_dir, model));
  std::vector<ImportedMotions> out;
  if (model.skins.size() < 2 || !options.skin.empty()) {
    Reader reader(model, label, bytes, options);
    auto one = reader.Run();
    if (!one.ok()) return one.status();
    out.push_back(std::move(one).value());
    return out;
  }
  std::string names;
  for (size_t s = 0; s < model.skins.size(); ++s) {
    names += (s ? ", '" : "'") + model.skins[s].name + "'";
  }
  std::vector<std::string> notes = {"the file has " + std::to_string(model.skins.size()) +
                                    " skins (" + names + "); imported each as its own skeleton"};
  std::vector<bool> read(model.animations.size(), false);
  for (size_t s = 0; s < model.skins.size(); ++s) {
    Reader reader(model, label, bytes, options, static_cast<int>(s));
    auto character = reader.Run();
    if (!character.ok()) return character.status();
    for (int a : reader.animations_read()) read[a] = true;
    notes.insert(notes.end(), character->notes.begin(), character->notes.end());
    character->notes.clear();
    if (character->clips.empty()) {
      notes.push_back("skin " + std::to_string(s) + " ('" + model.skins[s].name +
                      "') has no animation; not imported");
      continue;
    }
    out.push_back(std::move(character).value());
  }
  for (size_t a = 0; a < read.size(); ++a) {
    if (read[a]) continue;
    const std::string& name = model.animations[a].name;
    notes.push_back("animation " + std::to_string(a) + (name.empty() ? "" : " ('" + name + "')") +
                    " animates no joint of any skin; skipped");
  }
  if (out.empty()) {
    return Status::InvalidArgument(label + ": " +
                                   (model.animations.empty()
                                        ? "the file has no animations"
                                        : "no animation of the file animates any of its skins"));
  }
  // Clip names unique within the file, across its characters too.
  std::unordered_set<std::string> taken;
  for (ImportedMotions& character : out) {
    for (Clip& clip : character.clips) {
      if (taken.insert(clip.name).second) continue;
      std::string renamed;
      for (int k = 2; renamed.empty() || taken.count(renamed); ++k) {
        renamed = clip.name + "_" + std::to_string(k);
      }
      notes.push_back("two animations are named '" + clip.name + "'; the second became '" +
                      renamed + "'");
      clip.name = renamed;
      taken.insert(renamed);
    }
  }
  out.front().notes = std::move(notes);
  return out;
}

Result<std::vector<ImportedMotions>> ReadGltfCharacters(const std::string& path,
                                                        const GltfImportOptions& options) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  const fs::path file(path);
  std::string base = file.parent_path().string();
  if (base.empty()) base = ".";
  return ParseGltfCharacters(*bytes, path, base, options);
}

Result<ImportedMotions> ReadGltfFile(const std::string& path, const GltfImportOptions& options) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  const fs::path file(path);
  std::string base = file.parent_path().string();
  if (base.empty()) base = ".";
  return ParseGltf(*bytes, path, base, options);
}

}  // namespace motionkb
