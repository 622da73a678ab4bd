#include "tests/support/service_fixture.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <sstream>
#include <utility>

#include "importers/bvh_reader.h"

namespace motionkb::testing {

using nlohmann::json;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void ServiceTest::SetUp() {
  library_ = temp_.File("lib.mkb");
  auto library = Library::Open(library_);
  ASSERT_TRUE(library.ok()) << library.status().ToString();
  auto tokens = AddRoleTokens(**library);
  ASSERT_TRUE(tokens.ok()) << tokens.status().ToString();
  tokens_ = std::move(tokens).value();
  // Three clips: walk_a and walk_b in locomotion/walk (style tags), idle at the top.
  Store(**library, "walk_a", "locomotion/walk", {{"style", "normal"}}, 30, 1.0);
  Store(**library, "walk_b", "locomotion/walk", {{"style", "tired"}}, 40, 2.0);
  Store(**library, "idle", "", {}, 10, 3.0);
}

void ServiceTest::Store(Library& library, const std::string& name, const std::string& group,
                        std::map<std::string, std::string> tags, int frames, double marker) {
  BvhReader reader;
  auto motion = reader.Parse(MarkedBvh(frames, marker), name + ".bvh");
  ASSERT_TRUE(motion.ok()) << motion.status().ToString();
  auto skeleton = library.PutSkeleton(motion->skeleton);
  ASSERT_TRUE(skeleton.ok());
  motion->clip.skeleton_id = *skeleton;
  motion->clip.name = name;
  motion->clip.group = group;
  motion->clip.tags = std::move(tags);
  ASSERT_TRUE(library.PutClip(motion->clip).ok());
}

void ServiceTest::Start(std::vector<std::string> args) {
  std::string error;
  if (std::find(args.begin(), args.end(), "--access-log") == args.end()) {
    args.emplace_back("--access-log");
    args.emplace_back(temp_.File("access.log"));
  }
  ASSERT_TRUE(server_.Start(library_, args, &error)) << error;
  client_ = server_.Client();
}

httplib::Headers ServiceTest::As(const std::string& role) const {
  if (role == "none") return {};
  if (role == "bad") return {{"Authorization", "Bearer mkb_not-a-real-token"}};
  return {{"Authorization", "Bearer " + tokens_.at(role)}};
}

std::string ServiceTest::Fingerprint() {
  OpenOptions options;
  options.read_only = true;
  options.create_if_missing = false;
  auto library = Library::Open(library_, options);
  EXPECT_TRUE(library.ok());
  if (!library.ok()) return "";
  std::string out;
  auto clips = (*library)->ListClips("");
  for (const ClipInfo& c : *clips) {
    out += c.name + "|" + c.group + "|" + std::to_string(c.frame_count) + "|" + c.content_hash +
           "|" + std::to_string(*(*library)->CurrentRevision(c.id)) + "\n";
    for (const auto& [k, v] : c.tags) out += "  " + k + "=" + v + "\n";
  }
  std::function<void(const GroupNode&)> walk = [&](const GroupNode& g) {
    out += "group " + g.path + " " + g.description + "\n";
    for (const GroupNode& child : g.children) walk(child);
  };
  auto tree = (*library)->GroupTree("");
  walk(*tree);
  auto skeletons = (*library)->ListSkeletons();
  for (const SkeletonInfo& s : *skeletons) {
    auto skeleton = (*library)->GetSkeleton(s.id);
    for (const Joint& j : skeleton->joints) {
      out += j.name + (j.limits ? " limited" : " free") + "\n";
    }
  }
  return out;
}

void ServiceTest::StoreSyntheticWalks() {
  auto library = Library::Open(library_);
  ASSERT_TRUE(library.ok());
  const Status stored = testing::StoreSyntheticWalks(**library);
  ASSERT_TRUE(stored.ok()) << stored.ToString();
}

ServiceTest::Stored ServiceTest::ReadStored(const std::string& name) {
  OpenOptions options;
  options.read_only = true;
  options.create_if_missing = false;
  auto library = Library::Open(library_, options);
  EXPECT_TRUE(library.ok());
  if (!library.ok()) return {};
  auto info = (*library)->FindClip(name);
  EXPECT_TRUE(info.ok()) << name;
  if (!info.ok()) return {};
  auto clip = (*library)->ReadClip(info->id);
  auto skeleton = (*library)->GetSkeleton(info->skeleton_id);
  EXPECT_TRUE(clip.ok() && skeleton.ok());
  return {std::move(clip).value(), std::move(skeleton).value()};
}

httplib::Result ServiceTest::PostBlend(const json& body, const std::string& role) {
  return client_->Post("/v1/blend", As(role), body.dump(), "application/json");
}

int64_t ServiceTest::ClipId(const std::string& name) {
  auto res = client_->Get("/v1/clips/" + name, As("reader"));
  EXPECT_TRUE(res && res->status == 200);
  return res ? json::parse(res->body)["id"].get<int64_t>() : 0;
}

void ExpectProblem(const httplib::Result& res, int status, const std::string& detail_part) {
  ASSERT_TRUE(res) << "no response";
  EXPECT_EQ(res->status, status) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << res->body;
  auto body = json::parse(res->body, nullptr, false);
  ASSERT_TRUE(body.is_object()) << res->body;
  EXPECT_EQ(body["status"], status);
  EXPECT_TRUE(body["title"].is_string());
  EXPECT_TRUE(body["detail"].is_string());
  if (!detail_part.empty()) {
    EXPECT_NE(body["detail"].get<std::string>().find(detail_part), std::string::npos)
        << "detail: " << body["detail"];
  }
}

void ExpectFieldProblem(const httplib::Result& res, int status, const std::string& field,
                        const std::string& detail_part) {
  ExpectProblem(res, status, detail_part);
  if (!res) return;
  const json body = json::parse(res->body, nullptr, false);
  EXPECT_EQ(body.value("field", std::string("(none)")), field) << res->body;
}

}  // namespace motionkb::testing
