#pragma once
// A clip's tags as both shells write them (issue 13): "key=value" (or a bare "key", the value
// "") read once, and setting and removing tags on a stored clip. The view is app/json_views.h
// TagsJson.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "base/status.h"
#include "db/library.h"

namespace motionkb {

// "k=v" or "k" (value "") to a tag; kInvalidArgument "tag '=v' has no key (use key=value)".
Result<std::pair<std::string, std::string>> ParseTag(const std::string& text);

// The tags of `texts` (ParseTag each) as a map, a later key winning.
Result<std::map<std::string, std::string>> ParseTags(const std::vector<std::string>& texts);

// Sets `set` on the clip named `clip` (a name or #id), then removes the keys in `remove`; the
// clip's record after (its tags as stored).
Result<ClipInfo> TagClip(Library& library, const std::string& clip,
                         const std::map<std::string, std::string>& set,
                         const std::vector<std::string>& remove);

}  // namespace motionkb
