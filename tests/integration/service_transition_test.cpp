// The HTTP service (the real `motionkb serve` on a free loopback port; the fixture:
// tests/support/service_fixture.h). POST /v1/blend's transition, fit_steps and save_as.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "api/service/auth.h"
#include "app/fit_steps.h"
#include "db/clip_index.h"
#include "db/library.h"
#include "importers/bvh_reader.h"
#include "query/transition.h"
#include "tests/support/service_fixture.h"
#include "tests/support/service_support.h"
#include "tests/support/synthetic_gait.h"

namespace motionkb {
namespace {

using nlohmann::json;
using testing::ExpectFieldProblem;
using testing::ExpectProblem;
using testing::ServiceTest;

TEST_F(ServiceTest, BlendTransitionIsTheLibrarysTransitionAndNamesBadFields) {
  StoreSyntheticWalks();
  Start();
  const Stored a = ReadStored("synthetic-walk-1"), b = ReadStored("synthetic-walk-7");
  const json request = {{"operation", "transition"},
                        {"from", {{"clip", "synthetic-walk-1"}, {"frame", 60}}},
                        {"to", {{"clip", "synthetic-walk-7"}, {"frame", 30}}},
                        {"duration", 0.5},
                        {"head_frames", 30},
                        {"tail_frames", 45}};
  // The library's own transition of the same clips and settings.
  TransitionOptions options;
  options.duration = 0.5;
  options.head_frames = 30;
  options.tail_frames = 45;
  TransitionInfo expected_info;
  auto expected = Transition(a.clip, 60, b.clip, 30, a.skeleton, options, &expected_info);
  ASSERT_TRUE(expected.ok()) << expected.status().ToString();

  auto res = PostBlend(request);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["operation"], "transition");
  EXPECT_EQ(out["method"], "crossfade");
  EXPECT_EQ(out["from"]["clip"], "synthetic-walk-1");
  EXPECT_EQ(out["to"]["frame"], 30);
  EXPECT_EQ(out["frames"], expected->frame_count());
  EXPECT_EQ(out["switch_frame"], expected_info.switch_frame);
  EXPECT_EQ(out["transition_frames"], expected_info.transition_frames);
  EXPECT_EQ(out["phase_aligned"], expected_info.phase_aligned);
  EXPECT_TRUE(out["half_life"].is_null());
  EXPECT_TRUE(out["quality"]["skate"].is_object()) << out["quality"];
  const json& roots = out["clip"]["frames"]["root_positions"];
  ASSERT_EQ(roots.size(), static_cast<size_t>(expected->frame_count()));
  for (size_t f = 0; f < roots.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(roots[f][k].get<double>(), expected->root_positions[f][k], 1e-5) << f;
    }
  }

