// POST /v1/import: motion files (multipart/form-data or one raw file) imported as
// `motionkb import` does, into the library in one transaction.

#include <stdlib.h>

#include <charconv>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "api/service/request_bodies.h"
#include "api/service/request_params.h"
#include "api/service/responses.h"
#include "api/service/server_internal.h"
#include "app/json_views.h"
#include "app/library_import.h"
#include "importers/name_pattern.h"

namespace motionkb {

using nlohmann::json;

namespace {

namespace fs = std::filesystem;

// A private temporary folder removed with its contents on destruction.
class UploadDir {
 public:
  UploadDir() {
    std::string pattern = (fs::temp_directory_path() / "motionkb-upload-XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~UploadDir() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  UploadDir(const UploadDir&) = delete;
  UploadDir& operator=(const UploadDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The query parameters of an import (as `motionkb import` takes its flags) into `options`;
// a prefix that starts no valid name is refused before the body is read.
Problem ReadImportOptions(const Query& query, ImportOptions& options) {
  if (Problem p = GroupParam(query, options.group)) return p;
  if (auto pattern = Param(query, "pattern")) {
    auto parsed = NamePattern::Parse(*pattern);
    if (!parsed.ok()) {
      return BadRequest("query parameter 'pattern': " + parsed.status().message(), "pattern");
    }
    options.name_pattern = std::move(parsed).value();
  }
  if (Problem p = TagMapParams(query, options.tags)) return p;
  if (Problem p = MotionParams(query, options.bvh)) return p;
  if (Problem p = BoolParam(query, "replace", options.replace)) return p;
  if (Problem p = BoolParam(query, "stop_on_error", options.stop_on_error)) return p;
  if (Problem p = LimitsParam(query, options.limits)) return p;
  if (Problem p = BoolParam(query, "group_from_path", options.group_from_path)) return p;
  options.name = Param(query, "name").value_or("");
  options.prefix = Param(query, "prefix").value_or("");
  // A prefix that starts no valid name is refused before the body is read.
  if (!options.prefix.empty()) {
    ImportOptions prefix_only;
    prefix_only.prefix = options.prefix;
    if (Status valid = ValidateImport(prefix_only, {}); !valid.ok()) {
      return BadRequest("query parameter 'prefix': " + valid.message(), "prefix");
    }
  }
  return {};
}

// The uploaded files, each in a folder of its own so that equal names do not collide, with
// the names and folders the client gave them.
struct Uploads {
  UploadDir dir;
  std::vector<std::string> files, names, folders;
};

// The request body (multipart/form-data, or one raw file named by ?filename=) written into
// `uploads`, at most `limit` bytes; a 413 closes the connection.
Problem ReceiveUploads(Service::Impl& impl, Service::Impl::Call& call, size_t limit,
                       Uploads& uploads) {
  const UploadDir& dir = uploads.dir;
  std::vector<std::string>& files = uploads.files;
  std::vector<std::string>& names = uploads.names;
  std::vector<std::string>& folders = uploads.folders;
  const std::string length_header = call.req.get_header_value("Content-Length");
  if (!length_header.empty()) {
    uint64_t length = 0;
    auto [ptr, ec] =
        std::from_chars(length_header.data(), length_header.data() + length_header.size(), length);
    if (ec == std::errc() && length > limit) {
      call.res.set_header("Connection", "close");
      return MakeProblem(413, "the request body has " + length_header + " bytes; an import takes " +
                                  std::to_string(limit) + " at most");
    }
  }
  if (dir.path().empty()) return FromStatus(Status::IoError("cannot create an upload folder"));
  std::ofstream current;
  size_t received = 0;
  bool too_large = false, bad_name = false;
  std::string bad_part;
  auto open_file = [&](const std::string& name, const std::string& client_folder) {
    const std::string folder = dir.path() + "/" + std::to_string(files.size());
    fs::create_directory(folder);
    files.push_back(folder + "/" + name);
    names.push_back(name);
    folders.push_back(client_folder);
    current.close();
    current.open(files.back(), std::ios::binary);
  };
  auto append = [&](const char* data, size_t length) {
    received += length;
    if (received > limit) {
      too_large = true;
      return false;
    }
    current.write(data, static_cast<std::streamsize>(length));
    return true;
  };
  bool read = true;
  if (call.reader == nullptr) return BadRequest("the request body is empty; expected motion files");
  if (call.req.is_multipart_form_data()) {
    call.body_read = true;
    read = (*call.reader)(
        [&](const httplib::MultipartFormData& part) {
          const std::string name = SafeFileName(part.filename);
          if (name.empty()) {
            bad_name = true;
            bad_part = part.name;
            return false;
          }
          open_file(name, ClientFolder(part.filename));
          return true;
        },
        append);
  } else {
    const std::string media = MediaType(call.req.get_header_value("Content-Type"));
    const std::string name = SafeFileName(Param(call.query, "filename").value_or(""));
    if (name.empty()) {
      return BadRequest("a raw import body needs ?filename=NAME.bvh (or send multipart/form-data)",
                        "filename");
    }
    if (media == "application/json") {
      return MakeProblem(415, "POST /v1/import takes motion files, not JSON");
    }
    open_file(name, ClientFolder(Param(call.query, "filename").value_or("")));
    call.body_read = true;
    read = (*call.reader)(append);
  }
  current.close();
  if (too_large) {
    call.res.set_header("Connection", "close");
    return MakeProblem(413, "the import is larger than " + std::to_string(limit) + " bytes");
  }
  if (bad_name) {
    call.res.set_header("Connection", "close");
    return BadRequest("multipart part '" + bad_part + "' has no usable filename", bad_part);
  }
  if (!read) return impl.BodyReadFailed(call.res);  // (the front answered a stalled body 408)
  if (files.empty()) return BadRequest("the import holds no files");
  return {};
}

// The import's answer: its report (paths as the client named them, never as the temporary
// folder), a 422 when a file failed, the commit's problem when nothing was stored.
Problem AnswerImport(Service::Impl::Call& call, const ImportReport& report,
                     const ImportOptions& options, const Uploads& uploads) {
  const std::vector<std::string>& files = uploads.files;
  const std::vector<std::string>& names = uploads.names;
  auto client_text = [&](std::string text) {
    for (size_t i = 0; i < files.size(); ++i) {
      for (size_t at = text.find(files[i]); at != std::string::npos; at = text.find(files[i])) {
        text.replace(at, files[i].size(), names[i]);
      }
    }
    return text;
  };
  json body = ImportReportJson(report, options.limits, client_text);
  std::string first_error;
  for (const FileReport& file : report.files) {
    if (!file.ok) {
      first_error = client_text(file.error);
      break;
    }
  }
  if (!report.commit_status.ok()) {
    Problem p = FromStatus(report.commit_status);
    p.detail = "nothing was stored: " + report.commit_status.message();
    p.extra["report"] = std::move(body);
    return p;
  }
  if (report.failed > 0) {
    Problem p = MakeProblem(
        422, std::to_string(report.failed) + " of " + std::to_string(report.files.size()) +
                 " files failed and stored nothing; the others were stored. First: " + first_error);
    p.extra["report"] = std::move(body);
    Problem from = FromStatus(Status::InvalidArgument(first_error));
    if (from.extra.contains("line")) p.extra["line"] = from.extra["line"];
    return p;
  }
  SendJson(call.res, body);
  return {};
}

}  // namespace

Problem Service::Impl::Import(Call& call) {
  ImportOptions options;
  if (Problem p = ReadImportOptions(call.query, options)) return p;
  options.work = options_.limits.work;

  Uploads uploads;
  if (Problem p = ReceiveUploads(*this, call, options_.limits.max_upload_bytes, uploads)) {
    return p;
  }
  const std::vector<std::string>& files = uploads.files;
  const std::vector<std::string>& folders = uploads.folders;
  MotionFileList list;
  for (size_t i = 0; i < files.size(); ++i) {
    list.files.push_back({.path = files[i], .in_folder = false, .folder = folders[i]});
  }
  if (Status valid = ValidateImport(options, list.files); !valid.ok()) {
    return BadRequest("query parameter 'name': " + valid.message(), "name");
  }

  std::unique_lock<std::timed_mutex> lock;
  if (Problem p = LockWriter(lock, call.res)) return p;
  const ImportReport report = ImportMotionFiles(*writer_, list, options);
  if (report.clips > 0) {
    if (Status s = ReloadIndex(); !s.ok()) return FromStatus(s);
  }
  lock.unlock();

  return AnswerImport(call, report, options, uploads);
}

}  // namespace motionkb
