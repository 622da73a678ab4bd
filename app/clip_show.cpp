#include "app/clip_show.h"

namespace motionkb {

Result<ClipDetail> ShowClip(Library& library, const ClipShowRequest& request) {
  ClipDetail detail;
  auto info = library.FindClip(request.clip);
  if (!info.ok()) return info.status();
  detail.info = std::move(info).value();
  auto revision = library.CurrentRevision(detail.info.id);
  if (!revision.ok()) return revision.status();
  detail.revision = *revision;
  auto skeleton = library.GetSkeleton(detail.info.skeleton_id);
  if (!skeleton.ok()) return skeleton.status();
  detail.skeleton = std::move(skeleton).value();
  auto skeletons = library.ListSkeletons();
  if (!skeletons.ok()) return skeletons.status();
  for (const SkeletonInfo& s : *skeletons) {
    if (s.id == detail.skeleton.id) detail.skeleton_clip_count = s.clip_count;
  }
  // Unknown feet are part of the answer (analysis says why it found no gait), not a failure.
  auto feet = library.FeetOf(detail.skeleton);
  if (feet.ok()) {
    detail.feet = std::move(feet).value();
  } else {
    detail.feet_error = feet.status().message();
  }
  auto analysis = library.GetClipAnalysis(detail.info.id);
  if (analysis.ok()) {
    detail.analysis = std::move(analysis).value();
  } else if (analysis.status().code() != StatusCode::kNotFound) {
    return analysis.status();
  }
  return detail;
}

}  // namespace motionkb
