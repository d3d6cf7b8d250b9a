#pragma once

// Channel credentials for mspddp-client: plaintext, or TLS checked against a CA (the system's
// roots when none is given), optionally with a client certificate for servers that require one.

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace mspddp::client {

struct ClientTls {
  std::string ca_file;      // --tls-ca: PEM roots the server's certificate must chain to
  std::string cert_file;    // --tls-cert: PEM client certificate (mutual TLS)
  std::string key_file;     // --tls-key: its private key
  std::string server_name;  // --tls-server-name: name to check instead of the target's host
  // Any of the above set means TLS.
  bool enabled() const;
};

// InvalidArgument naming the flag for an unreadable file or a certificate without its key.
absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeChannelCredentials(
    const ClientTls& tls);

// The channel arguments TLS needs (the server name override) added to `args`.
void ApplyTlsChannelArgs(const ClientTls& tls, grpc::ChannelArguments* args);

}  // namespace mspddp::client
