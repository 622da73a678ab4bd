#include "motion/feet.h"

#include <cctype>
#include <vector>

namespace motionkb {
namespace {

// Lower-case words of a joint name, split at non-alphanumerics, at lower-to-upper case
// changes ("LeftFoot" -> left foot), before the last capital of a capital run followed by a
// lower-case letter ("LFoot" -> l foot) and between letters and digits.
std::vector<std::string> Words(std::string_view name) {
  std::vector<std::string> words;
  std::string word;
  auto flush = [&] {
    if (!word.empty()) words.push_back(std::move(word));
    word.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (!std::isalnum(c)) {
      flush();
      continue;
    }
    if (!word.empty()) {
      const unsigned char prev = static_cast<unsigned char>(name[i - 1]);
      const bool next_lower =
          i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
      if ((std::islower(prev) && std::isupper(c)) ||
          (std::isupper(prev) && std::isupper(c) && next_lower) ||
          (std::isdigit(prev) != 0) != (std::isdigit(c) != 0)) {
        flush();
      }
    }
    word += static_cast<char>(std::tolower(c));
  }
  flush();
  return words;
}

bool StartsWith(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

bool Contains(std::string_view s, std::string_view part) {
  return s.find(part) != std::string_view::npos;
}

bool IsToeWord(std::string_view w) { return Contains(w, "toe") || w == "ball"; }
bool IsFootWord(std::string_view w) { return Contains(w, "foot") || Contains(w, "ankle"); }

// A word with a one-letter side glued on: "lfoot", "rtoe", "lankle".
bool GluedSide(std::string_view w, char side) {
  if (w.size() < 2 || w[0] != side) return false;
  const std::string_view rest = w.substr(1);
  return IsToeWord(rest) || IsFootWord(rest) || rest == "hip" || rest == "leg";
}

int Depth(const Skeleton& skeleton, int joint) {
  int depth = 0;
  for (int j = joint; j > 0; j = skeleton.joints[j].parent) ++depth;
  return depth;
}

bool IsBelow(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = skeleton.joints[joint].parent; j >= 0; j = skeleton.joints[j].parent) {
    if (j == ancestor) return true;
  }
  return false;
}

int CommonAncestor(const Skeleton& skeleton, int a, int b) {
  std::vector<bool> above_a(skeleton.joints.size(), false);
  for (int j = a; j >= 0; j = skeleton.joints[j].parent) above_a[j] = true;
  for (int j = b; j >= 0; j = skeleton.joints[j].parent) {
    if (above_a[j]) return j;
  }
  return -1;
}

// The hip of a leg: the foot's grandparent when it lies below the pelvis, else the child of
// the pelvis on the way to the foot (or the foot itself when it hangs off the pelvis).
int HipOf(const Skeleton& skeleton, int foot, int pelvis) {
  const int knee = skeleton.joints[foot].parent;
  const int grandparent = knee >= 0 ? skeleton.joints[knee].parent : -1;
  if (grandparent >= 0 && grandparent != pelvis && IsBelow(skeleton, grandparent, pelvis)) {
    return grandparent;
  }
  int j = foot;
  while (j >= 0 && skeleton.joints[j].parent != pelvis) j = skeleton.joints[j].parent;
  return j >= 0 ? j : foot;
}

// The shallowest joint below `foot` whose name is a toe's (any side), or -1.
int ToeBelow(const Skeleton& skeleton, int foot) {
  int best = -1;
  for (int j = foot + 1; j < skeleton.joint_count(); ++j) {
    if (!NameIsToe(skeleton.joints[j].name) || !IsBelow(skeleton, j, foot)) continue;
    if (best < 0 || Depth(skeleton, j) < Depth(skeleton, best)) best = j;
  }
  return best;
}

// The shallowest joint named like a foot of `side`, or -1.
int FootOf(const Skeleton& skeleton, Side side) {
  int best = -1;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    Side named;
    if (!NameIsFoot(skeleton.joints[j].name) || !NameSide(skeleton.joints[j].name, &named) ||
        named != side) {
      continue;
    }
    if (best < 0 || Depth(skeleton, j) < Depth(skeleton, best)) best = j;
  }
  return best;
}

void Complete(const Skeleton& skeleton, SkeletonFeet& feet) {
  feet.pelvis = CommonAncestor(skeleton, feet.left.foot, feet.right.foot);
  feet.left.hip = HipOf(skeleton, feet.left.foot, feet.pelvis);
  feet.right.hip = HipOf(skeleton, feet.right.foot, feet.pelvis);
}

}  // namespace

const char* FeetSourceName(FeetSource source) {
  switch (source) {
    case FeetSource::kNone:
      return "none";
    case FeetSource::kNames:
      return "names";
    case FeetSource::kOverride:
      return "override";
  }
  return "none";
}