  // Inertialization with a half life, as a BVH file.
  json inert = request;
  inert["method"] = "inertialize";
  inert["half_life"] = 0.1;
  options.method = TransitionMethod::kInertialize;
  options.half_life = 0.1;
  auto expected_inert = Transition(a.clip, 60, b.clip, 30, a.skeleton, options, &expected_info);
  ASSERT_TRUE(expected_inert.ok());
  res = PostBlend(inert);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(json::parse(res->body)["half_life"], 0.1);
  EXPECT_EQ(json::parse(res->body)["frames"], expected_inert->frame_count());
  inert["format"] = "bvh";
  res = PostBlend(inert);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->body.rfind("HIERARCHY", 0), 0u);
  EXPECT_EQ(res->get_header_value("Motionkb-Switch-Frame"),
            std::to_string(expected_info.switch_frame));
  EXPECT_EQ(res->get_header_value("Motionkb-Frame-Count"),
            std::to_string(expected_inert->frame_count()));
  BvhReader reader;
  auto parsed = reader.Parse(res->body, "t.bvh");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(parsed->clip.frame_count(), expected_inert->frame_count());

  // Bad fields: each a 400 naming it (a 404 for an unknown clip), nothing stored.
  const std::string before = Fingerprint();
  const std::string frames_a = std::to_string(a.clip.frame_count());
  json bad = request;
  bad["from"]["frame"] = a.clip.frame_count();
  ExpectFieldProblem(
      PostBlend(bad), 400, "from.frame",
      "frame " + frames_a + " is outside clip 'synthetic-walk-1' (" + frames_a + " frames");
  bad = request;
  bad["to"]["frame"] = -1;
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame", "frame -1 is outside clip");
  bad = request;
  bad["to"]["frame"] = "30";
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame");
  bad = request;
  bad["to"]["frame"] = 1.5;
  ExpectFieldProblem(PostBlend(bad), 400, "to.frame");
  bad = request;
  bad["from"]["clip"] = "no-such-walk";
  ExpectProblem(PostBlend(bad), 404, "from.clip");
  bad = request;
  bad.erase("to");
  ExpectFieldProblem(PostBlend(bad), 400, "to", "missing");
  bad = request;
  bad["from"].erase("frame");
  ExpectFieldProblem(PostBlend(bad), 400, "from.frame", "missing");
  bad = request;
  bad["from"]["time"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "from.time", "unknown field");
  bad = request;
  bad["from"] = "synthetic-walk-1@60";
  ExpectFieldProblem(PostBlend(bad), 400, "from");
  bad = request;
  bad["speed"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "speed", "unknown field");
  bad = request;
  bad["method"] = "morph";
  ExpectFieldProblem(PostBlend(bad), 400, "method", "morph");
  bad = request;
  bad["duration"] = 0;
  ExpectFieldProblem(PostBlend(bad), 400, "duration", "positive");
  bad = request;
  bad["duration"] = 1e6;
  ExpectFieldProblem(PostBlend(bad), 400, "duration");
  bad = request;
  bad["half_life"] = 0.1;  // a crossfade has no half life
  ExpectFieldProblem(PostBlend(bad), 400, "half_life", "applies to field 'method' inertialize");
  bad = request;
  bad["head_frames"] = -2;
  ExpectFieldProblem(PostBlend(bad), 400, "head_frames");
  bad = request;
  bad["tail_frames"] = "all";
  ExpectFieldProblem(PostBlend(bad), 400, "tail_frames");
  bad = request;
  bad["phase_align"] = "yes";
  ExpectFieldProblem(PostBlend(bad), 400, "phase_align");
  bad = request;
  bad["format"] = "csv";
  ExpectFieldProblem(PostBlend(bad), 400, "format");
  bad = request;
  bad["to"] = {{"clip", "walk_a"}, {"frame", 3}};  // the three-joint skeleton
  ExpectFieldProblem(PostBlend(bad), 400, "to.clip", "different skeletons");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, BlendFitStepsEndsAtTheDistanceAndNamesBadFields) {
  StoreSyntheticWalks();
  Start();
  // synthetic-walk-4: 1.1 m/s straight ahead.
  const json request = {
      {"operation", "fit_steps"}, {"clip", "synthetic-walk-4"}, {"distance", 4.2}};
  auto res = PostBlend(request);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json out = json::parse(res->body);
  EXPECT_EQ(out["operation"], "fit_steps");
  EXPECT_EQ(out["source"]["clip"], "synthetic-walk-4");
  const int steps = out["steps"].get<int>();
  ASSERT_GT(steps, 0);
  EXPECT_NEAR(out["step_length"].get<double>() * steps, 4.2, 1e-9);
  EXPECT_GE(out["step_length"].get<double>(), out["step_range"][0].get<double>());
  EXPECT_LE(out["step_length"].get<double>(), out["step_range"][1].get<double>());
  EXPECT_EQ(out["steps_counted"], steps);
  // Measured here from the answered frames: the pelvis (joint 0) ends 4.2 m from its start on
  // the floor, within 2 cm.
  const json& roots = out["clip"]["frames"]["root_positions"];
  ASSERT_EQ(roots.size(), out["frames"].get<size_t>());
  const double dx = roots.back()[0].get<double>() - roots.front()[0].get<double>();
  const double dz = roots.back()[2].get<double>() - roots.front()[2].get<double>();
  EXPECT_NEAR(std::hypot(dx, dz), 4.2, 0.02);
  EXPECT_LT(out["end_error_cm"].get<double>(), 2.0);
  EXPECT_NEAR(out["travelled"].get<double>(), std::hypot(dx, dz), 1e-4);
  // The library-side function gives the same fit.
  {
    OpenOptions options;
    options.read_only = true;
    auto library = Library::Open(library_, options);
    ASSERT_TRUE(library.ok());
    auto index = ClipIndex::Load(**library);
    ASSERT_TRUE(index.ok());
    auto info = (*library)->FindClip("synthetic-walk-4");
    ASSERT_TRUE(info.ok());
    FitStepsSettings settings;
    settings.distance = 4.2;
    auto fitted = FitStepsOfClip(**library, *index, *info, settings,
                                 [](std::string_view s) { return std::string(s); });
    ASSERT_TRUE(fitted.ok()) << fitted.status().ToString();
    EXPECT_EQ(fitted->result.steps, steps);
    EXPECT_EQ(fitted->result.clip.frame_count(), out["frames"].get<int>());
  }

  // A given step count, as a GLB file.
  json six = request;
  six["steps"] = 6;
  six["format"] = "glb";
  res = PostBlend(six);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  EXPECT_EQ(res->body.substr(0, 4), "glTF");
  EXPECT_EQ(res->get_header_value("Motionkb-Steps"), "6");
  EXPECT_LT(std::stod(res->get_header_value("Motionkb-End-Error-Cm")), 2.0);

  // A target time: arrival within half a frame, along a straight line, the result's own
  // stride and cadence reported.
  json timed = request;
  timed["time"] = 4.0;
  res = PostBlend(timed);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json t = json::parse(res->body);
  EXPECT_NEAR(t["arrival_time"].get<double>(), 4.0, 0.5 / t["fps"].get<double>());
  EXPECT_EQ(t["time"], 4.0);
  EXPECT_NEAR(t["stride"].get<double>(), 2.0 * t["step"].get<double>(), 1e-12);
  EXPECT_NEAR(t["cadence"].get<double>(), 60.0 * t["steps"].get<int>() / 4.0, 1.0);
  EXPECT_NEAR(t["measured"]["cadence"].get<double>(), t["cadence"].get<double>(), 3.0);
  EXPECT_LE(t["lateral_m"].get<double>(), 0.042);

  // A search for the cycle instead of a clip: the walks nearest 1.4 m/s are 6, 7 and 8.
  json search = {{"operation", "fit_steps"},
                 {"search", {{"types", {"locomotion/walk"}}, {"gait", "walk"}, {"speed", 1.4}}},
                 {"distance", 3.0}};
  res = PostBlend(search);
  ASSERT_TRUE(res && res->status == 200) << (res ? res->body : "");
  const json found = json::parse(res->body);
  const std::string source = found["source"]["clip"].get<std::string>();
  EXPECT_TRUE(source == "synthetic-walk-6" || source == "synthetic-walk-7" ||
              source == "synthetic-walk-8")
      << source;
  EXPECT_NEAR(found["step_length"].get<double>() * found["steps"].get<int>(), 3.0, 1e-9);

  const std::string before = Fingerprint();
  json bad = request;
  bad.erase("distance");
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "missing");
  bad = request;
  bad["distance"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "positive");
  bad = request;
  bad["distance"] = "far";
  ExpectFieldProblem(PostBlend(bad), 400, "distance");
  bad = request;
  bad["steps"] = -1;
  ExpectFieldProblem(PostBlend(bad), 400, "steps");
  bad = request;
  bad["cycle"] = 999;
  ExpectFieldProblem(PostBlend(bad), 400, "cycle", "gait cycles");
  bad = request;
  bad["min_step"] = 0.9;
  bad["max_step"] = 0.5;
  ExpectFieldProblem(PostBlend(bad), 400, "max_step");
  bad = request;
  bad["min_step"] = 0.8;
  bad["max_step"] = 0.9;
  bad["distance"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "distance", "cannot be covered in whole steps");
  bad = request;
  bad["hold_seconds"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "hold_seconds");
  bad = request;
  bad["steps"] = 1;  // a 4.2 m step
  ExpectFieldProblem(PostBlend(bad), 400, "steps", "outside the step range");
  bad = request;
  bad["time"] = -1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "time");
  bad = request;
  bad["time"] = 0.5;  // 8.4 m/s
  ExpectFieldProblem(PostBlend(bad), 400, "time", "cannot be covered");
  bad = request;
  bad["min_cadence"] = 90.0;  // without a time
  ExpectFieldProblem(PostBlend(bad), 400, "min_cadence", "applies with");
  bad = request;
  bad["clip"] = "no-such-walk";
  ExpectFieldProblem(PostBlend(bad), 404, "clip", "no-such-walk");
  bad = request;
  bad["clip"] = "walk_a";  // no feet, no gait cycle
  ExpectFieldProblem(PostBlend(bad), 400, "clip", "no gait cycle");
  bad = request;
  bad["search"] = search["search"];
  ExpectFieldProblem(PostBlend(bad), 400, "search", "not both");
  bad = request;
  bad.erase("clip");
  ExpectFieldProblem(PostBlend(bad), 400, "clip", "missing");
  bad = request;
  bad["stride"] = 1.0;
  ExpectFieldProblem(PostBlend(bad), 400, "stride", "unknown field");
  bad = search;
  bad["search"].erase("speed");
  ExpectFieldProblem(PostBlend(bad), 400, "search.speed", "missing");
  bad = search;
  bad["search"]["gait"] = "jump";
  ExpectFieldProblem(PostBlend(bad), 400, "search.gait");
  bad = search;
  bad["search"]["tags"] = {"=x"};
  ExpectFieldProblem(PostBlend(bad), 400, "search.tags[0]");
  bad = search;
  bad["search"]["style"] = "test";
  ExpectFieldProblem(PostBlend(bad), 400, "search.style", "unknown field");
  bad = search;
  bad["search"]["types"] = {"locomotion/run"};
  ExpectFieldProblem(PostBlend(bad), 422, "search");
  bad = search;
  bad["cycle"] = 0;
  ExpectFieldProblem(PostBlend(bad), 400, "cycle");
  EXPECT_EQ(Fingerprint(), before);
}

