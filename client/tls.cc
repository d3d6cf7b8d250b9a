#include "client/tls.h"

#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace mspddp::client {
namespace {

absl::StatusOr<std::string> ReadPem(const std::string& flag, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(flag, ": cannot read '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  if (!absl::StrContains(text.str(), "-----BEGIN ")) {
    return absl::InvalidArgumentError(absl::StrCat(flag, ": '", path, "' is not a PEM file"));
  }
  return text.str();
}

}  // namespace

bool ClientTls::enabled() const {
  return !ca_file.empty() || !cert_file.empty() || !key_file.empty() || !server_name.empty();
}

absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> MakeChannelCredentials(
    const ClientTls& tls) {
  if (!tls.enabled()) return grpc::InsecureChannelCredentials();
  if (tls.cert_file.empty() != tls.key_file.empty()) {
    return absl::InvalidArgumentError(tls.cert_file.empty() ? "--tls-key: needs --tls-cert"
                                                            : "--tls-cert: needs --tls-key");
  }
  grpc::SslCredentialsOptions options;  // empty roots: gRPC uses the system's
  if (!tls.ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPem("--tls-ca", tls.ca_file);
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *ca;
  }
  if (!tls.cert_file.empty()) {
    absl::StatusOr<std::string> cert = ReadPem("--tls-cert", tls.cert_file);
    if (!cert.ok()) return cert.status();
    absl::StatusOr<std::string> key = ReadPem("--tls-key", tls.key_file);
    if (!key.ok()) return key.status();
    options.pem_cert_chain = *cert;
    options.pem_private_key = *key;
  }
  return grpc::SslCredentials(options);
}

void ApplyTlsChannelArgs(const ClientTls& tls, grpc::ChannelArguments* args) {
  if (!tls.server_name.empty()) args->SetSslTargetNameOverride(tls.server_name);
}

}  // namespace mspddp::client