bool NameSide(std::string_view name, Side* side) {
  bool left = false, right = false;
  for (const std::string& w : Words(name)) {
    if (w == "l" || StartsWith(w, "left") || GluedSide(w, 'l')) left = true;
    if (w == "r" || StartsWith(w, "right") || GluedSide(w, 'r')) right = true;
  }
  if (left == right) return false;
  *side = left ? Side::kLeft : Side::kRight;
  return true;
}

bool NameIsToe(std::string_view name) {
  for (const std::string& w : Words(name)) {
    if (IsToeWord(w)) return true;
  }
  return false;
}

bool NameIsFoot(std::string_view name) {
  if (NameIsToe(name)) return false;
  for (const std::string& w : Words(name)) {
    if (IsFootWord(w)) return true;
  }
  return false;
}

SkeletonFeet DetectFeet(const Skeleton& skeleton) {
  SkeletonFeet feet;
  feet.left.foot = FootOf(skeleton, Side::kLeft);
  feet.right.foot = FootOf(skeleton, Side::kRight);
  if (feet.left.foot < 0 || feet.right.foot < 0) {
    feet.left = feet.right = {};
    feet.note = std::string("no joint is named like a ") +
                (feet.left.foot < 0 && feet.right.foot < 0 ? "left or right"
                 : feet.left.foot < 0                      ? "left"
                                                           : "right") +
                " foot (Foot_L, LeftFoot, l_ankle, ...); set them with 'motionkb feet'";
    return feet;
  }
  if (IsBelow(skeleton, feet.left.foot, feet.right.foot) ||
      IsBelow(skeleton, feet.right.foot, feet.left.foot)) {
    const std::string left = skeleton.joints[feet.left.foot].name;
    const std::string right = skeleton.joints[feet.right.foot].name;
    feet = {};
    feet.note = "the joints named like feet ('" + left + "', '" + right +
                "') lie on one chain; set them with 'motionkb feet'";
    return feet;
  }
  feet.left.toe = ToeBelow(skeleton, feet.left.foot);
  feet.right.toe = ToeBelow(skeleton, feet.right.foot);
  feet.source = FeetSource::kNames;
  Complete(skeleton, feet);
  return feet;
}

Result<SkeletonFeet> FeetFromOverride(const Skeleton& skeleton, const FeetOverride& names) {
  const std::string label = "skeleton #" + std::to_string(skeleton.id) +
                            (skeleton.name.empty() ? "" : " '" + skeleton.name + "'");
  auto find = [&](const std::string& name, const char* what, bool optional) -> Result<int> {
    if (name.empty()) {
      if (optional) return -1;
      return Status::InvalidArgument(std::string("the ") + what + " joint is not given");
    }
    const int j = skeleton.FindJoint(name);
    if (j < 0) {
      return Status::InvalidArgument(label + " has no joint '" + name + "' (given as the " + what +
                                     ")");
    }
    return j;
  };
  SkeletonFeet feet;
  auto left_foot = find(names.left_foot, "left foot", false);
  if (!left_foot.ok()) return left_foot.status();
  auto right_foot = find(names.right_foot, "right foot", false);
  if (!right_foot.ok()) return right_foot.status();
  auto left_toe = find(names.left_toe, "left toe", true);
  if (!left_toe.ok()) return left_toe.status();
  auto right_toe = find(names.right_toe, "right toe", true);
  if (!right_toe.ok()) return right_toe.status();
  feet.left = {*left_foot, *left_toe, -1};
  feet.right = {*right_foot, *right_toe, -1};
  if (feet.left.foot == feet.right.foot) {
    return Status::InvalidArgument("the left and right foot are both '" + names.left_foot + "'");
  }
  if (IsBelow(skeleton, feet.left.foot, feet.right.foot) ||
      IsBelow(skeleton, feet.right.foot, feet.left.foot)) {
    return Status::InvalidArgument("the feet '" + names.left_foot + "' and '" + names.right_foot +
                                   "' lie on one chain of " + label);
  }
  if (feet.left.toe >= 0 && !IsBelow(skeleton, feet.left.toe, feet.left.foot)) {
    return Status::InvalidArgument("the left toe '" + names.left_toe +
                                   "' is not below the left foot '" + names.left_foot + "'");
  }
  if (feet.right.toe >= 0 && !IsBelow(skeleton, feet.right.toe, feet.right.foot)) {
    return Status::InvalidArgument("the right toe '" + names.right_toe +
                                   "' is not below the right foot '" + names.right_foot + "'");
  }
  feet.source = FeetSource::kOverride;
  Complete(skeleton, feet);
  return feet;
}

Result<SkeletonFeet> ResolveFeet(const Skeleton& skeleton, const FeetOverride* override_names) {
  if (override_names != nullptr) return FeetFromOverride(skeleton, *override_names);
  return DetectFeet(skeleton);
}

}  // namespace motionkb
