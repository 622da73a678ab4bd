#include "exporters/mesh_skinning.h"

// OpenMesh wants its IO header before the mesh kernel, so that the readers register.
// clang-format off
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
// clang-format on
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <glm/geometric.hpp>

namespace motionkb {
namespace {

namespace fs = std::filesystem;

struct Traits : OpenMesh::DefaultTraits {
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// OpenMesh reports on its own streams (omerr, omlog); motionkb reports through Status, so
// they are quiet while it reads or writes. The streams are process-wide.
class QuietOpenMesh {
 public:
  QuietOpenMesh() {
    for (OpenMesh::mostream* stream : {&omerr(), &omlog(), &omout()}) {
      was_enabled_.push_back(stream->is_enabled());
      stream->disable();
    }
  }
  ~QuietOpenMesh() {
    OpenMesh::mostream* streams[] = {&omerr(), &omlog(), &omout()};
    for (size_t i = 0; i < 3; ++i) {
      if (was_enabled_[i]) streams[i]->enable();
    }
  }

 private:
  std::vector<bool> was_enabled_;
};

std::string LowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool SupportedExtension(const std::string& ext) {
  return ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl";
}

float SegmentDistance(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 ab = b - a;
  const float length2 = glm::dot(ab, ab);
  const float t = length2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / length2, 0.0f, 1.0f) : 0.0f;
  return glm::length(p - (a + t * ab));
}

}  // namespace

Status BindToSkeleton(const Skeleton& skeleton, const MeshBindOptions& options, BodyMesh& body) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  if (options.max_influences < 1 || options.max_influences > 4) {
    return Status::InvalidArgument("a vertex has 1 to 4 joint influences, not " +
                                   std::to_string(options.max_influences));
  }
  const int joints = skeleton.joint_count();
  if (joints > 65535) return Status::InvalidArgument("mesh binding takes at most 65535 joints");
  const std::vector<glm::vec3> rest = RestPositions(skeleton);
  struct Segment {
    glm::vec3 a, b;
    int joint;
  };
  std::vector<Segment> segments;
  std::vector<bool> has_segment(joints, false);
  std::vector<bool> has_child(joints, false);
  for (int j = 1; j < joints; ++j) {
    const int p = skeleton.joints[j].parent;
    segments.push_back({rest[p], rest[j], p});
    has_segment[p] = true;
    has_child[p] = true;
  }
  for (const EndSite& site : skeleton.end_sites) {
    if (glm::length(site.offset) > 0.0f) {
      segments.push_back({rest[site.parent], rest[site.parent] + site.offset, site.parent});
      has_segment[site.parent] = true;
    }
  }
  for (int j = 0; j < joints; ++j) {
    if (has_segment[j]) continue;
    // A leaf: a stub continuing the bone that ends here, or a point for a lone root.
    const int p = skeleton.joints[j].parent;
    const glm::vec3 along = p >= 0 ? 0.5f * (rest[j] - rest[p]) : glm::vec3(0.0f);
    segments.push_back({rest[j], rest[j] + along, j});
  }
  const size_t n = body.positions.size();
  body.joints.assign(n, {0, 0, 0, 0});
  body.weights.assign(n, glm::vec4(0.0f));
  std::vector<float> nearest(joints);
  std::vector<int> order(joints);
  for (size_t v = 0; v < n; ++v) {
    std::fill(nearest.begin(), nearest.end(), std::numeric_limits<float>::infinity());
    for (const Segment& s : segments) {
      nearest[s.joint] = std::min(nearest[s.joint], SegmentDistance(body.positions[v], s.a, s.b));
    }
    for (int j = 0; j < joints; ++j) order[j] = j;
    const int keep = std::min(options.max_influences, joints);
    std::partial_sort(order.begin(), order.begin() + keep, order.end(),
                      [&](int a, int b) { return nearest[a] < nearest[b]; });
    double w[4] = {0, 0, 0, 0};
    double sum = 0.0;
    for (int k = 0; k < keep; ++k) {
      w[k] = std::isfinite(nearest[order[k]])
                 ? 1.0 / std::pow(nearest[order[k]] + options.softening, options.falloff_power)
                 : 0.0;
    }
    for (int k = 0; k < keep; ++k) {
      if (w[k] < 0.01 * w[0]) w[k] = 0.0;
      sum += w[k];
    }
    // Normalise in float so the stored weights sum to 1 as float32 readers add them.
    float stored[4] = {0, 0, 0, 0};
    float rest_sum = 0.0f;
    for (int k = 1; k < keep; ++k) {
      stored[k] = static_cast<float>(w[k] / sum);
      rest_sum += stored[k];
    }
    stored[0] = 1.0f - rest_sum;
    for (int k = 0; k < 4; ++k) {
      const bool used = k < keep && stored[k] > 0.0f;
      body.joints[v][k] = used ? static_cast<uint16_t>(order[k]) : 0;
      body.weights[v][k] = used ? stored[k] : 0.0f;
    }
  }
  return Status::Ok();
}

