#!/usr/bin/python3
"""Checks the layers by the #include lines of the sources.

  core/    the solver: includes nothing of the service's (server/, client/), of the generated
           proto code (*.pb.h, mspddp/planner/..., google/protobuf, google/rpc, grpc/health) or
           of gRPC (grpc/, grpcpp/, grpc++/), nor of bench/ or tests/.
  client/  talks the wire contract: of server/ it includes only what the embedded mode
           (mspddp-client --embedded, client/main.cc) needs to run the service in-process.

Usage: check_includes.py SOURCE_DIR   prints each violation as path:line and exits 1 if any.
       check_includes.py --self-test  checks that violations in a scratch tree are found.
"""

import os
import re
import sys
import tempfile

SOURCE_SUFFIXES = (".h", ".hh", ".hpp", ".inc", ".ipp", ".cc", ".cpp", ".cxx")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')

# What core/ must not include: (prefix or suffix test, reason).
CORE_FORBIDDEN = [
    (lambda h: h.startswith("server/"), "the service (server/)"),
    (lambda h: h.startswith("client/"), "the client (client/)"),
    (lambda h: h.startswith("bench/"), "the benchmarks (bench/)"),
    (lambda h: h.startswith("tests/"), "the tests (tests/)"),
    (lambda h: h.endswith(".pb.h"), "generated proto code (*.pb.h)"),
    (lambda h: h.startswith("mspddp/planner/"), "the wire contract (mspddp/planner/)"),
    (lambda h: h.startswith(("google/protobuf/", "google/rpc/", "grpc/health/")),
     "protobuf or generated proto code"),
    (lambda h: h.startswith(("grpc/", "grpcpp/", "grpc++/")), "gRPC"),
]

# The server/ headers client/ may include: the embedded mode's in-process server.
CLIENT_ALLOWED_SERVER_HEADERS = {"server/planner_server.h"}


def sources(root, folder):
    top = os.path.join(root, folder)
    for directory, _, files in os.walk(top):
        for name in sorted(files):
            if name.endswith(SOURCE_SUFFIXES):
                yield os.path.join(directory, name)


def includes(path):
    with open(path, encoding="utf-8", errors="replace") as f:
        for number, line in enumerate(f, start=1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(2).strip()


def violations(root):
    found = []
    for path in sources(root, "core"):
        rel = os.path.relpath(path, root)
        for number, header in includes(path):
            for forbidden, what in CORE_FORBIDDEN:
                if forbidden(header):
                    found.append(f'{rel}:{number}: includes "{header}": core/ must not include '
                                 f"{what}")
                    break
    for path in sources(root, "client"):
        rel = os.path.relpath(path, root)
        for number, header in includes(path):
            if header.startswith("server/") and header not in CLIENT_ALLOWED_SERVER_HEADERS:
                allowed = ", ".join(sorted(CLIENT_ALLOWED_SERVER_HEADERS))
                found.append(f'{rel}:{number}: includes "{header}": client/ may include only '
                             f"{allowed} of server/ (the embedded mode)")
    return found


def check(root):
    if not os.path.isdir(os.path.join(root, "core")):
        print(f"check_includes: {root} has no core/ folder", file=sys.stderr)
        return 2
    found = violations(root)
    for line in found:
        print(line)
    if found:
        print(f"check_includes: {len(found)} layering violation(s)")
        return 1
    print("check_includes: core/ and client/ keep to their layers")
    return 0


def self_test():
    files = {
        "core/ok.h": '#include <vector>\n#include "absl/status/status.h"\n#include "core/ok2.h"\n',
        "core/ddp/bad.h": '// a comment\n#include "server/validate.h"\n',
        "core/bad_proto.cc": '#include <string>\n\n  #  include "mspddp/planner/v1/planner.pb.h"\n',
        "core/bad_grpc.h": "#include <grpcpp/grpcpp.h>\n",
        "client/main.cc": '#include "server/planner_server.h"\n#include "core/mission.h"\n',
        "client/bad.cc": '#include "client/rpc.h"\n#include "server/planner_service.h"\n',
    }
    expected = [
        "client/bad.cc:2:",
        "core/bad_grpc.h:1:",
        "core/bad_proto.cc:3:",
        "core/ddp/bad.h:2:",
    ]
    with tempfile.TemporaryDirectory() as root:
        for rel, text in files.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w", encoding="utf-8") as f:
                f.write(text)
        found = sorted(violations(root))
        got = [line.split(" ", 1)[0] for line in found]
        if got != expected:
            print("check_includes self-test: expected violations at", expected, "got:")
            for line in found:
                print("  " + line)
            return 1
        if check(root) != 1:
            print("check_includes self-test: a tree with violations did not fail")
            return 1
    print("check_includes self-test: every planted violation was found, nothing else")
    return 0


def main(argv):
    if len(argv) == 2 and argv[1] == "--self-test":
        return self_test()
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    return check(argv[1])


if __name__ == "__main__":
    sys.exit(main(sys.argv))
