#pragma once
// `motionkb bench slow-clients`: what N dripping clients cost everyone else. Latency of health
// and search probes from 127.0.0.1 with no slow clients, then with N connections from
// 127.0.0.2 each holding a half-sent request and dripping a header line every 2 s; printed as
// JSON (median and p99 in milliseconds).

namespace motionkb {

struct BenchSlowClientsArgs {
  int clients = 1000;  // dripping connections
  int probes = 200;    // of each kind, per phase
  int threads = 0;     // the service's workers (0: its default)
};

int RunSlowClientsBenchmark(const BenchSlowClientsArgs& args);

}  // namespace motionkb