Result<BodyMesh> ReadBodyMesh(const std::string& path, const Skeleton& skeleton,
                              const MeshBindOptions& options) {
  const std::string ext = LowerExtension(path);
  if (!SupportedExtension(ext)) {
    return Status::InvalidArgument(path +
                                   ": not a mesh format motionkb reads (expected .obj, "
                                   ".ply, .off or .stl)");
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return Status::IoError(path + ": no such mesh file");
  if (!(options.scale > 0.0f) || !std::isfinite(options.scale)) {
    return Status::InvalidArgument(path + ": mesh scale must be positive");
  }
  Mesh mesh;
  mesh.request_vertex_normals();
  mesh.request_face_normals();
  OpenMesh::IO::Options read_options = OpenMesh::IO::Options::VertexNormal;
  const QuietOpenMesh quiet;
  if (!OpenMesh::IO::read_mesh(mesh, path, read_options)) {
    return Status::InvalidArgument(path + ": OpenMesh cannot read this mesh file");
  }
  if (mesh.n_vertices() == 0 || mesh.n_faces() == 0) {
    return Status::InvalidArgument(path + ": the mesh has no triangles");
  }
  if (mesh.n_vertices() > 10'000'000) {
    return Status::InvalidArgument(path + ": the mesh has more than 10 million vertices");
  }
  mesh.update_face_normals();
  if (!read_options.check(OpenMesh::IO::Options::VertexNormal)) mesh.update_vertex_normals();
  BodyMesh body;
  body.positions.reserve(mesh.n_vertices());
  body.normals.reserve(mesh.n_vertices());
  for (const auto vh : mesh.vertices()) {
    const auto& p = mesh.point(vh);
    const glm::vec3 position = options.scale * glm::vec3(p[0], p[1], p[2]);
    if (!std::isfinite(position.x) || !std::isfinite(position.y) || !std::isfinite(position.z)) {
      return Status::InvalidArgument(path + ": vertex " + std::to_string(vh.idx()) +
                                     " has a non-finite position");
    }
    const auto& normal = mesh.normal(vh);
    glm::vec3 nrm(normal[0], normal[1], normal[2]);
    const float length = glm::length(nrm);
    // A vertex on no face, or on degenerate faces only, has no normal: any unit vector will do.
    nrm = std::isfinite(length) && length > 1e-12f ? nrm / length : glm::vec3(0, 1, 0);
    body.positions.push_back(position);
    body.normals.push_back(nrm);
  }
  for (const auto fh : mesh.faces()) {
    for (const auto vh : mesh.fv_range(fh)) body.indices.push_back(static_cast<uint32_t>(vh.idx()));
  }
  MOTIONKB_RETURN_IF_ERROR(BindToSkeleton(skeleton, options, body));
  Status valid = body.Validate(skeleton.joint_count());
  if (!valid.ok()) return Status::InvalidArgument(path + ": " + valid.message());
  return body;
}

Status WriteBodyMesh(const BodyMesh& body, const std::string& path) {
  const std::string ext = LowerExtension(path);
  if (!SupportedExtension(ext)) {
    return Status::InvalidArgument(path +
                                   ": not a mesh format motionkb writes (expected .obj, "
                                   ".ply, .off or .stl)");
  }
  for (uint32_t index : body.indices) {
    if (index >= body.positions.size()) {
      return Status::InvalidArgument(path + ": mesh index " + std::to_string(index) +
                                     " is past its " + std::to_string(body.positions.size()) +
                                     " vertices");
    }
  }
  const QuietOpenMesh quiet;
  Mesh mesh;
  mesh.request_vertex_normals();
  std::vector<Mesh::VertexHandle> handles;
  handles.reserve(body.positions.size());
  for (size_t v = 0; v < body.positions.size(); ++v) {
    const glm::vec3& p = body.positions[v];
    handles.push_back(mesh.add_vertex({p.x, p.y, p.z}));
    if (v < body.normals.size()) {
      const glm::vec3& nrm = body.normals[v];
      mesh.set_normal(handles.back(), {nrm.x, nrm.y, nrm.z});
    }
  }
  for (size_t i = 0; i + 2 < body.indices.size(); i += 3) {
    mesh.add_face(handles[body.indices[i]], handles[body.indices[i + 1]],
                  handles[body.indices[i + 2]]);
  }
  OpenMesh::IO::Options write_options = OpenMesh::IO::Options::VertexNormal;
  if (ext == ".stl") write_options = OpenMesh::IO::Options::Default;
  if (!OpenMesh::IO::write_mesh(mesh, path, write_options)) {
    return Status::IoError(path + ": OpenMesh cannot write this mesh file");
  }
  return Status::Ok();
}

}  // namespace motionkb
