#pragma once
// A raw TCP client socket for the slow-client benchmark (bench_front) and the service's front
// tests: they hold half-sent requests open, which an HTTP client library cannot do.

namespace motionkb {

// A TCP connection to 127.0.0.1:`port` from the loopback address `source` (any 127.0.0.0/8
// address is this host; the service counts each as another client for its per-address cap).
// The connected socket (close-on-exec; the caller closes it), or -1 with errno set.
int ConnectFromLoopback(int port, const char* source = "127.0.0.1");

}  // namespace motionkb
