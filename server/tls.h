#pragma once

// Server transport credentials from PEM files: plaintext when no file is given, TLS with a
// certificate and key, mutual TLS (clients must present a certificate signed by the client CA)
// when a client CA is given too.

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "grpcpp/security/server_credentials.h"

namespace mspddp::server {

struct ServerTlsFiles {
  std::string cert_file;       // PEM certificate chain; "" with key_file "" = plaintext
  std::string key_file;        // PEM private key of cert_file
  std::string client_ca_file;  // PEM CA(s) for client certificates; "" = no client auth
};

// InvalidArgument naming the flag and its config field (`--tls_key (tls_key_file)`, ...) and the
// file for a missing pair, an unreadable file, a file that holds no certificate or key, a key
// that does not match the certificate, and a server certificate outside its validity period.
// gRPC 1.51 itself would only fail at bind time ("cannot listen") or at the first handshake.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerTlsFiles& files);

// Reads a whole PEM file; InvalidArgument naming `field` when it is unreadable, empty or not PEM.
absl::StatusOr<std::string> ReadPemFile(const std::string& field, const std::string& path);

}  // namespace mspddp::server
