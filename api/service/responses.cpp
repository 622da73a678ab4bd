#include "api/service/responses.h"

#include "base/json_text.h"

namespace motionkb {

using nlohmann::json;

// The response body, moved in (httplib 0.11's set_content copies it).
void SetBody(httplib::Response& res, std::string&& body, const char* type) {
  res.body = std::move(body);
  res.set_header("Content-Type", type);
}

void SendJson(httplib::Response& res, const json& body, int status) {
  res.status = status;
  SetBody(res, JsonText(body), "application/json");
}

// Answers 304 when If-None-Match lists `etag` (true: the handler is done); sets the ETag.
bool NotModified(Service::Impl::Call& call, const std::string& etag) {
  call.res.set_header("ETag", etag);
  if (!ETagListMatches(call.req.get_header_value("If-None-Match"), etag)) return false;
  call.res.status = 304;
  return true;
}

// 412, with the current ETag, unless `if_match` lists the clip's current ETag; `revision` gets
// the clip's current revision.
Problem CheckIfMatch(Library& library, const ClipInfo& info, const std::string& if_match,
                     httplib::Response& res, int64_t& revision) {
  auto current = library.CurrentRevision(info.id);
  if (!current.ok()) return FromStatus(current.status());
  revision = *current;
  const std::string etag = ClipETag(info.id, revision);
  if (ETagListMatches(if_match, etag)) return {};
  res.set_header("ETag", etag);
  Problem p =
      MakeProblem(412, "clip '" + info.name + "' is at revision " + std::to_string(revision) +
                           " (ETag " + etag + "); If-Match was " + if_match);
  p.extra["current_etag"] = etag;
  return p;
}

std::string ClipETag(int64_t id, int64_t revision) {
  return "\"clip-" + std::to_string(id) + "-r" + std::to_string(revision) + "\"";
}

bool ETagListMatches(std::string_view header, std::string_view etag) {
  size_t pos = 0;
  while (pos < header.size()) {
    size_t comma = header.find(',', pos);
    if (comma == std::string_view::npos) comma = header.size();
    std::string_view item = header.substr(pos, comma - pos);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (item == "*" || item == etag) return true;
    pos = comma + 1;
  }
  return false;
}

}  // namespace motionkb
