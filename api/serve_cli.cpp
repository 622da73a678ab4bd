#include "api/serve_cli.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "api/cli/cli_authoring.h"
#include "api/cli/cli_support.h"
#include "api/service/auth.h"
#include "api/service/server.h"
#include "db/library.h"

namespace motionkb {

struct ServiceCommands {
  ServiceOptions serve;
  double max_upload_mib = 64;
  double max_json_kib = 1024;
  int64_t header_timeout = 10, body_timeout = 60, io_timeout = 5, keep_alive = 5,
          shutdown_grace = 10, writer_wait = 30;
  double max_header_kib = 8;
  std::string role = "reader", name, tokens_file;
  bool json = false;
  int64_t token_id = 0;
};

namespace {

int CmdTokenAdd(const std::string& library_path, const ServiceCommands& args) {
  auto role = ParseRole(args.role);
  if (!role) return Fail("unknown role '" + args.role + "' (reader, author or admin)");
  auto token = NewToken();
  if (!token.ok()) return Fail(token.status().message());
  const std::string hash = HashToken(*token);
  if (!args.tokens_file.empty()) {
    Status s = AppendTokenToFile(args.tokens_file, {hash, *role, args.name});
    if (!s.ok()) return Fail(s.message());
    std::fprintf(stderr, "added a %s token to %s; it is shown once, here:\n", args.role.c_str(),
                 args.tokens_file.c_str());
  } else {
    OpenOptions options;
    options.create_if_missing = false;
    auto library = Library::Open(library_path, options);
    if (!library.ok()) return Fail(library.status().message());
    auto id = (*library)->AddToken(args.name, args.role, hash);
    if (!id.ok()) return Fail(id.status().message());
    std::fprintf(stderr, "added %s token #%lld to %s; it is shown once, here:\n", args.role.c_str(),
                 static_cast<long long>(*id), library_path.c_str());
  }
  std::printf("%s\n", token->c_str());
  return 0;
}

int CmdTokenLs(const std::string& library_path, const ServiceCommands& args) {
  std::vector<TokenRecord> records;
  if (!args.tokens_file.empty()) {
    auto verifier = TokenVerifier::FromFile(args.tokens_file);
    if (!verifier.ok()) return Fail(verifier.status().message());
    FILE* file = std::fopen(args.tokens_file.c_str(), "rb");
    std::string text;
    char buffer[4096];
    size_t n;
    while (file != nullptr && (n = std::fread(buffer, 1, sizeof buffer, file)) > 0) {
      text.append(buffer, n);
    }
    if (file != nullptr) std::fclose(file);
    auto entries = ParseTokensFile(text, args.tokens_file);
    if (!entries.ok()) return Fail(entries.status().message());
    int64_t line = 0;
    for (const TokenEntry& e : *entries) {
      records.push_back({++line, e.name, std::string(RoleName(e.role)), e.token_hash, ""});
    }
  } else {
    OpenOptions options;
    options.create_if_missing = false;
    options.read_only = true;
    auto library = Library::Open(library_path, options);
    if (!library.ok()) return Fail(library.status().message());
    auto listed = (*library)->ListTokens();
    if (!listed.ok()) return Fail(listed.status().message());
    records = std::move(listed).value();
  }
  if (args.json) {
    nlohmann::json out = nlohmann::json::array();
    for (const TokenRecord& r : records) {
      out.push_back({{"id", r.id},
                     {"name", r.name},
                     {"role", r.role},
                     {"hash_prefix", r.token_hash.substr(0, 19)},
                     {"created_at", r.created_at}});
    }
    PrintJson(out);
    return 0;
  }
  std::printf("%-5s %-7s %-20s %-24s %s\n", "ID", "ROLE", "HASH", "CREATED", "NAME");
  for (const TokenRecord& r : records) {
    std::printf("%-5lld %-7s %-20s %-24s %s\n", static_cast<long long>(r.id), r.role.c_str(),
                r.token_hash.substr(0, 19).c_str(), r.created_at.c_str(), r.name.c_str());
  }
  return 0;
}

int CmdTokenRm(const std::string& library_path, const ServiceCommands& args) {
  OpenOptions options;
  options.create_if_missing = false;
  auto library = Library::Open(library_path, options);
  if (!library.ok()) return Fail(library.status().message());
  Status s = (*library)->RemoveToken(args.token_id);
  if (!s.ok()) return Fail(s.message());
  std::printf("removed token #%lld (a running service stops accepting it within 5 s)\n",
              static_cast<long long>(args.token_id));
  return 0;
}

}  // namespace

std::shared_ptr<ServiceCommands> AddServiceCommands(CLI::App& app, const std::string& library,
                                                    std::function<int()>& run) {
  auto args = std::make_shared<ServiceCommands>();
  ServiceCommands& a = *args;
  ServiceLimits& limits = a.serve.limits;

  auto* serve = app.add_subcommand("serve", "run the HTTP/JSON service (docs/api.md)");
  serve->add_option("--bind", a.serve.bind, "address to listen on (default 127.0.0.1)");
  serve->add_option("--port", a.serve.port, "port (default 8080; 0 picks a free one)")
      ->check(CLI::Range(0, 65535));
  serve->add_option("--threads", a.serve.threads, "worker threads (default max(8, 4 per core))")
      ->check(CLI::Range(1, 1024));
  serve->add_option("--tokens", a.serve.tokens_file,
                    "tokens file (default: the tokens stored in the library)");
  serve->add_flag("--open-reads", a.serve.open_reads, "reads need no token");
  serve->add_option("--access-log", a.serve.access_log,
                    "access log: - (standard error, default), off, or a file");
  serve->add_option("--max-upload-mib", a.max_upload_mib, "largest motion upload (default 64)")
      ->check(CLI::Range(0.001, 4096.0));
  serve->add_option("--max-json-kib", a.max_json_kib, "largest JSON request (default 1024)")
      ->check(CLI::Range(1.0, 1048576.0));
  AddWorkLimitOptions(*serve, limits.work);
  serve->add_option("--max-page", limits.max_page_size, "most clips in one page (default 1000)")
      ->check(CLI::Range(1, 100'000));
  serve
      ->add_option("--header-timeout", a.header_timeout,
                   "seconds a request's line and headers may take to arrive (default 10)")
      ->check(CLI::Range(int64_t{1}, int64_t{3600}));
  serve
      ->add_option("--max-header-kib", a.max_header_kib,
                   "largest header block of a request, in KiB (default 8; over it: 431)")
      ->check(CLI::Range(1.0, 1024.0));
  serve
      ->add_option("--max-connections", limits.max_connections,
                   "open connections in all (default 10000; over it: 503)")
      ->check(CLI::Range(1, 1'000'000));
  serve
      ->add_option("--max-connections-per-client", limits.max_connections_per_client,
                   "open connections from one IP address (default 64; over it: 503)")
      ->check(CLI::Range(1, 1'000'000));
  serve
      ->add_option("--body-timeout", a.body_timeout,
                   "seconds a request body may take to arrive (default 60)")
      ->check(CLI::Range(int64_t{1}, int64_t{86400}));
  serve
      ->add_option("--io-timeout", a.io_timeout,
                   "seconds a client may leave between bytes it sends or reads (default 5)")
      ->check(CLI::Range(int64_t{1}, int64_t{3600}));
  serve
      ->add_option("--keep-alive", a.keep_alive,
                   "seconds an idle connection stays open (default 5)")
      ->check(CLI::Range(int64_t{1}, int64_t{3600}));
  serve
      ->add_option("--writer-wait", a.writer_wait,
                   "seconds a write waits for another write, of this service or another "
                   "process, before a 503 (default 30)")
      ->check(CLI::Range(int64_t{1}, int64_t{3600}));
  serve
      ->add_option("--shutdown-grace", a.shutdown_grace,
                   "seconds in-flight requests get on SIGINT/SIGTERM (default 10)")
      ->check(CLI::Range(int64_t{1}, int64_t{3600}));
  serve->callback([&run, &library, args] {
    run = [&library, args] {
      ServiceCommands& c = *args;
      c.serve.library = library;
      c.serve.limits.max_upload_bytes = static_cast<size_t>(c.max_upload_mib * 1048576.0);
      c.serve.limits.max_json_bytes = static_cast<size_t>(c.max_json_kib * 1024.0);
      c.serve.limits.header_timeout = std::chrono::seconds(c.header_timeout);
      c.serve.limits.max_header_bytes = static_cast<size_t>(c.max_header_kib * 1024.0);
      c.serve.limits.body_timeout = std::chrono::seconds(c.body_timeout);
      c.serve.limits.io_timeout = std::chrono::seconds(c.io_timeout);
      c.serve.limits.keep_alive_timeout = std::chrono::seconds(c.keep_alive);
      c.serve.limits.shutdown_grace = std::chrono::seconds(c.shutdown_grace);
      c.serve.limits.writer_wait = std::chrono::seconds(c.writer_wait);
      return RunServe(c.serve);
    };
  });

  auto* token = app.add_subcommand("token", "API tokens for the service (stored hashed)");
  token->require_subcommand(1);
  auto* add = token->add_subcommand("add", "create a token and print it once");
  add->add_option("--role", a.role, "reader, author or admin")
      ->required()
      ->check(CLI::IsMember({"reader", "author", "admin"}));
  add->add_option("--name", a.name, "who or what the token is for (shown in the access log)");
  add->add_option("--tokens", a.tokens_file, "append to this tokens file instead of the library");
  add->callback(
      [&run, &library, args] { run = [&library, args] { return CmdTokenAdd(library, *args); }; });
  auto* ls = token->add_subcommand("ls", "list tokens (names, roles, hash prefixes)");
  ls->add_option("--tokens", a.tokens_file, "list this tokens file instead of the library");
  AddJsonFlag(*ls, a.json);
  ls->callback(
      [&run, &library, args] { run = [&library, args] { return CmdTokenLs(library, *args); }; });
  auto* rm = token->add_subcommand("rm", "remove a token from the library");
  rm->add_option("id", a.token_id, "token id (from token ls)")->required();
  rm->callback(
      [&run, &library, args] { run = [&library, args] { return CmdTokenRm(library, *args); }; });
  return args;
}

}  // namespace motionkb
