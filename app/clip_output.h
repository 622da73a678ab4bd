#pragma once
// Where a computed clip goes (synth, transition, fit-steps, retime): a file chosen by its
// extension (.bvh, .json, .glb, .gltf, .csv), and/or a new clip saved into the library. The
// one path every command that makes a clip uses.

#include <string>

#include "base/status.h"
#include "db/library.h"
#include "motion/clip.h"
#include "motion/skeleton.h"

namespace motionkb {

// The fields are what api/cli/cli_support.h AddClipOutputOptions fills from the flags.
struct ClipOutput {
  // Default member initializers let callers write {.path = p} under -Wextra.
  std::string path{};     // -o FILE; "" for none
  std::string save_as{};  // --save-as NAME: store the clip in the library under this name
  std::string group{};    // --group G: the saved clip's group
  bool replace = false;   // --replace: a saved clip replaces one of the same name
};

// A content hash for frames that came from no file: the hash of the frame arrays as they are in
// memory (a stored clip's content_hash when it was computed, not imported).
std::string FramesHash(const Clip& clip);

// kInvalidArgument when neither a file nor --save-as is given, or the file's extension is
// not one of the formats.
Status ValidateClipOutput(const ClipOutput& output);

// Writes `clip` (frames of the stored `skeleton`, skeleton.id set) to output.path (atomically)
// and saves it as output.save_as in output.group when asked; the saved clip's name, group and
// source_file are set from the output (content_hash: the file's bytes, else the frames'). The
// clip is committed only once the file is written; call it outside a transaction of your own.
// Returns the saved clip's id, or 0 when not saved.
Result<int64_t> WriteClipOutput(Library& library, const Skeleton& skeleton, Clip clip,
                                const ClipOutput& output);

}  // namespace motionkb
