#include "server/tls.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <fstream>
#include <memory>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace mspddp::server {
namespace {

// The flags of mspddp-server and the ServerConfig fields they set, as the messages name them.
constexpr char kCertFlag[] = "--tls_cert (tls_cert_file)";
constexpr char kKeyFlag[] = "--tls_key (tls_key_file)";
constexpr char kCaFlag[] = "--tls_client_ca (tls_client_ca_file)";

// OpenSSL is what gRPC 1.51 links for its TLS (Debian's libgrpc29 needs libssl3): the same parser
// the handshake would use, asked at start instead.
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
using Bio = std::unique_ptr<BIO, BioFree>;
using Certificate = std::unique_ptr<X509, X509Free>;
using PrivateKey = std::unique_ptr<EVP_PKEY, KeyFree>;

Bio MemoryBio(const std::string& pem) {
  return Bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
}

// The first certificate of a PEM chain (the server's own, by TLS's order); null if none parses.
Certificate FirstCertificate(const std::string& pem) {
  Bio bio = MemoryBio(pem);
  Certificate cert(bio ? PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  ERR_clear_error();  // OpenSSL's queue is per thread: leave nothing for gRPC's handshakes
  return cert;
}

PrivateKey ReadPrivateKey(const std::string& pem) {
  Bio bio = MemoryBio(pem);
  PrivateKey key(bio ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr) : nullptr);
  ERR_clear_error();
  return key;
}

std::string TimeText(const ASN1_TIME* time) {
  Bio bio(BIO_new(BIO_s_mem()));
  if (!bio || ASN1_TIME_print(bio.get(), time) != 1) return "?";
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio.get(), &data);
  return std::string(data, static_cast<size_t>(size));
}

// The pair gRPC would serve: a certificate, its key, and within its validity period now. An
// expired certificate would start the server and fail every handshake (clients see UNAVAILABLE),
// which only the clients' logs would tell.
absl::Status CheckServerPair(const ServerTlsFiles& files, const std::string& cert_pem,
                             const std::string& key_pem) {
  const Certificate cert = FirstCertificate(cert_pem);
  if (cert == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat(kCertFlag, ": '", files.cert_file, "' holds no PEM certificate"));
  }
  const PrivateKey key = ReadPrivateKey(key_pem);
  if (key == nullptr) {
    return absl::InvalidArgumentError(
        absl::StrCat(kKeyFlag, ": '", files.key_file, "' holds no PEM private key"));
  }
  const bool match = X509_check_private_key(cert.get(), key.get()) == 1;
  ERR_clear_error();
  if (!match) {
    return absl::InvalidArgumentError(absl::StrCat(kKeyFlag, ": '", files.key_file,
                                                   "' does not match ", kCertFlag, " '",
                                                   files.cert_file, "'"));
  }
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(kCertFlag, ": the certificate in '",
                                                   files.cert_file, "' expired on ",
                                                   TimeText(X509_get0_notAfter(cert.get()))));
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) {
    return absl::InvalidArgumentError(absl::StrCat(kCertFlag, ": the certificate in '",
                                                   files.cert_file, "' is not valid before ",
                                                   TimeText(X509_get0_notBefore(cert.get()))));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::string> ReadPemFile(const std::string& field, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::InvalidArgumentError(absl::StrCat(field, ": cannot read '", path, "'"));
  std::ostringstream text;
  text << in.rdbuf();
  // gRPC would only fail later, at bind or handshake time, with a vaguer message.
  if (!absl::StrContains(text.str(), "-----BEGIN ")) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": '", path, "' is not a PEM file"));
  }
  return text.str();
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeServerCredentials(
    const ServerTlsFiles& files) {
  if (files.cert_file.empty() && files.key_file.empty()) {
    if (!files.client_ca_file.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat(kCaFlag,
                       ": needs --tls_cert and --tls_key (tls_cert_file, tls_key_file): mutual TLS "
                       "is TLS"));
    }
    return grpc::InsecureServerCredentials();
  }
  if (files.cert_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(kCertFlag, ": is required with --tls_key"));
  }
  if (files.key_file.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(kKeyFlag, ": is required with --tls_cert"));
  }
  absl::StatusOr<std::string> cert = ReadPemFile(kCertFlag, files.cert_file);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPemFile(kKeyFlag, files.key_file);
  if (!key.ok()) return key.status();
  if (absl::Status pair = CheckServerPair(files, *cert, *key); !pair.ok()) return pair;

  grpc::SslServerCredentialsOptions options(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  options.pem_key_cert_pairs.push_back({*key, *cert});
  if (!files.client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPemFile(kCaFlag, files.client_ca_file);
    if (!ca.ok()) return ca.status();
    if (FirstCertificate(*ca) == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat(kCaFlag, ": '", files.client_ca_file, "' holds no PEM certificate"));
    }
    options.pem_root_certs = *ca;
    options.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

}  // namespace mspddp::server
