#include "exporters/mannequin.h"

// clang-format off
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
// clang-format on
#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "base/angles.h"

namespace motionkb {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// The mesh is built in float; pi rounded once to float (the literal this replaced).
constexpr float kPiF = static_cast<float>(kPi);
constexpr float kMinBoneLength = 0.001f;

OpenMesh::Vec3f Point(const glm::vec3& p) { return {p.x, p.y, p.z}; }

// Two unit vectors perpendicular to `axis` and to each other, u x v = axis.
void Basis(const glm::vec3& axis, glm::vec3* u, glm::vec3* v) {
  const glm::vec3 helper = std::abs(axis.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  *u = glm::normalize(glm::cross(helper, axis));
  *v = glm::cross(axis, *u);
}

class Builder {
 public:
  explicit Builder(int sides) : sides_(sides) { mesh_.add_property(joint_); }

  // A tapered solid from `a` (radius ra) to `b` (radius rb), flat caps, bound to `joint`.
  void Bone(const glm::vec3& a, const glm::vec3& b, float ra, float rb, int joint) {
    const glm::vec3 axis = glm::normalize(b - a);
    glm::vec3 u, v;
    Basis(axis, &u, &v);
    std::vector<Mesh::VertexHandle> side_a, side_b, cap_a, cap_b;
    for (int i = 0; i < sides_; ++i) {
      const float angle = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(sides_);
      const glm::vec3 radial = std::cos(angle) * u + std::sin(angle) * v;
      side_a.push_back(Add(a + ra * radial, joint));
      side_b.push_back(Add(b + rb * radial, joint));
      cap_a.push_back(Add(a + ra * radial, joint));
      cap_b.push_back(Add(b + rb * radial, joint));
    }
    const auto center_a = Add(a, joint);
    const auto center_b = Add(b, joint);
    for (int i = 0; i < sides_; ++i) {
      const int k = (i + 1) % sides_;
      mesh_.add_face(side_a[i], side_a[k], side_b[k]);
      mesh_.add_face(side_a[i], side_b[k], side_b[i]);
      mesh_.add_face(center_a, cap_a[k], cap_a[i]);
      mesh_.add_face(center_b, cap_b[i], cap_b[k]);
    }
  }

  // A low-poly ball (sides around, sides / 2 bands) at `c`, bound to `joint`.
  void Ball(const glm::vec3& c, float r, int joint) {
    const int bands = std::max(2, sides_ / 2);
    const auto south = Add(c - glm::vec3(0, r, 0), joint);
    const auto north = Add(c + glm::vec3(0, r, 0), joint);
    std::vector<std::vector<Mesh::VertexHandle>> rings;
    for (int b = 1; b < bands; ++b) {
      const float polar = kPiF * static_cast<float>(b) / static_cast<float>(bands);  // from south
      std::vector<Mesh::VertexHandle> ring;
      for (int i = 0; i < sides_; ++i) {
        const float angle = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(sides_);
        const glm::vec3 d(std::sin(polar) * std::cos(angle), -std::cos(polar),
                          std::sin(polar) * std::sin(angle));
        ring.push_back(Add(c + r * d, joint));
      }
      rings.push_back(std::move(ring));
    }
    for (int i = 0; i < sides_; ++i) {
      const int k = (i + 1) % sides_;
      mesh_.add_face(south, rings.front()[i], rings.front()[k]);
      mesh_.add_face(north, rings.back()[k], rings.back()[i]);
      for (size_t b = 0; b + 1 < rings.size(); ++b) {
        mesh_.add_face(rings[b][i], rings[b + 1][i], rings[b + 1][k]);
        mesh_.add_face(rings[b][i], rings[b + 1][k], rings[b][k]);
      }
    }
  }

  BodyMesh Finish() {
    mesh_.request_face_normals();
    mesh_.request_vertex_normals();
    mesh_.update_normals();
    BodyMesh body;
    const size_t n = mesh_.n_vertices();
    body.positions.reserve(n);
    body.normals.reserve(n);
    body.joints.reserve(n);
    body.weights.reserve(n);
    for (const auto vh : mesh_.vertices()) {
      const auto& p = mesh_.point(vh);
      const auto& normal = mesh_.normal(vh);
      body.positions.emplace_back(p[0], p[1], p[2]);
      body.normals.push_back(glm::normalize(glm::vec3(normal[0], normal[1], normal[2])));
      body.joints.push_back({static_cast<uint16_t>(mesh_.property(joint_, vh)), 0, 0, 0});
      body.weights.emplace_back(1.0f, 0.0f, 0.0f, 0.0f);
    }
    body.indices.reserve(mesh_.n_faces() * 3);
    for (const auto fh : mesh_.faces()) {
      for (const auto vh : mesh_.fv_range(fh))
        body.indices.push_back(static_cast<uint32_t>(vh.idx()));
    }
    return body;
  }

 private:
  Mesh::VertexHandle Add(const glm::vec3& p, int joint) {
    const auto vh = mesh_.add_vertex(Point(p));
    mesh_.property(joint_, vh) = joint;
    return vh;
  }

  int sides_;
  Mesh mesh_;
  OpenMesh::VPropHandleT<int> joint_;
};

}  // namespace

Result<BodyMesh> BuildMannequin(const Skeleton& skeleton, std::span<const Clip* const> clips,
                                const MannequinOptions& options) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  if (options.sides < 3) return Status::InvalidArgument("a mannequin bone needs 3 or more sides");
  const int joints = skeleton.joint_count();
  if (joints > 65535) return Status::InvalidArgument("a mannequin binds at most 65535 joints");
  // Joints whose translation moves in some clip.
  std::vector<bool> moving(joints, false);
  for (const Clip* clip : clips) {
    if (clip == nullptr || !clip->has_translations() || clip->joint_count != joints) continue;
    for (int f = 0; f < clip->frame_count(); ++f) {
      for (int j = 1; j < joints; ++j) {
        const glm::vec3 t = clip->translations[static_cast<size_t>(f) * joints + j];
        if (glm::length(t - skeleton.joints[j].offset) > options.moving_tolerance) moving[j] = true;
      }
    }
  }
  const std::vector<glm::vec3> rest = RestPositions(skeleton);
  auto radius = [&](float length) {
    return std::clamp(options.radius_per_length * length, options.min_radius, options.max_radius);
  };
  struct Segment {
    glm::vec3 a, b;
    int joint;  // the joint the solid moves with (the near end)
    int far;    // the joint at the far end, or -1 for an end site
  };
  std::vector<Segment> bones;
  for (int j = 1; j < joints; ++j) {
    const int p = skeleton.joints[j].parent;
    if (!moving[j] && glm::length(rest[j] - rest[p]) >= kMinBoneLength) {
      bones.push_back({rest[p], rest[j], p, j});
    }
  }
  for (const EndSite& site : skeleton.end_sites) {
    if (glm::length(site.offset) >= kMinBoneLength) {
      bones.push_back({rest[site.parent], rest[site.parent] + site.offset, site.parent, -1});
    }
  }
  if (bones.empty()) {
    return Status::InvalidArgument("skeleton '" + skeleton.name +
                                   "' has no bone of 1 mm or more to build a mannequin from");
  }
  Builder builder(options.sides);
  std::vector<float> ball(joints, 0.0f);
  for (const Segment& bone : bones) {
    const float r = radius(glm::length(bone.b - bone.a));
    builder.Bone(bone.a, bone.b, r, r * options.tip_ratio, bone.joint);
    ball[bone.joint] = std::max(ball[bone.joint], r);
    if (bone.far >= 0) ball[bone.far] = std::max(ball[bone.far], r * options.tip_ratio);
  }
  for (int j = 0; j < joints; ++j) {
    if (ball[j] > 0.0f) builder.Ball(rest[j], ball[j] * 1.15f, j);
  }
  BodyMesh body = builder.Finish();
  MOTIONKB_RETURN_IF_ERROR(body.Validate(joints));
  return body;
}

}  // namespace motionkb
