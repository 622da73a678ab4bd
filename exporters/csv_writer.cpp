#include "exporters/csv_writer.h"

#include <charconv>
#include <string_view>

#include "base/angles.h"

namespace motionkb {
namespace {

void AppendFloat(std::string& out, float value) {
  if (value == 0.0f) value = 0.0f;  // no "-0"
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, end);
}

void AppendDouble(std::string& out, double value) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, end);
}

// RFC 4180: quote a field holding a comma, quote, CR or LF, doubling its quotes.
void AppendField(std::string& out, std::string_view field) {
  if (field.find_first_of(",\"\r\n") == std::string_view::npos) {
    out += field;
    return;
  }
  out += '"';
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

}  // namespace

Status WriteCsvTable(const Skeleton& skeleton, const Clip& clip, const CsvExportOptions& options,
                     std::string& out) {
  MOTIONKB_RETURN_IF_ERROR(clip.Validate(skeleton));
  const int joints = skeleton.joint_count();
  const bool translations = clip.has_translations();
  out.clear();
  out += "frame,time";
  if (options.layout == CsvLayout::kLong) {
    out += ",joint";
    for (int i = 0; i < 3; ++i) out += "," + CsvRotationColumn(options.order, i);
    out += ",tx_m,ty_m,tz_m\n";
  } else {
    for (int j = 0; j < joints; ++j) {
      const std::string& name = skeleton.joints[j].name;
      if (j == 0 || translations) {
        for (const char* t : {".tx_m", ".ty_m", ".tz_m"}) {
          out += ',';
          AppendField(out, name + t);
        }
      }
      for (int i = 0; i < 3; ++i) {
        out += ',';
        AppendField(out, name + "." + CsvRotationColumn(options.order, i));
      }
    }
    out += '\n';
  }
  auto append_angles = [&](int f, int j) {
    const glm::vec3 angles =
        EulerFromQuat(options.order, clip.rotations[static_cast<size_t>(f) * joints + j]);
    for (int i = 0; i < 3; ++i) {
      out += ',';
      AppendFloat(out, static_cast<float>(angles[i] * kDegPerRad));
    }
  };
  auto append_translation = [&](int f, int j) {
    const glm::vec3 t = clip.LocalTranslation(skeleton, f, j);
    for (int a = 0; a < 3; ++a) {
      out += ',';
      AppendFloat(out, t[a]);
    }
  };
  for (int f = 0; f < clip.frame_count(); ++f) {
    std::string prefix = std::to_string(f) + ",";
    AppendDouble(prefix, f / clip.fps);
    if (options.layout == CsvLayout::kLong) {
      for (int j = 0; j < joints; ++j) {
        out += prefix;
        out += ',';
        AppendField(out, skeleton.joints[j].name);
        append_angles(f, j);
        if (j == 0 || translations) {
          append_translation(f, j);
        } else {
          out += ",,,";
        }
        out += '\n';
      }
    } else {
      out += prefix;
      for (int j = 0; j < joints; ++j) {
        if (j == 0 || translations) append_translation(f, j);
        append_angles(f, j);
      }
      out += '\n';
    }
  }
  return Status::Ok();
}

}  // namespace motionkb
