#include "importers/gltf_document.h"
// The glTF reader: the node walk to a skeleton (gltf_document.h).

#include <algorithm>
#include <cmath>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <set>
#include <unordered_set>

#include "importers/gltf_extras.h"

namespace motionkb::gltf_internal {
namespace {

// ----------------------------------------------------------------- math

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

}  // namespace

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

}  // namespace motionkb::gltf_internal
