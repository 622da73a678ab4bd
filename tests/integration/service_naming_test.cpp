// Naming over HTTP (issue 11, item 7): POST /v1/import's name, prefix and group_from_path and
// its skipped count, and PATCH /v1/skeletons/{id} (admin only), on a real `motionkb serve`.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "db/library.h"
#include "importers/bvh_reader.h"
#include "tests/support/service_support.h"
#include "tests/support/test_support.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::MarkedBvh;

class ServiceNamingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    library_ = temp_.File("lib.mkb");
    auto library = Library::Open(library_);
    ASSERT_TRUE(library.ok()) << library.status().ToString();
    auto tokens = testing::AddRoleTokens(**library);
    ASSERT_TRUE(tokens.ok()) << tokens.status().ToString();
    tokens_ = std::move(tokens).value();
    // Skeleton #1, "other": one joint, so no import here shares its record.
    BvhReader reader;
    auto other = reader.Parse(
        "HIERARCHY\nROOT Root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
        "Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 10 0\n  }\n}\nMOTION\n"
        "Frames: 1\nFrame Time: 0.1\n0 0 0 0 0 0\n",
        "other.bvh");
    ASSERT_TRUE(other.ok()) << other.status().ToString();
    other->skeleton.name = "other";
    ASSERT_TRUE((*library)->PutSkeleton(other->skeleton).ok());
    library->reset();
    std::string error;
    ASSERT_TRUE(server_.Start(library_, {"--access-log", "off"}, &error)) << error;
    client_ = server_.Client();
  }

  httplib::Headers As(const std::string& role) const {
    return {{"Authorization", "Bearer " + tokens_.at(role)}};
  }

  // The stored clips as "group|name", sorted, read from the file.
  std::vector<std::string> Clips() {
    OpenOptions options;
    options.read_only = true;
    auto library = Library::Open(library_, options);
    EXPECT_TRUE(library.ok());
    std::vector<std::string> out;
    if (!library.ok()) return out;
    auto clips = (*library)->ListClips();
    EXPECT_TRUE(clips.ok());
    if (!clips.ok()) return out;
    for (const ClipInfo& clip : *clips) out.push_back(clip.group + "|" + clip.name);
    std::sort(out.begin(), out.end());
    return out;
  }

  // The problem's status and field.
  static void ExpectProblem(const httplib::Result& res, int status, const std::string& field,
                            const std::string& detail_part) {
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, status) << res->body;
    const json body = json::parse(res->body, nullptr, false);
    if (!field.empty()) {
      EXPECT_EQ(body.value("field", ""), field) << res->body;
    }
    EXPECT_NE(body.value("detail", "").find(detail_part), std::string::npos) << res->body;
  }

  testing::TempDir temp_;
  std::string library_;
  std::map<std::string, std::string> tokens_;
  testing::ServerProcess server_;
  std::unique_ptr<httplib::Client> client_;
};

TEST_F(ServiceNamingTest, ImportTakesANameAPrefixAndGroupsFromTheClientsFolders) {
  auto named = client_->Post("/v1/import?filename=take.bvh&name=first%20take", As("admin"),
                             MarkedBvh(4, 1), "application/x-bvh");
  ASSERT_TRUE(named);
  ASSERT_EQ(named->status, 200) << named->body;
  const json body = json::parse(named->body);
  EXPECT_EQ(body["results"][0]["clips"], json::array({"first take"}));
  EXPECT_EQ(body["skipped"], 0);
  EXPECT_EQ(body["skipped_files"], json::array());

  httplib::MultipartFormDataItems files = {
      {"a", MarkedBvh(4, 2), "walk/back/w1.bvh", "application/x-bvh"},
      {"b", MarkedBvh(4, 3), "w2.bvh", "application/x-bvh"},
  };
  auto kept =
      client_->Post("/v1/import?group=studio&group_from_path=true&prefix=s_", As("admin"), files);
  ASSERT_TRUE(kept);
  ASSERT_EQ(kept->status, 200) << kept->body;
  EXPECT_EQ(Clips(),
            (std::vector<std::string>{"studio/walk/back|s_w1", "studio|s_w2", "|first take"}));
}