TEST_F(ServiceTest, BlendSaveAsStoresTheResultForAuthorsOnly) {
  StoreSyntheticWalks();
  Start();
  const json synth = {
      {"operation", "synth"},
      {"types", {"locomotion/walk"}},
      {"tags", {"style=test"}},
      {"speed", 1.25},
      {"duration", 2.0},
      {"save_as", {{"name", "synth-1.25"}, {"group", "made/synth"}, {"tags", {{"take", "1"}}}}}};
  const json transition = {{"operation", "transition"},
                           {"from", {{"clip", "synthetic-walk-1"}, {"frame", 60}}},
                           {"to", {{"clip", "synthetic-walk-7"}, {"frame", 30}}},
                           {"save_as", {{"name", "walk-1-to-7"}}}};
  const json fit = {{"operation", "fit_steps"},
                    {"clip", "synthetic-walk-4"},
                    {"distance", 3.3},
                    {"save_as", {{"name", "walk-3.3m"}, {"group", "made/steps"}}}};
  // Storing needs the author role: a reader's token is refused, an anonymous call too; a plain
  // blend (no save_as) stays a read.
  const std::string before = Fingerprint();
  for (const json& request : {synth, transition, fit}) {
    SCOPED_TRACE(request["operation"].get<std::string>());
    ExpectFieldProblem(PostBlend(request, "reader"), 403, "save_as", "author");
    ExpectProblem(PostBlend(request, "none"), 401);
    json plain = request;
    plain.erase("save_as");
    auto res = PostBlend(plain, "reader");
    EXPECT_TRUE(res && res->status == 200) << (res ? res->body : "");
  }
  EXPECT_EQ(Fingerprint(), before);

  // Author and admin store; the answer is a 201 with the new clip's id and Location.
  struct Case {
    json request;
    std::string role, name, group;
  };
  for (const Case& c : {Case{synth, "author", "synth-1.25", "made/synth"},
                        Case{transition, "admin", "walk-1-to-7", ""},
                        Case{fit, "author", "walk-3.3m", "made/steps"}}) {
    SCOPED_TRACE(c.name);
    auto res = PostBlend(c.request, c.role);
    ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "");
    const json out = json::parse(res->body);
    const int64_t id = out["clip_id"].get<int64_t>();
    EXPECT_EQ(res->get_header_value("Location"), "/v1/clips/" + std::to_string(id));
    EXPECT_FALSE(out.contains("clip")) << "a stored result is fetched from its Location";
    auto stored = client_->Get(res->get_header_value("Location"), As("reader"));
    ASSERT_TRUE(stored && stored->status == 200);
    const json info = json::parse(stored->body);
    EXPECT_EQ(info["name"], c.name);
    EXPECT_EQ(info["group"], c.group);
    EXPECT_EQ(info["frame_count"], out["frames"]);
    EXPECT_EQ(info["id"], id);
    EXPECT_EQ(ClipId(c.name), id);
  }
  const json saved = json::parse(client_->Get("/v1/clips/synth-1.25", As("reader"))->body);
  EXPECT_EQ(saved["tags"]["take"], "1");
  EXPECT_EQ(saved["tags"]["synthesized"], "speed");
  // The stored transition is the one the service answers without save_as.
  {
    json plain = transition;
    plain.erase("save_as");
    const json answered = json::parse(PostBlend(plain)->body);
    const json frames =
        json::parse(client_->Get("/v1/clips/walk-1-to-7/frames?format=json", As("reader"))->body);
    ASSERT_EQ(frames["root_positions"].size(), answered["clip"]["frames"]["root_positions"].size());
    EXPECT_NEAR(frames["root_positions"].back()[2].get<double>(),
                answered["clip"]["frames"]["root_positions"].back()[2].get<double>(), 1e-5);
  }

  // Bad save_as fields are 400s naming them; a taken name is a 409; nothing is stored.
  const std::string after = Fingerprint();
  auto with_save = [&](const json& save) {
    json request = fit;
    request["save_as"] = save;
    return PostBlend(request, "author");
  };
  ExpectFieldProblem(with_save({{"name", ""}}), 400, "save_as.name", "empty");
  ExpectFieldProblem(with_save({{"name", "#3"}}), 400, "save_as.name", "'#'");
  ExpectFieldProblem(with_save({{"name", 3}}), 400, "save_as.name");
  ExpectFieldProblem(with_save({{"group", "made"}}), 400, "save_as.name", "missing");
  ExpectFieldProblem(with_save({{"name", "x"}, {"group", "made//steps"}}), 400, "save_as.group",
                     "empty segment");
  ExpectFieldProblem(with_save({{"name", "x"}, {"group", "../up"}}), 400, "save_as.group");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {{"bad key", "v"}}}}), 400,
                     "save_as.tags.bad key");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {{"k", 3}}}}), 400, "save_as.tags.k");
  ExpectFieldProblem(with_save({{"name", "x"}, {"tags", {"k=v"}}}), 400, "save_as.tags");
  ExpectFieldProblem(with_save({{"name", "x"}, {"replace", true}}), 400, "save_as.replace",
                     "unknown field");
  ExpectFieldProblem(with_save("x"), 400, "save_as");
  ExpectFieldProblem(with_save({{"name", "walk-3.3m"}}), 409, "save_as.name", "already exists");
  ExpectFieldProblem(with_save({{"name", "synthetic-walk-0"}}), 409, "save_as.name");
  // A bad operation field fails before anything is stored.
  json bad = fit;
  bad["distance"] = -2.0;
  ExpectFieldProblem(PostBlend(bad, "author"), 400, "distance");
  EXPECT_EQ(Fingerprint(), after);
}

}  // namespace
}  // namespace motionkb
