"""Builds mspddp_planner with its gRPC stubs generated from the repository's proto/ folder.

Metadata is in pyproject.toml; this only adds the generation step to build_py (protoc and
/usr/bin/grpc_python_plugin from Debian's protobuf-compiler and protobuf-compiler-grpc). The
protos are read from ../../proto (pip builds a local folder in place), or MSPDDP_PROTO_ROOT.
"""
import os
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import generate_stubs  # noqa: E402  (beside this file)


class BuildPyWithStubs(build_py):
    def run(self):
        super().run()
        proto_root = os.environ.get("MSPDDP_PROTO_ROOT", generate_stubs.DEFAULT_PROTO_ROOT)
        written = generate_stubs.generate(os.path.abspath(proto_root),
                                          os.path.join(self.build_lib, "mspddp_planner"))
        print(f"generated {len(written)} stub modules from {proto_root}")


setup(
    packages=["mspddp_planner"],
    package_data={"mspddp_planner": ["py.typed"]},
    cmdclass={"build_py": BuildPyWithStubs},
)
