#pragma once
// Writing a handler's answer: the body moved in, JSON with a status, and the conditional
// requests on a clip's ETag (If-None-Match answered 304, If-Match checked before a write).

#include <httplib.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "api/service/problem.h"
#include "api/service/server_internal.h"
#include "db/library.h"

namespace motionkb {

// The response body, moved in (httplib 0.11's set_content copies it).
void SetBody(httplib::Response& res, std::string&& body, const char* type);

void SendJson(httplib::Response& res, const nlohmann::json& body, int status = 200);

// Answers 304 when If-None-Match lists `etag` (true: the handler is done); sets the ETag.
bool NotModified(Service::Impl::Call& call, const std::string& etag);

// 412, with the current ETag, unless `if_match` lists the clip's current ETag; `revision` gets
// the clip's current revision.
Problem CheckIfMatch(Library& library, const ClipInfo& info, const std::string& if_match,
                     httplib::Response& res, int64_t& revision);

}  // namespace motionkb
