#include "importers/csv_table.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <unordered_map>

#include "base/angles.h"
#include "base/content_hash.h"

namespace motionkb {
namespace {

namespace fs = std::filesystem;

// Splits CSV records (RFC 4180 quoting, LF or CRLF line ends) and counts lines.
class CsvCursor {
 public:
  CsvCursor(std::string_view text, std::string_view label) : text_(text), label_(label) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // a UTF-8 byte order mark
  }

  bool done() const { return pos_ >= text_.size(); }
  int line() const { return line_; }

  // The next record's fields; false at the end of the text. Blank lines are skipped.
  Status Next(std::vector<std::string>& fields, bool* got) {
    fields.clear();
    *got = false;
    while (pos_ < text_.size() && (text_[pos_] == '\n' || text_[pos_] == '\r')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return Status::Ok();
    record_line_ = line_;
    std::string field;
    while (true) {
      if (pos_ < text_.size() && text_[pos_] == '"') {
        ++pos_;
        while (true) {
          if (pos_ >= text_.size()) return Error("a quoted field is not closed");
          const char c = text_[pos_++];
          if (c == '"') {
            if (pos_ < text_.size() && text_[pos_] == '"') {
              field += '"';
              ++pos_;
            } else {
              break;
            }
          } else {
            if (c == '\n') ++line_;
            field += c;
          }
        }
        if (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '\n' &&
            text_[pos_] != '\r') {
          return Error("text after a closing quote");
        }
      } else {
        while (pos_ < text_.size() && text_[pos_] != ',' && text_[pos_] != '\n' &&
               text_[pos_] != '\r') {
          field += text_[pos_++];
        }
      }
      fields.push_back(std::move(field));
      field.clear();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      break;
    }
    *got = true;
    return Status::Ok();
  }

  Status Error(const std::string& message) const {
    return Status::InvalidArgument(std::string(label_) + ":" + std::to_string(record_line_) + ": " +
                                   message);
  }

 private:
  std::string_view text_;
  std::string_view label_;
  size_t pos_ = 0;
  int line_ = 1;
  int record_line_ = 1;
};

// The table's columns, from its header.
struct Header {
  CsvLayout layout = CsvLayout::kLong;
  EulerOrder order = EulerOrder::kZXY;
  // Wide: per joint (in column order) its rotation column and translation column (-1: none).
  struct WideJoint {
    std::string name;
    int rotation = -1;     // the column of the first listed angle
    int translation = -1;  // the column of tx_m
  };
  std::vector<WideJoint> wide;
  size_t columns = 0;
};

Result<EulerOrder> OrderOf(const std::string cols[3]) {
  std::string axes;
  for (int i = 0; i < 3; ++i) {
    if (cols[i].size() != 6 || cols[i][0] != 'r' || cols[i].substr(2) != "_deg") {
      return Status::InvalidArgument("'" + cols[i] + "'");
    }
    axes += static_cast<char>(std::toupper(static_cast<unsigned char>(cols[i][1])));
  }
  auto order = ParseEulerOrder(axes);
  if (!order) return Status::InvalidArgument("'" + axes + "'");
  return *order;
}

Result<Header> ParseHeader(const std::vector<std::string>& fields, const CsvCursor& cursor) {
  Header header;
  header.columns = fields.size();
  if (fields.size() < 2 || fields[0] != "frame" || fields[1] != "time") {
    return cursor.Error("expected a header starting 'frame,time', found '" +
                        (fields.empty() ? std::string() : fields[0]) + "'");
  }
  if (fields.size() > 2 && fields[2] == "joint") {
    header.layout = CsvLayout::kLong;
    if (fields.size() != 9) {
      return cursor.Error(
          "a long table has 9 columns (frame,time,joint, three r?_deg, "
          "tx_m,ty_m,tz_m), this header has " +
          std::to_string(fields.size()));
    }
    const std::string rotation[3] = {fields[3], fields[4], fields[5]};
    auto order = OrderOf(rotation);
    if (!order.ok()) {
      return cursor.Error(
          "columns 4 to 6 must be rx_deg, ry_deg and rz_deg in an Euler order, "
          "found " +
          fields[3] + "," + fields[4] + "," + fields[5]);
    }
    header.order = *order;
    if (fields[6] != "tx_m" || fields[7] != "ty_m" || fields[8] != "tz_m") {
      return cursor.Error("columns 7 to 9 must be tx_m,ty_m,tz_m");
    }
    return header;
  }
  header.layout = CsvLayout::kWide;
  std::optional<EulerOrder> order;
  size_t c = 2;
  while (c < fields.size()) {
    const size_t dot = fields[c].rfind('.');
    if (dot == std::string::npos || dot == 0) {
      return cursor.Error("wide column " + std::to_string(c + 1) + " '" + fields[c] +
                          "' is not JOINT.tx_m or JOINT.r?_deg");
    }
    const std::string joint = fields[c].substr(0, dot);
    auto column = [&](size_t k) {
      return k < fields.size() && fields[k].size() > dot && fields[k].compare(0, dot, joint) == 0 &&
                     fields[k][dot] == '.'
                 ? fields[k].substr(dot + 1)
                 : std::string();
    };
    Header::WideJoint entry;
    entry.name = joint;
    if (column(c) == "tx_m") {
      if (column(c + 1) != "ty_m" || column(c + 2) != "tz_m") {
        return cursor.Error("joint '" + joint + "': tx_m must be followed by ty_m and tz_m");
      }
      entry.translation = static_cast<int>(c);
      c += 3;
    }
    const std::string rotation[3] = {column(c), column(c + 1), column(c + 2)};
    auto joint_order = OrderOf(rotation);
    if (!joint_order.ok()) {
      return cursor.Error("joint '" + joint +
                          "' needs rx_deg, ry_deg and rz_deg columns in an "
                          "Euler order at column " +
                          std::to_string(c + 1));
    }
    if (order && *order != *joint_order) {
      return cursor.Error("joint '" + joint +
                          "' lists its angles in another order than the "
                          "joints before it");
    }
    order = *joint_order;
    entry.rotation = static_cast<int>(c);
    c += 3;
    for (const auto& seen : header.wide) {
      if (seen.name == joint) return cursor.Error("joint '" + joint + "' has columns twice");
    }
    header.wide.push_back(std::move(entry));
  }
  if (header.wide.empty()) return cursor.Error("the header names no joint columns");
  header.order = *order;
  return header;
}

Status ParseNumber(const std::string& field, const char* what, const CsvCursor& cursor,
                   double* out) {
  const char* begin = field.data();
  const char* end = begin + field.size();
  if (begin != end && *begin == '+') ++begin;
  auto [ptr, ec] = std::from_chars(begin, end, *out);
  if (field.empty() || ec != std::errc() || ptr != end || !std::isfinite(*out)) {
    return cursor.Error("expected " + std::string(what) + ", found '" + field + "'");
  }
  return Status::Ok();
}

Status ParseFrame(const std::string& field, const CsvCursor& cursor, int64_t* out) {
  auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), *out);
  if (field.empty() || ec != std::errc() || ptr != field.data() + field.size() || *out < 0) {
    return cursor.Error("expected a frame number, found '" + field + "'");
  }
  return Status::Ok();
}

