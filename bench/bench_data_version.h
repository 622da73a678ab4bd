#pragma once
// `motionkb bench data-version`: what the service's per-request check for other processes'
// writes costs (issue 11, item 8: Service::Impl::Index() asks its watcher connection for
// `PRAGMA data_version` before every search, synth and blend). Printed as JSON, medians in
// microseconds, beside same-run baselines: the bare statement through sqlite3_exec on a
// connection of its own, a trivial `SELECT 1` through sqlite3_exec, and, for scale, a whole
// search request and a health request (which does not check) to an in-process service.

namespace motionkb {

struct BenchDataVersionArgs {
  int segments = 2000;  // gait cycles of the synthetic library (about a tenth as many clips)
  int repeat = 2000;    // calls per in-process measurement, in batches of 50
  int requests = 300;   // requests of each kind to the service
};

int RunDataVersionBenchmark(const BenchDataVersionArgs& args);

}  // namespace motionkb