TEST_F(ServiceNamingTest, ImportRefusesANameForSeveralFilesAndABadPrefixStoringNothing) {
  httplib::MultipartFormDataItems files = {
      {"a", MarkedBvh(4, 2), "w1.bvh", "application/x-bvh"},
      {"b", MarkedBvh(4, 3), "w2.bvh", "application/x-bvh"},
  };
  ExpectProblem(client_->Post("/v1/import?name=one", As("admin"), files), 400, "name",
                "names the clip of one file, and this import has 2 files; use a prefix");
  ExpectProblem(client_->Post("/v1/import?filename=x.bvh&prefix=%23", As("admin"), MarkedBvh(4, 1),
                              "application/x-bvh"),
                400, "prefix", "cannot start a clip name");
  ExpectProblem(client_->Post("/v1/import?filename=x.bvh&name=a%2Fb", As("admin"), MarkedBvh(4, 1),
                              "application/x-bvh"),
                400, "name", "path separators");
  // A folder that is no group name: that file fails (422), naming why.
  auto bad_folder = client_->Post("/v1/import?filename=..%2Fx.bvh&group_from_path=1", As("admin"),
                                  MarkedBvh(4, 1), "application/x-bvh");
  ASSERT_TRUE(bad_folder);
  EXPECT_EQ(bad_folder->status, 422) << bad_folder->body;
  EXPECT_TRUE(Clips().empty());
}

TEST_F(ServiceNamingTest, AdminsRenameSkeletonsOthersMayNot) {
  for (const char* file : {"a.bvh", "b.bvh"}) {
    auto res = client_->Post(std::string("/v1/import?filename=") + file, As("admin"),
                             MarkedBvh(4, 1), "application/x-bvh");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
  }
  const std::string rename = R"({"name": "studio body"})";
  for (const char* role : {"reader", "author"}) {
    auto res = client_->Patch("/v1/skeletons/2", As(role), rename, "application/json");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 403) << role << " " << res->body;
  }
  auto none = client_->Patch("/v1/skeletons/2", rename, "application/json");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401) << none->body;
  auto skeleton = client_->Get("/v1/skeletons/2", As("reader"));
  ASSERT_TRUE(skeleton);
  EXPECT_EQ(json::parse(skeleton->body)["name"], "Hips") << "named after the root joint";

  auto renamed = client_->Patch("/v1/skeletons/2", As("admin"), rename, "application/json");
  ASSERT_TRUE(renamed);
  ASSERT_EQ(renamed->status, 200) << renamed->body;
  EXPECT_EQ(json::parse(renamed->body)["name"], "studio body");
  EXPECT_EQ(json::parse(renamed->body)["clip_count"], 2);
  skeleton = client_->Get("/v1/skeletons/2", As("reader"));
  EXPECT_EQ(json::parse(skeleton->body)["name"], "studio body");

  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), R"({"name": "other"})", "application/json"),
      409, "", "skeleton #1 is already named 'other'");
  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), R"({"name": "#2"})", "application/json"), 400,
      "name", "starts with '#'");
  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), R"({"name": "a\u0001b"})", "application/json"),
      400, "name", "control character");
  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), "{\"name\": \"bad\xff\"}", "application/json"),
      400, "", "");
  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), R"({"name": 3})", "application/json"), 400,
      "name", "");
  ExpectProblem(
      client_->Patch("/v1/skeletons/2", As("admin"), R"({"nom": "x"})", "application/json"), 400,
      "", "");
  ExpectProblem(client_->Patch("/v1/skeletons/9", As("admin"), rename, "application/json"), 404, "",
                "skeleton #9 does not exist");
}

}  // namespace
}  // namespace motionkb