// The clip a table's rows build, frame by frame, with the checks that span rows: frames
// numbered from 0 without gaps, every frame listing the joints frame 0 lists, once each.
class ClipBuilder {
 public:
  ClipBuilder(const Skeleton& skeleton, const Header& header, const CsvCursor& cursor, Clip& clip)
      : skeleton_(skeleton),
        header_(header),
        cursor_(cursor),
        clip_(clip),
        joints_(skeleton.joint_count()),
        listed_(joints_, false),
        frame_listed_(joints_, false) {
    clip_.joint_count = joints_;
  }

  // A long row: one joint of `frame` (which starts when it is new).
  Status LongRow(const std::vector<std::string>& fields, int64_t frame, double time) {
    if (frame != current_) MOTIONKB_RETURN_IF_ERROR(StartFrame(frame, time));
    const int j = skeleton_.FindJoint(fields[2]);
    if (j < 0) {
      return cursor_.Error("joint '" + fields[2] + "' is not in skeleton '" + skeleton_.name + "'");
    }
    if (frame_listed_[j]) {
      return cursor_.Error("frame " + std::to_string(frame) + " has two rows for joint '" +
                           fields[2] + "'");
    }
    List(j, frame);
    MOTIONKB_RETURN_IF_ERROR(SetAngles(j, &fields[3]));
    const bool empty = fields[6].empty() && fields[7].empty() && fields[8].empty();
    if (j == 0 && empty) return cursor_.Error("the root joint's row needs tx_m, ty_m and tz_m");
    if (!empty) MOTIONKB_RETURN_IF_ERROR(SetTranslation(j, &fields[6]));
    return Status::Ok();
  }

  // A wide row: every listed joint of `frame`; wide_joint[w] is header.wide[w]'s joint.
  Status WideRow(const std::vector<std::string>& fields, int64_t frame, double time,
                 const std::vector<int>& wide_joint) {
    MOTIONKB_RETURN_IF_ERROR(StartFrame(frame, time));
    for (size_t w = 0; w < header_.wide.size(); ++w) {
      const int j = wide_joint[w];
      List(j, frame);
      MOTIONKB_RETURN_IF_ERROR(SetAngles(j, &fields[header_.wide[w].rotation]));
      if (header_.wide[w].translation >= 0) {
        MOTIONKB_RETURN_IF_ERROR(SetTranslation(j, &fields[header_.wide[w].translation]));
      }
    }
    return Status::Ok();
  }

