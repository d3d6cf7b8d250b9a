#pragma once

// How one server runs: every setting and its default, in one place (mspddp-server's flags take
// their defaults from a default ServerConfig). The request limits are embedded.

#include <cstdint>
#include <string>

#include "server/validate.h"

namespace mspddp::server {

struct ServerConfig {
  std::string listen_address = "0.0.0.0:50051";  // "" = in-process only (no port)
  int workers = 0;                               // 0 = hardware_concurrency
  int max_queue = 64;
  // What one request may ask (mspddp-server's --max_waypoints, --max_steps, --max_total_steps).
  // max_total_steps, steps_per_segment x segments, bounds one solve's memory (docs/security.md)
  // whatever the split between waypoints and steps.
  RequestLimits limits;
  int max_request_bytes = 1 << 20;  // larger requests end RESOURCE_EXHAUSTED before parsing
  // The memory the calls in flight may hold together, by each plan's estimate
  // (server/memory_budget.h); a call that would exceed it ends RESOURCE_EXHAUSTED before it is
  // queued. 0 = no budget (max_total_steps and the workers still bound one solve each).
  int64_t memory_budget_mb = 0;
  // Seconds a call's final item (its result, or its status) may take to reach a client that does
  // not read it before the call is cancelled (server/send_deadline.h): what bounds the time an
  // unread result holds its memory, and its share of the memory budget. 0 = no bound.
  double max_send_s = 60;
  int default_progress_every = 1;
  double grace_s = 10;  // drain time on shutdown
  // During a drain, and on a connection old enough that max_connection_age may have sent it its
  // GOAWAY, a call holds its final status back this long after its result is written (in a drain,
  // within the grace), so that the client has read the result before the call's end lets gRPC
  // close the connection: a close with the client's acknowledgements unread resets it, and the
  // client loses what it had not read yet (docs/security.md, server/connection_ages.h).
  double drain_linger_s = 1.0;
  std::string instance_id;  // "" = generated (hostname + random)
  // Close client connections after this age (0 = never) so that clients re-resolve and spread
  // over replicas; calls in flight get max_connection_age_grace_s more to finish.
  double max_connection_age_s = 0;
  double max_connection_age_grace_s = 600;
  // PEM files; all empty = plaintext (loopback and trusted networks only, see docs/security.md).
  // A client CA makes it mutual TLS: clients without a certificate it signed are refused.
  std::string tls_cert_file;
  std::string tls_key_file;
  std::string tls_client_ca_file;
  // Operations (docs/security.md): Prometheus metrics over HTTP at /metrics, and a plaintext port
  // serving only grpc.health.v1 (for probes that cannot present a client certificate), each
  // host:port with port 0 = any; "" = off.
  std::string metrics_listen;
  std::string health_listen;
  // What one client connection may hold (docs/security.md): HTTP/2 streams open at once; more
  // wait in the client until one ends. Each stream can hold at most one result the client has
  // not read (the memory budget counts it), so this bounds a connection's unread results.
  int max_concurrent_streams = 100;
  // grpc.reflection.v1alpha on the main port. Off: Debian's gRPC 1.51 reflection service answers
  // the n-th request on a stream with the n answers so far (1 000 requests: 1.4 GB for 37 KB).
  bool reflection = false;
  // Every this many seconds, a check that gRPC still accepts connections on listen_address
  // (server/accept_watchdog.h); when it does not, health turns NOT_SERVING and
  // PlannerServer::accepting_stopped() true (mspddp-server then drains and exits 3). 0 = off.
  double accept_check_s = 10;
};

}  // namespace mspddp::server
