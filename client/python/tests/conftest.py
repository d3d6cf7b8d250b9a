"""Fixtures: real mspddp-server processes on 127.0.0.1 (plaintext, TLS, mutual TLS) and test
certificates made with openssl by deploy/make_certs.sh. Options: --server (the built binary),
--missions (the examples/missions folder), --make-certs (the script), --require-installed (fail unless mspddp_planner is imported from the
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
    parser.addoption("--make-certs", default=os.path.join(REPO, "deploy", "make_certs.sh"),
                     help="the script that makes the TLS test certificates")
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
def certs(request, tmp_path_factory):
    """Certificates made by deploy/make_certs.sh (the operator's script, deploy/README.md): a CA,
    a server certificate for localhost and 127.0.0.1, a client certificate; and, from a second
    run, another CA and a client certificate it signed (rogue_*). Paths by name, or read()."""
    script = request.config.getoption("--make-certs")
    d = tmp_path_factory.mktemp("certs")
    for sub in ("ours", "rogue"):
        proc = subprocess.run(["/bin/sh", script, str(d / sub), "localhost"], capture_output=True,
                              text=True, timeout=60, check=False)
        assert proc.returncode == 0, f"{script} failed:\n{proc.stdout}{proc.stderr}"
    names = {"ca.pem": "ours/ca.pem", "server.pem": "ours/server.pem",
             "server.key": "ours/server.key", "client.pem": "ours/client.pem",
             "client.key": "ours/client.key", "rogue_ca.pem": "rogue/ca.pem",
             "rogue_client.pem": "rogue/client.pem", "rogue_client.key": "rogue/client.key"}

    class Certs:
        dir = d

        @staticmethod
        def path(name):
            return str(d / names[name])

        @staticmethod
        def read(name):
            return (d / names[name]).read_bytes()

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