  // After the last row: some frame was read, and the last lists frame 0's joints.
  Status Finish(std::string_view label) {
    if (current_ < 0) {
      return Status::InvalidArgument(std::string(label) + ": the table has no rows");
    }
    for (int j = 0; j < joints_; ++j) {
      if (frame_listed_[j] != listed_[j]) {
        return Status::InvalidArgument(std::string(label) + ": the last frame " +
                                       (listed_[j] ? "has no row" : "has a row") + " for joint '" +
                                       skeleton_.joints[j].name + "' unlike frame 0");
      }
    }
    return Status::Ok();
  }

  const std::vector<double>& times() const { return times_; }
  // The local translations of non-root joints, when any row gave one (else empty: the clip
  // then has no translations).
  std::vector<glm::vec3> TakeTranslations() {
    return any_translation_ ? std::move(joint_translations_) : std::vector<glm::vec3>{};
  }

 private:
  void List(int j, int64_t frame) {
    frame_listed_[j] = true;
    if (frame == 0) listed_[j] = true;
  }

  Status StartFrame(int64_t frame, double time) {
    if (frame != current_ + 1) {
      return cursor_.Error("expected frame " + std::to_string(current_ + 1) + ", found frame " +
                           std::to_string(frame) + " (frames are numbered from 0 without gaps)");
    }
    if (current_ >= 0) {
      for (int j = 0; j < joints_; ++j) {
        if (frame_listed_[j] != listed_[j]) {
          return cursor_.Error("frame " + std::to_string(current_) +
                               (listed_[j] ? " has no row" : " has a row") + " for joint '" +
                               skeleton_.joints[j].name + "' unlike frame 0");
        }
      }
    }
    current_ = frame;
    times_.push_back(time);
    clip_.root_positions.push_back(skeleton_.joints[0].offset);
    clip_.rotations.insert(clip_.rotations.end(), joints_, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
    joint_translations_.resize(clip_.rotations.size());
    for (int j = 1; j < joints_; ++j) {
      joint_translations_[static_cast<size_t>(frame) * joints_ + j] = skeleton_.joints[j].offset;
    }
    std::fill(frame_listed_.begin(), frame_listed_.end(), false);
    return Status::Ok();
  }

  Status SetAngles(int j, const std::string* f) {
    glm::vec3 angles;
    for (int i = 0; i < 3; ++i) {
      double degrees = 0.0;
      MOTIONKB_RETURN_IF_ERROR(ParseNumber(f[i], "an angle in degrees", cursor_, &degrees));
      angles[i] = static_cast<float>(degrees / kDegPerRad);
    }
    clip_.rotations[static_cast<size_t>(current_) * joints_ + j] =
        glm::normalize(QuatFromEuler(header_.order, angles));
    return Status::Ok();
  }

  Status SetTranslation(int j, const std::string* f) {
    glm::vec3 t;
    for (int a = 0; a < 3; ++a) {
      double metres = 0.0;
      MOTIONKB_RETURN_IF_ERROR(ParseNumber(f[a], "a position in metres", cursor_, &metres));
      t[a] = static_cast<float>(metres);
    }
    if (j == 0) {
      clip_.root_positions[current_] = t;
    } else {
      joint_translations_[static_cast<size_t>(current_) * joints_ + j] = t;
      any_translation_ = true;
    }
    return Status::Ok();
  }

  const Skeleton& skeleton_;
  const Header& header_;
  const CsvCursor& cursor_;
  Clip& clip_;
  const int joints_;
  std::vector<double> times_;
  std::vector<bool> listed_;                   // in the first frame
  std::vector<bool> frame_listed_;             // in the current frame
  std::vector<glm::vec3> joint_translations_;  // [frame * joints + joint], when any
  bool any_translation_ = false;
  int64_t current_ = -1;
};

// The frame rate: given, or from the time column, which must then be uniform (30 for one
// frame).
Result<double> FrameRate(const std::vector<double>& times, double given, std::string_view label) {
  const int frames = static_cast<int>(times.size());
  if (given > 0.0) return given;
  if (frames <= 1) return 30.0;
  const double span = times.back() - times.front();
  if (!(span > 0.0)) {
    return Status::InvalidArgument(std::string(label) + ": the time column does not increase");
  }
  const double fps = (frames - 1) / span;
  for (int f = 0; f < frames; ++f) {
    if (std::abs(times[f] - times.front() - f / fps) > 0.25 / fps) {
      return Status::InvalidArgument(std::string(label) + ": frame " + std::to_string(f) +
                                     " is at " + std::to_string(times[f]) +
                                     " s; the time column must step evenly");
    }
  }
  return fps;
}

}  // namespace

