#pragma once
// A clip POST /v1/blend computed (synth, transition, fit_steps) on its way out: stored under
// save_as by an author, or answered as JSON facts with the clip, or as a BVH or GLB file.

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "api/service/problem.h"
#include "api/service/request_bodies.h"
#include "api/service/server_internal.h"
#include "app/library_export.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// A computed clip on its way out of POST /v1/blend.
struct MadeClip {
  const char* operation;     // "synth", "transition", "fit_steps"
  const Skeleton* skeleton;  // stored (id set)
  Clip clip;                 // named; its tags and description are kept when saved
  nlohmann::json facts;      // the operation's facts, answered with the clip
  std::map<std::string, std::string> file_headers;  // facts answered beside a BVH or GLB file
  const char* long_field;  // the field to name when the clip is too long for JSON
};

// A saved clip's 400 or 409 naming the save_as field the library refused.
Problem SaveProblem(const Status& status);

// The caller may store clips (author or admin): 401 or 403 naming save_as otherwise.
Problem RequireAuthorForSave(const Service::Impl::Call& call);

// Answers a computed clip: stored under save_as (201, Location; the facts and the stored clip's
// record), else the facts with the clip as JSON, or the clip as a file in `format` with the
// file headers.
Problem AnswerMadeClip(Service::Impl& impl, Service::Impl::Call& call,
                       const std::optional<SaveAs>& save, ExportFormat format, MadeClip made);

}  // namespace motionkb
