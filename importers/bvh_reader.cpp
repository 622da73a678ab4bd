#include "importers/bvh_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <unordered_set>
#include <utility>

#include "base/angles.h"
#include "base/content_hash.h"
#include "base/file_bytes.h"
#include "base/float_text.h"
#include "base/utf8.h"
#include "motion/feet.h"
#include "motion/skeleton_measures.h"

namespace motionkb {
namespace {

// base/angles.h's kDeg as a float: the same float as pi / 180 computed in floats.
constexpr float kDegreesToRadians = static_cast<float>(kDeg);

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
bool IsLineSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// "'TOKEN'" with unprintable bytes escaped and long tokens cut, or "end of file".
std::string Quote(std::string_view token) {
  if (token.empty()) return "end of file";
  std::string out = "'";
  const size_t shown = std::min<size_t>(token.size(), 32);
  for (size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  if (token.size() > shown) out += "...";
  return out + "'";
}

// Walks the HIERARCHY section token by token, counting lines.
class Cursor {
 public:
  Cursor(std::string_view text, std::string_view label) : text_(text), label_(label) {}

  // The next white-space separated token (empty at the end); does not consume it.
  std::string_view Peek() {
    SkipSpace();
    size_t end = pos_;
    while (end < text_.size() && !IsSpace(text_[end])) ++end;
    return text_.substr(pos_, end - pos_);
  }
  std::string_view Next() {
    std::string_view token = Peek();
    pos_ += token.size();
    return token;
  }
  // The rest of the current line, trimmed (for joint names, which may contain spaces).
  std::string_view RestOfLine() {
    while (pos_ < text_.size() && IsLineSpace(text_[pos_])) ++pos_;
    size_t end = pos_;
    while (end < text_.size() && text_[end] != '\n') ++end;
    std::string_view rest = text_.substr(pos_, end - pos_);
    while (!rest.empty() && IsSpace(rest.back())) rest.remove_suffix(1);
    pos_ += rest.size();
    return rest;
  }
  // "file:line: expected X, found Y" at the line of the next token.
  Status Expected(std::string_view what) {
    std::string_view found = Peek();
    return Error("expected " + std::string(what) + ", found " + Quote(found));
  }
  Status Error(const std::string& message) const {
    return Status::InvalidArgument(std::string(label_) + ":" + std::to_string(line_) + ": " +
                                   message);
  }
  Status Expect(std::string_view keyword) {
    if (Peek() != keyword) return Expected("'" + std::string(keyword) + "'");
    Next();
    return Status::Ok();
  }
  template <class T>
  Status Number(std::string_view what, T* out) {
    std::string_view token = Peek();
    const char* begin = token.data();
    const char* end = token.data() + token.size();
    if (begin != end && *begin == '+') {
      ++begin;
      if (begin != end && *begin == '-') return Expected(what);  // "+-5" is not a number
    }
    auto [ptr, ec] = std::from_chars(begin, end, *out);
    if (token.empty() || ec != std::errc() || ptr != end) return Expected(what);
    if constexpr (std::is_floating_point_v<T>) {
      if (!std::isfinite(*out)) return Expected(what);
    }
    Next();
    return Status::Ok();
  }

  size_t position() const { return pos_; }
  int line() const { return line_; }

 private:
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::string_view label_;
  size_t pos_ = 0;
  int line_ = 1;
};

struct ChannelName {
  std::string_view name;
  bool rotation;
  int axis;
};
constexpr ChannelName kChannelNames[] = {
    {"Xposition", false, 0}, {"Yposition", false, 1}, {"Zposition", false, 2},
    {"Xrotation", true, 0},  {"Yrotation", true, 1},  {"Zrotation", true, 2},
};

// Z-up to Y-up: a rotation of -90 degrees about X maps (x, y, z) to (x, z, -y).
const glm::quat kZUpToYUp = glm::angleAxis(-3.14159265358979323846f / 2.0f, glm::vec3(1, 0, 0));

void ConvertZUpToYUp(ImportedMotion& motion) {
  const glm::quat r = kZUpToYUp;
  const glm::quat r_inv = glm::conjugate(r);
  for (Joint& joint : motion.skeleton.joints) joint.offset = r * joint.offset;
  for (EndSite& site : motion.skeleton.end_sites) site.offset = r * site.offset;
  for (glm::vec3& p : motion.clip.root_positions) p = r * p;
  for (glm::vec3& t : motion.clip.translations) t = r * t;
  for (glm::quat& q : motion.clip.rotations) q = r * q * r_inv;
}

}  // namespace

float SizeRuleUnitScale(const Skeleton& skeleton) {
  // down[j]: the longest path from joint j down to a leaf below it; best: the longest
  // leaf-to-leaf path found so far, through a joint with at least two branches.
  const int n = skeleton.joint_count();
  std::vector<float> down(n, 0.0f), first(n, -1.0f), second(n, -1.0f);
  auto offer = [&](int joint, float branch) {
    if (branch > first[joint]) {
      second[joint] = first[joint];
      first[joint] = branch;
    } else if (branch > second[joint]) {
      second[joint] = branch;
    }
  };
  for (const EndSite& site : skeleton.end_sites) offer(site.parent, glm::length(site.offset));
  float best = 0.0f;
  for (int j = n - 1; j >= 0; --j) {
    down[j] = std::max(first[j], 0.0f);
    if (second[j] >= 0.0f) best = std::max(best, first[j] + second[j]);
    if (j > 0) offer(skeleton.joints[j].parent, down[j] + glm::length(skeleton.joints[j].offset));
  }
  if (best == 0.0f) best = down[0];  // an unbranched chain: its length
  if (best < 10.0f) return 1.0f;
  if (best < 1000.0f) return 0.01f;
  return 0.001f;
}

namespace {

struct UnitCandidate {
  float metres_per_unit;
  // The rarer units: added to the score (they must fit clearly better), and taken only on the
  // evidence of a human (feet found and legs of human length), never for a figure without feet.
  bool rare;
};
constexpr double kRarePenalty = 0.2;
constexpr UnitCandidate kUnitCandidates[] = {
    {1.0f, false},
    {0.01f, false},
    {0.001f, false},
    {0.0254f, true},
    {static_cast<float>(0.0254 / 0.45), true},
    {0.3048f, true},
};
constexpr double kMinHeight = 1.0, kMaxHeight = 2.3, kTypicalHeight = 1.7;  // m
constexpr double kMinLeg = 0.4, kMaxLeg = 1.3, kTypicalLeg = 0.9;           // m

std::string Metres(double metres) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g m", metres);
  return text;
}

}  // namespace

std::string UnitName(float metres_per_unit) {
  for (const auto& [scale, name] :
       {std::pair{1.0f, "m"}, std::pair{0.01f, "cm"}, std::pair{0.001f, "mm"},
        std::pair{0.0254f, "inch"}, std::pair{static_cast<float>(0.0254 / 0.45), "CMU unit"},
        std::pair{0.3048f, "foot"}}) {
    if (metres_per_unit == scale) return name;
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.6g m", metres_per_unit);
  return text;
}

UnitGuess GuessUnit(const Skeleton& skeleton) {
  UnitGuess guess;
  const SkeletonFeet feet = DetectFeet(skeleton);
  // The body below the pelvis: a static root above it may sit anywhere (Bandai's joint_Root at
  // the origin, the hips' rest offset where the take starts).
  guess.height = RestHeight(skeleton, feet.found() ? feet.pelvis : 0);
  guess.leg = RestLegLength(skeleton, feet);
  double best = std::numeric_limits<double>::infinity();
  for (const UnitCandidate& c : kUnitCandidates) {
    const double height = guess.height * c.metres_per_unit;
    const double leg = guess.leg * c.metres_per_unit;
    if (height < kMinHeight || height > kMaxHeight) continue;
    if (feet.found() && (leg < kMinLeg || leg > kMaxLeg)) continue;
    if (c.rare && !feet.found()) continue;
    double score = std::abs(std::log(height / kTypicalHeight)) + (c.rare ? kRarePenalty : 0.0);
    if (feet.found()) score += std::abs(std::log(leg / kTypicalLeg));
    if (score < best) {
      best = score;
      guess.metres_per_unit = c.metres_per_unit;
      guess.plausible = true;
    }
  }
  if (!guess.plausible) {
    guess.metres_per_unit = SizeRuleUnitScale(skeleton);
    char measured[160];
    std::snprintf(measured, sizeof measured, "the rest pose is %.4g units tall", guess.height);
    std::string note = measured;
    if (feet.found()) {
      std::snprintf(measured, sizeof measured, " with legs of %.4g units", guess.leg);
      note += measured;
    }
    note += feet.found()
                ? ", a plausible human in none of m, cm, mm, inch, CMU unit, foot (1.0-2.3 m "
                  "tall, legs 0.4-1.3 m)"
                : ", a plausible human in none of m, cm, mm (1.0-2.3 m tall; without feet found "
                  "by name inches, CMU units and feet are not considered)";
    note += "; read as " + UnitName(guess.metres_per_unit) + " (" +
            Metres(guess.height * guess.metres_per_unit) +
            " tall); give --scale METRES_PER_UNIT if that is wrong";
    guess.note = std::move(note);
  }
  guess.unit = UnitName(guess.metres_per_unit);
  return guess;
}

float DetectUnitScale(const Skeleton& skeleton) { return GuessUnit(skeleton).metres_per_unit; }

Result<ImportedMotion> BvhReader::ReadFile(const std::string& path,
                                           const BvhImportOptions& options) {
  // A folder opens, but ftell then reports a huge size that resize() throws on.
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  file_bytes_ = std::move(bytes).value();

  auto motion = Parse(file_bytes_, path, options);
  if (!motion.ok()) return motion;
  const std::filesystem::path fs_path(path);
  motion->clip.name = fs_path.stem().string();
  motion->clip.source_file = fs_path.filename().string();
  motion->clip.content_hash = ContentHash(file_bytes_);
  // A BVH file names no rig: the skeleton is called after its root joint ("Hips"), not after
  // whichever file happened to be imported first (`motionkb skeleton rename` renames it).
  motion->skeleton.name = motion->skeleton.joints.front().name;
  return motion;
}

// What one Parse call carries between its steps.
struct BvhReader::ParseState {
  ParseState(std::string_view text, std::string_view label)
      : text(text), label(label), in(text, label) {}

  std::string_view text;
  std::string_view label;
  Cursor in;
  ImportedMotion motion;
  // The HIERARCHY's facts.
  std::unordered_set<std::string_view> names;
  int value_count = 0;
  bool has_non_root_positions = false;
  bool in_end_site = false;
  int end_site_line = 0;
  // The MOTION header's.
  int64_t frames = 0;
  double frame_time = 0.0;
  float scale = 1.0f;  // metres per source unit, once the units are known
  // The frame lines': the line being read.
  int line = 0;

  Status LineError(const std::string& message) const {
    return Status::InvalidArgument(std::string(label) + ":" + std::to_string(line) + ": " +
                                   message);
  }
};

Result<ImportedMotion> BvhReader::Parse(std::string_view text, std::string_view label,
                                        const BvhImportOptions& options) {
  channels_.clear();
  open_joints_.clear();
  ParseState state(text, label);
  MOTIONKB_RETURN_IF_ERROR(ReadHierarchy(state, options.limits));
  MOTIONKB_RETURN_IF_ERROR(ReadMotionHeader(state, options.limits));
  MOTIONKB_RETURN_IF_ERROR(ApplyUnits(state, options.scale));
  MOTIONKB_RETURN_IF_ERROR(ReadFrames(state));
  if (options.up == UpAxis::kZ) ConvertZUpToYUp(state.motion);
  return std::move(state.motion);
}

Status BvhReader::ReadHierarchy(ParseState& state, const WorkLimits& limits) {
  Cursor& in = state.in;
  Skeleton& skeleton = state.motion.skeleton;
  MOTIONKB_RETURN_IF_ERROR(in.Expect("HIERARCHY"));
  if (in.Peek() != "ROOT") return in.Expected("'ROOT'");
  // Each iteration reads one of: ROOT/JOINT name {, End Site {, OFFSET, CHANNELS, }.
  while (true) {
    std::string_view token = in.Peek();
    if (token == "ROOT" || token == "JOINT") {
      MOTIONKB_RETURN_IF_ERROR(ReadJoint(state, limits));
    } else if (token == "End") {
      if (state.in_end_site) return in.Expected("'}' closing the End Site");
      if (open_joints_.empty()) return in.Expected("'MOTION'");
      in.Next();
      MOTIONKB_RETURN_IF_ERROR(in.Expect("Site"));
      state.end_site_line = in.line();
      MOTIONKB_RETURN_IF_ERROR(in.Expect("{"));
      state.in_end_site = true;
      skeleton.end_sites.push_back({open_joints_.back(), glm::vec3(0.0f)});
    } else if (token == "OFFSET") {
      if (open_joints_.empty()) return in.Expected("'MOTION'");
      in.Next();
      glm::vec3 offset;
      for (int a = 0; a < 3; ++a)
        MOTIONKB_RETURN_IF_ERROR(in.Number("an OFFSET number", &offset[a]));
      if (state.in_end_site) {
        skeleton.end_sites.back().offset = offset;
      } else {
        skeleton.joints[open_joints_.back()].offset = offset;
      }
    } else if (token == "CHANNELS") {
      MOTIONKB_RETURN_IF_ERROR(ReadChannels(state));
    } else if (token == "}") {
      in.Next();
      if (state.in_end_site) {
        state.in_end_site = false;
      } else if (open_joints_.empty()) {
        return in.Error("unexpected '}' with no joint open");
      } else {
        open_joints_.pop_back();
      }
    } else if (token == "MOTION") {
      if (state.in_end_site) {
        return in.Error("expected '}' closing the End Site opened on line " +
                        std::to_string(state.end_site_line) + ", found 'MOTION'");
      }
      if (!open_joints_.empty()) {
        return in.Error("expected '}' closing joint " +
                        Quote(skeleton.joints[open_joints_.back()].name) + ", found 'MOTION'");
      }
      in.Next();
      break;
    } else {
      if (open_joints_.empty()) return in.Expected("'MOTION'");
      return in.Expected("'JOINT', 'End Site', 'OFFSET', 'CHANNELS' or '}'");
    }
  }
  if (state.value_count == 0) {
    return in.Error("no joint has channels, so there is no motion to read");
  }
  return Status::Ok();
}

Status BvhReader::ReadJoint(ParseState& state, const WorkLimits& limits) {
  Cursor& in = state.in;
  Skeleton& skeleton = state.motion.skeleton;
  const std::string_view token = in.Peek();
  if (state.in_end_site) return in.Expected("'}' closing the End Site");
  const bool is_root = token == "ROOT";
  if (is_root != skeleton.joints.empty()) {
    return skeleton.joints.empty() ? in.Expected("'ROOT'")
                                   : in.Error(
                                         "a second ROOT; only one skeleton per file "
                                         "is supported");
  }
  if (!is_root && open_joints_.empty()) return in.Expected("'MOTION'");
  in.Next();
  std::string_view name = in.RestOfLine();
  // Some writers put the brace on the joint's line: "JOINT Spine {".
  const bool brace_on_line = !name.empty() && name.back() == '{';
  if (brace_on_line) {
    name.remove_suffix(1);
    while (!name.empty() && IsSpace(name.back())) name.remove_suffix(1);
  }
  if (name.empty()) return in.Error("expected a joint name after " + std::string(token));
  if (!state.names.insert(name).second) {
    return in.Error("duplicate joint name " + Quote(name));
  }
  if (Status s = limits.CheckJoints(static_cast<int64_t>(skeleton.joints.size()) + 1, "HIERARCHY");
      !s.ok()) {
    return in.Error(s.message());
  }
  // The library's text rule (base/utf8.h), with the line the name is on.
  if (Status s = CheckUtf8(name, "joint name " + QuoteForMessage(name)); !s.ok()) {
    return in.Error(s.message());
  }
  Joint joint;
  joint.name = std::string(name);
  joint.parent = open_joints_.empty() ? -1 : open_joints_.back();
  open_joints_.push_back(static_cast<int>(skeleton.joints.size()));
  skeleton.joints.push_back(std::move(joint));
  channels_.emplace_back();
  if (!brace_on_line) MOTIONKB_RETURN_IF_ERROR(in.Expect("{"));
  return Status::Ok();
}

Status BvhReader::ReadChannels(ParseState& state) {
  Cursor& in = state.in;
  if (open_joints_.empty()) return in.Expected("'MOTION'");
  if (state.in_end_site) return in.Error("an End Site cannot have CHANNELS");
  in.Next();
  int count = 0;
  MOTIONKB_RETURN_IF_ERROR(in.Number("a channel count from 0 to 6", &count));
  if (count < 0 || count > 6) {
    return in.Error("expected a channel count from 0 to 6, found " + std::to_string(count));
  }
  const int joint = open_joints_.back();
  JointChannels& channels = channels_[joint];
  channels = JointChannels{};
  channels.first_value = state.value_count;
  bool seen[6] = {};
  for (int c = 0; c < count; ++c) {
    std::string_view name = in.Peek();
    int which = -1;
    for (int k = 0; k < 6; ++k) {
      if (kChannelNames[k].name == name) which = k;
    }
    if (which < 0) {
      return in.Expected(
          "a channel name (Xposition, Yposition, Zposition, Xrotation, "
          "Yrotation, Zrotation)");
    }
    if (seen[which]) return in.Error("channel " + Quote(name) + " appears twice");
    seen[which] = true;
    in.Next();
    const ChannelName& channel = kChannelNames[which];
    if (channel.rotation) {
      channels.rotation_axis[channels.rotation_count] = channel.axis;
      channels.rotation_value[channels.rotation_count] = state.value_count;
      ++channels.rotation_count;
    } else {
      channels.position[channel.axis] = state.value_count;
      if (joint != 0) state.has_non_root_positions = true;
    }
    ++state.value_count;
  }
  return Status::Ok();
}

Status BvhReader::ReadMotionHeader(ParseState& state, const WorkLimits& limits) {
  Cursor& in = state.in;
  MOTIONKB_RETURN_IF_ERROR(in.Expect("Frames:"));
  int64_t& frames = state.frames;
  MOTIONKB_RETURN_IF_ERROR(in.Number("a whole number of frames", &frames));
  if (frames < 1) return in.Error("Frames: " + std::to_string(frames) + " is below 1");
  if (Status s =
          limits.CheckFrames(static_cast<double>(frames),
                             static_cast<int64_t>(state.motion.skeleton.joints.size()), "Frames");
      !s.ok()) {
    return in.Error(s.message());
  }
  MOTIONKB_RETURN_IF_ERROR(in.Expect("Frame"));
  MOTIONKB_RETURN_IF_ERROR(in.Expect("Time:"));
  double& frame_time = state.frame_time;
  MOTIONKB_RETURN_IF_ERROR(in.Number("a frame time in seconds", &frame_time));
  if (!(frame_time > 0.0) || frame_time > 3600.0) {
    return in.Error("Frame Time must be positive seconds, found " + std::to_string(frame_time));
  }
  if (Status s = limits.CheckFps(1.0 / frame_time, "Frame Time"); !s.ok()) {
    return in.Error(s.message());
  }
  // Each value needs at least one digit and one separator, so a count the bytes cannot hold
  // is caught before anything is allocated.
  const size_t remaining = state.text.size() - in.position();
  const uint64_t max_lines = (remaining + 1) / (2 * static_cast<uint64_t>(state.value_count));
  if (static_cast<uint64_t>(frames) > max_lines) {
    return in.Error("Frames: " + std::to_string(frames) + " but the rest of the file holds at " +
                    "most " + std::to_string(max_lines) + " frame lines of " +
                    std::to_string(state.value_count) + " values (truncated file?)");
  }
  return Status::Ok();
}

// The skeleton checked, the unit chosen (given, or guessed from the rest pose) and the offsets
// scaled to metres.
Status BvhReader::ApplyUnits(ParseState& state, float requested_scale) {
  ImportedMotion& motion = state.motion;
  Skeleton& skeleton = motion.skeleton;
  Status valid = skeleton.Validate();
  if (!valid.ok())
    return Status::InvalidArgument(std::string(state.label) + ": " + valid.message());
  float scale = requested_scale;
  if (scale == 0.0f) {
    UnitGuess guess = GuessUnit(skeleton);
    scale = guess.metres_per_unit;
    motion.scale_detected = true;
    if (!guess.plausible) motion.notes.push_back(std::move(guess.note));
  } else if (!(scale > 0.0f) || !std::isfinite(scale)) {
    return Status::InvalidArgument("scale must be a positive number of metres per unit");
  }
  skeleton.unit_scale = scale;
  motion.unit = UnitName(scale);
  for (Joint& joint : skeleton.joints) joint.offset *= scale;
  for (EndSite& site : skeleton.end_sites) site.offset *= scale;
  state.scale = scale;
  return Status::Ok();
}

// The frames: one line each, values parsed in place into a reused buffer.
Status BvhReader::ReadFrames(ParseState& state) {
  const Cursor& in = state.in;
  const Skeleton& skeleton = state.motion.skeleton;
  Clip& clip = state.motion.clip;
  const int64_t frames = state.frames;
  const int value_count = state.value_count;
  const int joints = skeleton.joint_count();
  clip.joint_count = joints;
  // Snap 0.0333333 to exactly 30 fps: files print the frame time with few digits.
  double fps = 1.0 / state.frame_time;
  if (std::abs(fps - std::round(fps)) < 1e-4 * fps) fps = std::round(fps);
  clip.fps = fps;
  clip.root_positions.resize(frames);
  clip.rotations.resize(static_cast<size_t>(frames) * joints);
  if (state.has_non_root_positions) clip.translations.resize(static_cast<size_t>(frames) * joints);
  values_.resize(value_count);

  // The first frame line starts after the Frame Time line.
  const char* p = state.text.data() + in.position();
  const char* const text_end = state.text.data() + state.text.size();
  while (p < text_end && *p != '\n') {
    if (!IsLineSpace(*p)) {
      return in.Error("expected the end of the Frame Time line, found " +
                      Quote(std::string_view(p, std::find_if(p, text_end, IsSpace) - p)));
    }
    ++p;
  }
  state.line = in.line();
  for (int64_t f = 0; f < frames;) {
    if (p >= text_end) {
      return state.LineError("expected frame " + std::to_string(f + 1) + " of " +
                             std::to_string(frames) +
                             ", found end of file (truncated MOTION section)");
    }
    ++p;  // the '\n' that ended the previous line
    ++state.line;
    const char* line_end = static_cast<const char*>(std::memchr(p, '\n', text_end - p));
    if (line_end == nullptr) line_end = text_end;
    const char* q = p;
    while (q < line_end && IsLineSpace(*q)) ++q;
    if (q == line_end) {  // a blank line between frames
      p = line_end;
      continue;
    }
    MOTIONKB_RETURN_IF_ERROR(ReadFrameValues(state, f, q, line_end));
    PoseFrame(state, f);
    p = line_end;
    ++f;
  }
  // Only white space may follow the last frame.
  while (p < text_end) {
    if (*p == '\n') {
      ++state.line;
    } else if (!IsLineSpace(*p)) {
      return state.LineError("expected the end of the file after " + std::to_string(frames) +
                             " frames (Frames: " + std::to_string(frames) + "), found more data " +
                             Quote(std::string_view(p, std::find_if(p, text_end, IsSpace) - p)));
    }
    ++p;
  }
  return Status::Ok();
}

// The values of frame `f`'s line [q, line_end) into values_: exactly value_count numbers.
Status BvhReader::ReadFrameValues(const ParseState& state, int64_t f, const char* q,
                                  const char* line_end) {
  const int value_count = state.value_count;
  float* const values = values_.data();
  for (int v = 0; v < value_count; ++v) {
    while (q < line_end && IsLineSpace(*q)) ++q;
    if (q == line_end) {
      return state.LineError("expected " + std::to_string(value_count) + " values on frame " +
                             std::to_string(f + 1) + ", found " + std::to_string(v));
    }
    const char* start = q;
    const char* next = ParseFloat(q, line_end, &values[v]);
    if (next == nullptr || (next < line_end && !IsLineSpace(*next)) || !std::isfinite(values[v])) {
      const char* token_end = std::find_if(start, line_end, IsLineSpace);
      return state.LineError("expected a number for value " + std::to_string(v + 1) + " of frame " +
                             std::to_string(f + 1) + ", found " +
                             Quote(std::string_view(start, token_end - start)));
    }
    q = next;
  }
  while (q < line_end && IsLineSpace(*q)) ++q;
  if (q != line_end) {
    int extra = 0;
    while (q < line_end) {
      ++extra;
      while (q < line_end && !IsLineSpace(*q)) ++q;
      while (q < line_end && IsLineSpace(*q)) ++q;
    }
    return state.LineError("expected " + std::to_string(value_count) + " values on frame " +
                           std::to_string(f + 1) + ", found " +
                           std::to_string(value_count + extra));
  }
  return Status::Ok();
}

// Channel values (values_) to the local pose of each joint in frame `f`.
void BvhReader::PoseFrame(ParseState& state, int64_t f) {
  const Skeleton& skeleton = state.motion.skeleton;
  Clip& clip = state.motion.clip;
  const int joints = skeleton.joint_count();
  const float* const values = values_.data();
  glm::quat* rotations = clip.rotations.data() + static_cast<size_t>(f) * joints;
  glm::vec3* translations = state.has_non_root_positions
                                ? clip.translations.data() + static_cast<size_t>(f) * joints
                                : nullptr;
  for (int j = 0; j < joints; ++j) {
    const JointChannels& ch = channels_[j];
    glm::quat q_joint(1.0f, 0.0f, 0.0f, 0.0f);
    for (int r = 0; r < ch.rotation_count; ++r) {
      const float half = values[ch.rotation_value[r]] * (0.5f * kDegreesToRadians);
      glm::quat axis_rotation(std::cos(half), 0.0f, 0.0f, 0.0f);
      axis_rotation[ch.rotation_axis[r]] = std::sin(half);
      q_joint = q_joint * axis_rotation;
    }
    rotations[j] = q_joint;
    glm::vec3 t = skeleton.joints[j].offset;
    for (int a = 0; a < 3; ++a) {
      if (ch.position[a] >= 0) t[a] = values[ch.position[a]] * state.scale;
    }
    if (j == 0) {
      clip.root_positions[f] = t;
    } else if (translations != nullptr) {
      translations[j] = t;
    }
  }
  if (translations != nullptr) translations[0] = glm::vec3(0.0f);
}

}  // namespace motionkb
