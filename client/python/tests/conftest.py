"""Fixtures: real mspddp-server processes on 127.0.0.1 (plaintext, TLS, mutual TLS) and test
certificates made with openssl. Options: --server (the built binary), --missions (the
examples/missions folder), --require-installed (fail unless mspddp_planner is imported from the
interpreter's prefix, i.e. the installed package and not a source checkout)."""
import os
import re
import signal
import subprocess
import sys
import threading

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))


def pytest_addoption(parser):
    parser.addoption("--server", default=os.environ.get(
        "MSPDDP_SERVER", os.path.join(REPO, "build", "bin", "mspddp-server")),
        help="path of the mspddp-server binary")
    parser.addoption("--missions", default=os.path.join(REPO, "examples", "missions"),
                     help="folder of the mission files (PlanRequest JSON)")
    parser.addoption("--require-installed", action="store_true",
                     help="mspddp_planner must be the package installed in sys.prefix")


class ServerProcess:
    """mspddp-server on 127.0.0.1 with a port of the kernel's choosing (read from its log)."""

    def __init__(self, binary, *flags):
        if not os.access(binary, os.X_OK):
            raise RuntimeError(f"{binary} is not an executable (build mspddp-server, or pass "
                               "--server)")
        self.proc = subprocess.Popen([binary, "--listen=127.0.0.1:0", *flags],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.port = None
        self.lines = []
        found = threading.Event()

        def drain():  # keeps reading, so that the server never blocks on its log
            for line in self.proc.stdout:
                self.lines.append(line.rstrip())
                match = re.search(r"listening on \S+ port (\d+)", line)
                if match and self.port is None:
                    self.port = int(match.group(1))
                    found.set()
            found.set()

        self.reader = threading.Thread(target=drain, daemon=True)
        self.reader.start()
        if not found.wait(timeout=30) or self.port is None:
            self.proc.kill()
            self.proc.wait(timeout=10)
            raise RuntimeError("mspddp-server did not report its port:\n" + self.log())

    @property
    def target(self):
        return f"127.0.0.1:{self.port}"

    def log(self):
        return "\n".join(self.lines)

    def stop(self):
        """SIGTERM (a drain); returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait(timeout=10)
        self.reader.join(timeout=10)
        return code


@pytest.fixture(scope="session")
def server_binary(request):
    return os.path.abspath(request.config.getoption("--server"))


@pytest.fixture(scope="session")
def missions_dir(request):
    return os.path.abspath(request.config.getoption("--missions"))


@pytest.fixture(scope="session")
def start_server(server_binary):
    """start_server(*flags) -> ServerProcess; each is stopped with SIGTERM at the session's end
    and must exit 0."""
    started = []

    def start(*flags):
        server = ServerProcess(server_binary, "--grace=2", "--drain_linger=0", *flags)
        started.append(server)
        return server

    yield start
    failures = []
    for server in started:
        code = server.stop()
        if code != 0:
            failures.append(f"mspddp-server {server.proc.args} exited {code}:\n{server.log()}")
    assert not failures, "\n".join(failures)


@pytest.fixture(scope="session")
def plain_server(start_server):
    return start_server("--workers=2", "--max_waypoints=50", "--progress_every=1")


@pytest.fixture(scope="session")
def certs(tmp_path_factory):
    """A CA, a server certificate for localhost and 127.0.0.1, a client certificate, and a
    client certificate from another CA; paths by name, read with read()."""
    d = tmp_path_factory.mktemp("certs")
    (d / "server.ext").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\n"
                                  "extendedKeyUsage=serverAuth\nbasicConstraints=CA:FALSE\n")
    (d / "client.ext").write_text("extendedKeyUsage=clientAuth\nbasicConstraints=CA:FALSE\n")
    key = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]

    def openssl(*args):
        proc = subprocess.run(["openssl", *args], cwd=d, capture_output=True, text=True,
                              timeout=60, check=False)
        assert proc.returncode == 0, f"openssl {' '.join(args)} failed:\n{proc.stderr}"

    for ca, cn in (("ca", "mspddp-test-ca"), ("rogue_ca", "mspddp-rogue-ca")):
        openssl("req", "-x509", *key, "-days", "2", "-subj", "/CN=" + cn,
                "-keyout", ca + ".key", "-out", ca + ".pem")
    for leaf, cn, ca, ext in (("server", "localhost", "ca", "server.ext"),
                              ("client", "ground-station", "ca", "client.ext"),
                              ("rogue_client", "ground-station", "rogue_ca", "client.ext")):
        openssl("req", *key, "-subj", "/CN=" + cn, "-keyout", leaf + ".key", "-out",
                leaf + ".csr")
        openssl("x509", "-req", "-days", "2", "-in", leaf + ".csr", "-CA", ca + ".pem",
                "-CAkey", ca + ".key", "-CAcreateserial", "-out", leaf + ".pem",
                "-extfile", ext)

    class Certs:
        dir = d

        @staticmethod
        def path(name):
            return str(d / name)

        @staticmethod
        def read(name):
            return (d / name).read_bytes()

    return Certs


@pytest.fixture(scope="session")
def tls_server(start_server, certs):
    return start_server("--workers=1", "--tls_cert=" + certs.path("server.pem"),
                        "--tls_key=" + certs.path("server.key"))


@pytest.fixture(scope="session")
def mtls_server(start_server, certs):
    return start_server("--workers=1", "--tls_cert=" + certs.path("server.pem"),
                        "--tls_key=" + certs.path("server.key"),
                        "--tls_client_ca=" + certs.path("ca.pem"))


@pytest.fixture(scope="session", autouse=True)
def installed_package(request):
    """With --require-installed: the tests exercise the installed package, not the sources."""
    import mspddp_planner
    if request.config.getoption("--require-installed"):
        location = os.path.realpath(mspddp_planner.__file__)
        prefix = os.path.realpath(sys.prefix)
        assert location.startswith(prefix + os.sep), (
            f"mspddp_planner imported from {location}, not from the environment {prefix}")
    return mspddp_planner
