// Row "TLS key not matching the certificate, or garbage: 'cannot listen on ... (address in use
// or invalid)', not naming the key flag", and an expired server certificate (issue 20). The
// mspddp-server program refuses to start, exits non-zero and names the flag and the file; a
// server with a certificate that expired would have started and failed every handshake.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tests/reliability/reliability_util.h"
#include "tests/support/process_util.h"

namespace mspddp::reliability {
namespace {

class TlsStartTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string log;
    std::optional<TestCerts> made = MakeTestCerts(&log);
    ASSERT_TRUE(made.has_value()) << "openssl failed:\n" << log;
    certs_ = new TestCerts(*made);
    // A server certificate signed by the CA that expired a day before it was made (-days -1:
    // its notAfter is before its notBefore, and in the past).
    const std::string d = certs_->dir + "/";
    expired_cert_ = new std::string(d + "expired.pem");
    expired_key_ = new std::string(d + "expired.key");
    const std::string command = absl::StrCat(
        "openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -subj /CN=localhost "
        "-keyout ",
        *expired_key_, " -out ", d, "expired.csr && openssl x509 -req -days -1 -in ", d,
        "expired.csr -CA ", certs_->ca_cert, " -CAkey ", d, "ca.key -CAcreateserial -out ",
        *expired_cert_, " -extfile ", d, "server.ext 2>&1");
    FILE* pipe = popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char buffer[512];
    while (fgets(buffer, sizeof(buffer), pipe) != nullptr) log.append(buffer);
    ASSERT_EQ(pclose(pipe), 0) << log;
  }
  static void TearDownTestSuite() {
    delete certs_;
    delete expired_cert_;
    delete expired_key_;
  }

  // The program's exit code and output with these TLS flags, bounded: a server that starts
  // anyway is killed after 20 s (exit -1).
  static testing_util::ProcessResult Run(const std::vector<std::string>& tls_flags) {
    std::vector<std::string> argv = {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1"};
    argv.insert(argv.end(), tls_flags.begin(), tls_flags.end());
    return testing_util::RunProcess(argv, /*timeout_s=*/20);
  }

  static std::string Garbage(const std::string& kind) {
    const std::string path = testing_util::UniqueTempPath(".pem");
    std::ofstream(path) << "-----BEGIN " << kind << "-----\nbm90IGEga2V5\n-----END " << kind
                        << "-----\n";
    return path;
  }

  static TestCerts* certs_;
  static std::string* expired_cert_;
  static std::string* expired_key_;
};
TestCerts* TlsStartTest::certs_ = nullptr;
std::string* TlsStartTest::expired_cert_ = nullptr;
std::string* TlsStartTest::expired_key_ = nullptr;

// Each expected text must be in the program's output.
void ExpectRefused(const testing_util::ProcessResult& result,
                   const std::vector<std::string>& expected) {
  EXPECT_EQ(result.exit_code, 1) << result.out << result.err;
  const std::string output = result.out + result.err;
  for (const std::string& text : expected) {
    EXPECT_NE(output.find(text), std::string::npos) << "'" << text << "' not in:\n" << output;
  }
  EXPECT_EQ(output.find("cannot listen"), std::string::npos) << output;
}

TEST_F(TlsStartTest, AKeyThatDoesNotMatchTheCertificateIsNamedWithBothFlagsAndFiles) {
  // The client's key: a valid key, of another certificate.
  ExpectRefused(
      Run({"--tls_cert=" + certs_->server_cert, "--tls_key=" + certs_->client_key}),
      {"--tls_key", certs_->client_key, "does not match --tls_cert", certs_->server_cert});
}

TEST_F(TlsStartTest, GarbagePemIsNamedByItsFlagAndFile) {
  const std::string bad_cert = Garbage("CERTIFICATE");
  ExpectRefused(Run({"--tls_cert=" + bad_cert, "--tls_key=" + certs_->server_key}),
                {"--tls_cert", bad_cert, "no PEM certificate"});
  const std::string bad_key = Garbage("PRIVATE KEY");
  ExpectRefused(Run({"--tls_cert=" + certs_->server_cert, "--tls_key=" + bad_key}),
                {"--tls_key", bad_key, "no PEM private key"});
  const std::string bad_ca = Garbage("CERTIFICATE");
  ExpectRefused(Run({"--tls_cert=" + certs_->server_cert, "--tls_key=" + certs_->server_key,
                     "--tls_client_ca=" + bad_ca}),
                {"--tls_client_ca", bad_ca, "no PEM certificate"});
}

TEST_F(TlsStartTest, AnExpiredServerCertificateIsRefusedAtStart) {
  ExpectRefused(Run({"--tls_cert=" + *expired_cert_, "--tls_key=" + *expired_key_}),
                {"--tls_cert", *expired_cert_, "expired"});
}

// The good pair still starts (the checks refuse only what gRPC would fail on).
TEST_F(TlsStartTest, AValidPairStarts) {
  const std::string log = testing_util::UniqueTempPath(".log");
  const int pid = testing_util::SpawnBackground(
      {MSPDDP_SERVER_BIN, "--listen=127.0.0.1:0", "--workers=1",
       "--tls_cert=" + certs_->server_cert, "--tls_key=" + certs_->server_key,
       "--tls_client_ca=" + certs_->ca_cert},
      log);
  ASSERT_GT(pid, 0);
  bool listening = false;
  for (int i = 0; i < 1000 && !listening; ++i) {
    listening = testing_util::ReadFile(log).find("listening on") != std::string::npos;
    if (!listening) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(listening) << testing_util::ReadFile(log);
  EXPECT_EQ(testing_util::StopProcess(pid, SIGTERM, 60), 0) << testing_util::ReadFile(log);
}

}  // namespace
}  // namespace mspddp::reliability
