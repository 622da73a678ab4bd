#include "exporters/bvh_writer.h"

#include <charconv>
#include <vector>

namespace motionkb {
namespace {

constexpr float kRadiansToDegrees = 180.0f / 3.14159265358979323846f;

void AppendFloat(std::string& out, float value) {
  if (value == 0.0f) value = 0.0f;  // no "-0"
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, end);
}

void Indent(std::string& out, int depth) { out.append(static_cast<size_t>(depth) * 2, ' '); }

}  // namespace

Status WriteBvh(const Skeleton& skeleton, const Clip& clip, const BvhExportOptions& options,
                std::string& out) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  const float metres_per_unit = options.scale > 0.0f ? options.scale : skeleton.unit_scale;
  const float units = 1.0f / metres_per_unit;
  const int joints = skeleton.joint_count();
  const bool positions_everywhere = clip.has_translations();

  std::vector<std::vector<int>> children(joints);
  for (int j = 1; j < joints; ++j) children[skeleton.joints[j].parent].push_back(j);
  std::vector<std::vector<int>> sites(joints);
  for (size_t s = 0; s < skeleton.end_sites.size(); ++s) {
    sites[skeleton.end_sites[s].parent].push_back(static_cast<int>(s));
  }

  std::string channels_line;
  {
    const std::string_view order = EulerOrderName(options.rotation_order);
    for (char axis : order) {
      channels_line += ' ';
      channels_line += axis;
      channels_line += "rotation";
    }
  }
  auto append_offset = [&](const glm::vec3& offset, int depth) {
    Indent(out, depth);
    out += "OFFSET";
    for (int a = 0; a < 3; ++a) {
      out += ' ';
      AppendFloat(out, offset[a] * units);
    }
    out += '\n';
  };

  out.clear();
  out += "HIERARCHY\n";
  // Depth-first, in the order the frames will list the joints' values.
  std::vector<int> write_order;
  write_order.reserve(joints);
  struct Open {
    int joint;
    size_t next_child;
  };
  std::vector<Open> stack = {{0, 0}};
  while (!stack.empty()) {
    Open& top = stack.back();
    const int j = top.joint;
    const int depth = static_cast<int>(stack.size()) - 1;
    if (top.next_child == 0) {
      write_order.push_back(j);
      Indent(out, depth);
      out += j == 0 ? "ROOT " : "JOINT ";
      out += skeleton.joints[j].name;
      out += '\n';
      Indent(out, depth);
      out += "{\n";
      append_offset(skeleton.joints[j].offset, depth + 1);
      Indent(out, depth + 1);
      const bool positions = j == 0 || positions_everywhere;
      out += positions ? "CHANNELS 6 Xposition Yposition Zposition" : "CHANNELS 3";
      out += channels_line;
      out += '\n';
    }
    if (top.next_child < children[j].size()) {
      const int child = children[j][top.next_child++];
      stack.push_back({child, 0});
      continue;
    }
    for (int s : sites[j]) {
      Indent(out, depth + 1);
      out += "End Site\n";
      Indent(out, depth + 1);
      out += "{\n";
      append_offset(skeleton.end_sites[s].offset, depth + 2);
      Indent(out, depth + 1);
      out += "}\n";
    }
    Indent(out, depth);
    out += "}\n";
    stack.pop_back();
  }

  out += "MOTION\nFrames: ";
  out += std::to_string(clip.frame_count());
  out += "\nFrame Time: ";
  {
    char buffer[32];
    auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, 1.0 / clip.fps);
    out.append(buffer, end);
  }
  out += '\n';
  for (int f = 0; f < clip.frame_count(); ++f) {
    bool first = true;
    for (int j : write_order) {
      if (j == 0 || positions_everywhere) {
        const glm::vec3 t = clip.LocalTranslation(skeleton, f, j);
        for (int a = 0; a < 3; ++a) {
          if (!first) out += ' ';
          first = false;
          AppendFloat(out, t[a] * units);
        }
      }
      const glm::vec3 angles = EulerFromQuat(options.rotation_order,
                                             clip.rotations[static_cast<size_t>(f) * joints + j]);
      for (int a = 0; a < 3; ++a) {
        if (!first) out += ' ';
        first = false;
        AppendFloat(out, angles[a] * kRadiansToDegrees);
      }
    }
    out += '\n';
  }
  return Status::Ok();
}

}  // namespace motionkb
