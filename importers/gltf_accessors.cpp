#include "importers/gltf_document.h"
// The glTF reader: accessor and buffer-view decoding (gltf_document.h).

#include <cmath>
#include <cstdint>
#include <cstring>

namespace motionkb::gltf_internal {
namespace {

constexpr size_t kMaxElements = 100'000'000;   // per accessor
constexpr size_t kMaxZeroFilled = 16'000'000;  // floats of an accessor without a buffer view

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

}  // namespace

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

}  // namespace motionkb::gltf_internal
