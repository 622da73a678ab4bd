#include "fuzz/fuzz_support.h"

#include <cstdio>
#include <cstdlib>

#include "importers/json_clip.h"

namespace motionkb::fuzz {

const Status& Report(const char* what, const Status& status) {
  static const bool verbose = [] {
    const char* value = std::getenv("MOTIONKB_FUZZ_VERBOSE");
    return value != nullptr && value[0] != '\0' && value[0] != '0';
  }();
  if (verbose) {
    std::fprintf(stderr, "fuzz: %s: %s\n", what,
                 status.ok() ? "ok" : status.message().substr(0, 300).c_str());
  }
  return status;
}

const Skeleton& HumanoidSkeleton() {
  static const Skeleton skeleton = [] {
    auto parsed = ParseJsonSkeleton(HumanoidSkeletonDocument(), "humanoid.skeleton.json");
    if (!parsed.ok()) {
      std::fprintf(stderr, "fuzz: the embedded humanoid skeleton does not parse: %s\n",
                   parsed.status().message().c_str());
      std::abort();
    }
    parsed->id = 1;
    return std::move(parsed).value();
  }();
  return skeleton;
}

Skeleton ChainSkeleton(const std::vector<std::string>& names) {
  Skeleton skeleton;
  skeleton.id = 2;
  skeleton.name = "chain";
  for (size_t i = 0; i < names.size(); ++i) {
    Joint joint;
    joint.name = names[i];
    joint.parent = static_cast<int>(i) - 1;
    joint.offset = glm::vec3(0.0f, i == 0 ? 1.0f : 0.1f, 0.0f);
    skeleton.joints.push_back(std::move(joint));
  }
  return skeleton;
}

}  // namespace motionkb::fuzz
