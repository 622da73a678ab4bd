#include "bench/bench_cli.h"

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

#include "api/cli/cli_support.h"
#include "bench/bench_authoring.h"
#include "bench/bench_blend.h"
#include "bench/bench_data_version.h"
#include "bench/bench_front.h"
#include "bench/bench_gltf.h"
#include "bench/bench_import.h"
#include "bench/bench_locomotion.h"
#include "bench/bench_plan.h"
#include "bench/bench_search.h"
#include "bench/bench_upload.h"

namespace motionkb {
namespace {

// The parsed arguments of every subcommand; alive until the chosen one has run.
struct BenchArgs {
  std::string library;  // --library (api/cli/cli_support.h AddLibraryOption)
  BenchImportArgs import;
  BenchGltfArgs gltf;
  BenchBakeArgs bake;
  BenchSlowClientsArgs slow_clients;
  BenchUploadArgs upload;
  BenchDataVersionArgs data_version;
  BenchSearchArgs search;
  BenchAnalyzeArgs analyze;
  BenchBlendArgs blend;
  BenchSynthArgs synth;
  BenchPlanArgs plan;
};

// import, gltf, bake: readers, writers and the B-splines on files and synthetic clips.
void AddFormatBenchmarks(CLI::App& app, BenchArgs& a, std::function<int()>& run) {
  auto* bench_import = app.add_subcommand(
      "import", "BVH parse and parse+store throughput over a folder, against a from_chars loop");
  bench_import->add_option("dir", a.import.dir, "folder of .bvh files")->required();
  bench_import->add_option("--repeat", a.import.repeat, "runs per measurement (median reported)")
      ->check(CLI::Range(1, 1000));
  bench_import->callback([&] { run = [&] { return RunImportBenchmark(a.import); }; });
  auto* bench_gltf = app.add_subcommand(
      "gltf", "GLB export (with the mannequin) and import of a synthetic clip, medians as JSON");
  bench_gltf->add_option("--frames", a.gltf.frames, "frames of the clip (default 1000)")
      ->check(CLI::Range(2, 1'000'000));
  bench_gltf->add_option("--repeat", a.gltf.repeat, "runs per measurement (default 50)")
      ->check(CLI::Range(1, 100'000));
  bench_gltf->callback([&] { run = [&] { return RunGltfBenchmark(a.gltf); }; });
  auto* bench_bake = app.add_subcommand(
      "bake", "keyframe clip baking through the B-splines against slerp between keys, as JSON");
  bench_bake->add_option("--seconds", a.bake.seconds, "clip duration (default 3)")
      ->check(CLI::Range(0.01, 3600.0));
  bench_bake->add_option("--keys", a.bake.keys, "keys per track (default 9)")
      ->check(CLI::Range(2, 100'000));
  bench_bake->add_option("--repeat", a.bake.repeat, "runs per measurement (default 200)")
      ->check(CLI::Range(1, 100'000));
  bench_bake->callback([&] { run = [&] { return RunBakeBenchmark(a.bake); }; });
}

// slow-clients, upload: the service's front and its writer.
void AddServiceBenchmarks(CLI::App& app, BenchArgs& a, std::function<int()>& run) {
  auto* bench_slow = app.add_subcommand(
      "slow-clients", "health and search latency with and without N dripping clients, as JSON");
  bench_slow->add_option("--clients", a.slow_clients.clients, "dripping connections (default 1000)")
      ->check(CLI::Range(1, 100'000));
  bench_slow->add_option("--probes", a.slow_clients.probes, "probes of each kind (default 200)")
      ->check(CLI::Range(1, 100'000));
  bench_slow->add_option("--threads", a.slow_clients.threads, "service workers (default: serve's)")
      ->check(CLI::Range(0, 1024));
  bench_slow->callback([&] { run = [&] { return RunSlowClientsBenchmark(a.slow_clients); }; });

  auto* bench_upload = app.add_subcommand(
      "upload", "one clip upload's write and index reload as the library grows, medians as JSON");
  bench_upload->add_option("--clips", a.upload.clips, "library sizes (default 40 2800)")
      ->check(CLI::Range(1, 1'000'000));
  bench_upload->add_option("--repeat", a.upload.repeat, "uploads per size (default 31)")
      ->check(CLI::Range(1, 100'000));
  bench_upload->add_option("--frames", a.upload.frames, "frames per upload (default 120)")
      ->check(CLI::Range(2, 1'000'000));
  bench_upload->callback([&] { run = [&] { return RunUploadBenchmark(a.upload); }; });

  auto* bench_version = app.add_subcommand(
      "data-version",
      "the per-request PRAGMA data_version check against sqlite3_exec and whole requests, as JSON");
  bench_version
      ->add_option("--segments", a.data_version.segments,
                   "gait cycles of the synthetic library (default 2000)")
      ->check(CLI::Range(10, 10'000'000));
  bench_version
      ->add_option("--repeat", a.data_version.repeat, "calls per measurement (default 2000)")
      ->check(CLI::Range(50, 10'000'000));
  bench_version
      ->add_option("--requests", a.data_version.requests,
                   "requests of each kind to the service (default 300)")
      ->check(CLI::Range(1, 1'000'000));
  bench_version->callback([&] { run = [&] { return RunDataVersionBenchmark(a.data_version); }; });
}

// search, analyze: the index and the gait analysis.
void AddAnalysisBenchmarks(CLI::App& app, BenchArgs& a, std::function<int()>& run) {
  auto* bench_search = app.add_subcommand(
      "search", "search latency (p50/p99) on a library and on a synthetic one, as JSON");
  bench_search
      ->add_option("--synthetic", a.search.synthetic,
                   "also build a synthetic library of this many segments (0: none)")
      ->check(CLI::Range(0, 10'000'000));
  bench_search
      ->add_option("--queries", a.search.queries, "distinct queries per library (default 200)")
      ->check(CLI::Range(1, 100'000));
  bench_search
      ->add_option("--repeat", a.search.repeat,
                   "times each query runs (default 20); index rebuilds measured 5 times")
      ->check(CLI::Range(1, 100'000));
  bench_search->callback([&run, &app, &a] {
    run = [&] {
      // Only a library named on the command line is measured ($MOTIONKB_LIBRARY is not).
      a.search.library = app.get_option("--library")->count() > 0 ? a.library : "";
      return RunSearchBenchmark(a.search);
    };
  });
  auto* bench_analyze = app.add_subcommand(
      "analyze", "gait analysis cost per 1000 frames over a folder of BVH files, as JSON");
  bench_analyze->add_option("dir", a.analyze.dir, "folder of .bvh files")->required();
  bench_analyze->add_option("--repeat", a.analyze.repeat, "runs (median reported)")
      ->check(CLI::Range(1, 1000));
  bench_analyze->callback([&run, &a] { run = [&] { return RunAnalysisBenchmark(a.analyze); }; });
}

// synth, blend: phase-aligned synthesis and pose blending (the order of `motionkb --help`).
void AddMotionBenchmarks(CLI::App& app, BenchArgs& a, std::function<int()>& run) {
  auto* bench_synth = app.add_subcommand(
      "synth",
      "sweep speed and turn-rate targets through synthesis; time the phase-aligned "
      "blend of a one-second cycle from three sources");
  bench_synth->add_option("--type", a.synth.types, "motion type (default walk)");
  bench_synth->add_option("--tag", a.synth.tags, "sources carry this tag; repeatable");
  bench_synth->add_option("--targets", a.synth.targets, "targets per sweep (default 10)")
      ->check(CLI::Range(2, 1000));
  bench_synth->add_option("--duration", a.synth.duration, "s per synthesized motion (default 4)")
      ->check(CLI::PositiveNumber);
  bench_synth->add_option("--repeat", a.synth.repeat, "timing runs (default 200)")
      ->check(CLI::Range(1, 100000));
  bench_synth->callback([&run, &a] {
    a.synth.library = a.library;
    run = [&] { return RunSynthBenchmark(a.synth); };
  });

  auto* bench_blend = app.add_subcommand(
      "blend", "sampling, 4-pose blending and sample+blend+FK cost (ns/op), transition quality");
  bench_blend->add_option("--repeat", a.blend.repeat, "batches per figure (median; default 31)")
      ->check(CLI::Range(1, 100000));
  bench_blend->add_option("--dir", a.blend.dir,
                          "Bandai BVH folder (default $MOTIONKB_MOCAP_DIR/bandai-namco-1)");
  bench_blend->callback([&run, &a] { run = [&] { return RunBlendBenchmark(a.blend); }; });

  auto* bench_plan = app.add_subcommand(
      "plan", "schedule + sync of random crowds (2 x 30 s, 100 x 60 s), ms and us/character-s");
  bench_plan->add_option("--repeat", a.plan.repeat, "runs per crowd (median; default 5)")
      ->check(CLI::Range(1, 1000));
  bench_plan->callback([&run, &a] { run = [&] { return RunPlanBenchmark(a.plan); }; });
}

}  // namespace

int RunBenchCli(int argc, char** argv) {
  CLI::App app{
      "motionkb-bench: motionkb's benchmarks, each printing JSON (also run as "
      "`motionkb bench`)",
      "motionkb-bench"};
  app.require_subcommand(1);
  app.fallthrough();
  BenchArgs a;
  AddLibraryOption(app, a.library);  // as motionkb's
  std::function<int()> run;
  AddFormatBenchmarks(app, a, run);
  AddServiceBenchmarks(app, a, run);
  AddAnalysisBenchmarks(app, a, run);
  AddMotionBenchmarks(app, a, run);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitUsage;
  }
  return run ? run() : kExitUsage;
}

}  // namespace motionkb