std::string CsvRotationColumn(EulerOrder order, int i) {
  static constexpr char kAxisNames[3] = {'x', 'y', 'z'};
  return std::string("r") + kAxisNames[EulerAxis(order, i)] + "_deg";
}

Result<std::vector<std::string>> CsvJointNames(std::string_view text, std::string_view label) {
  CsvCursor cursor(text, label);
  std::vector<std::string> fields;
  bool got = false;
  MOTIONKB_RETURN_IF_ERROR(cursor.Next(fields, &got));
  if (!got) return Status::InvalidArgument(std::string(label) + ": the table is empty");
  auto header = ParseHeader(fields, cursor);
  if (!header.ok()) return header.status();
  std::vector<std::string> names;
  if (header->layout == CsvLayout::kWide) {
    for (const auto& joint : header->wide) names.push_back(joint.name);
    return names;
  }
  std::unordered_map<std::string, bool> seen;
  int64_t first_frame = -1;
  while (true) {
    MOTIONKB_RETURN_IF_ERROR(cursor.Next(fields, &got));
    if (!got) break;
    if (fields.size() != 9)
      return cursor.Error("expected 9 fields, found " + std::to_string(fields.size()));
    int64_t frame = 0;
    MOTIONKB_RETURN_IF_ERROR(ParseFrame(fields[0], cursor, &frame));
    if (first_frame < 0) first_frame = frame;
    if (frame != first_frame) break;  // the first frame lists every joint
    if (seen.emplace(fields[2], true).second) names.push_back(fields[2]);
  }
  if (names.empty()) return Status::InvalidArgument(std::string(label) + ": the table has no rows");
  return names;
}

Result<ImportedMotion> ParseCsvTable(std::string_view text, std::string_view label,
                                     const Skeleton& skeleton, const CsvImportOptions& options) {
  MOTIONKB_RETURN_IF_ERROR(skeleton.Validate());
  CsvCursor cursor(text, label);
  std::vector<std::string> fields;
  bool got = false;
  MOTIONKB_RETURN_IF_ERROR(cursor.Next(fields, &got));
  if (!got) return Status::InvalidArgument(std::string(label) + ": the table is empty");
  auto parsed_header = ParseHeader(fields, cursor);
  if (!parsed_header.ok()) return parsed_header.status();
  const Header& header = *parsed_header;

  // The skeleton joint of each wide column group.
  std::vector<int> wide_joint(header.wide.size(), -1);
  for (size_t w = 0; w < header.wide.size(); ++w) {
    wide_joint[w] = skeleton.FindJoint(header.wide[w].name);
    if (wide_joint[w] < 0) {
      return cursor.Error("joint '" + header.wide[w].name + "' is not in skeleton '" +
                          skeleton.name + "'");
    }
  }

  ImportedMotion motion;
  motion.skeleton = skeleton;
  Clip& clip = motion.clip;
  ClipBuilder builder(skeleton, header, cursor, clip);
  int64_t rows = 0;
  while (true) {
    MOTIONKB_RETURN_IF_ERROR(cursor.Next(fields, &got));
    if (!got) break;
    if (++rows > options.max_rows) {
      return cursor.Error("more than " + std::to_string(options.max_rows) + " rows");
    }
    if (fields.size() != header.columns) {
      return cursor.Error("expected " + std::to_string(header.columns) + " fields, found " +
                          std::to_string(fields.size()));
    }
    int64_t frame = 0;
    double time = 0.0;
    MOTIONKB_RETURN_IF_ERROR(ParseFrame(fields[0], cursor, &frame));
    MOTIONKB_RETURN_IF_ERROR(ParseNumber(fields[1], "a time in seconds", cursor, &time));
    MOTIONKB_RETURN_IF_ERROR(header.layout == CsvLayout::kLong
                                 ? builder.LongRow(fields, frame, time)
                                 : builder.WideRow(fields, frame, time, wide_joint));
  }
  MOTIONKB_RETURN_IF_ERROR(builder.Finish(label));
  const int frames = clip.frame_count();
  auto fps = FrameRate(builder.times(), options.fps, label);
  if (!fps.ok()) return fps.status();
  clip.fps = *fps;
  if (Status s = options.limits.CheckFps(clip.fps, std::string(label) + ": the time column");
      !s.ok()) {
    return s;
  }
  if (Status s = options.limits.CheckFrames(frames, skeleton.joint_count(), label); !s.ok()) {
    return s;
  }
  clip.translations = builder.TakeTranslations();
  const fs::path file(std::string{label});
  clip.name = file.stem().string();
  clip.source_file = file.filename().string();
  clip.content_hash = ContentHash(text);
  Status valid = clip.Validate(motion.skeleton);
  if (!valid.ok()) return Status::InvalidArgument(std::string(label) + ": " + valid.message());
  return motion;
}

}  // namespace motionkb
