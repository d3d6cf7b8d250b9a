#!/usr/bin/python3
"""Runs scripts/check_deploy.py on the real deploy/ (must pass) and on broken copies (each must fail
with the rule it breaks), so the check itself is shown able to fail."""
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = sys.argv[1]
CHECK = os.path.join(ROOT, "scripts", "check_deploy.py")

# (description, file under deploy/, text to replace, replacement, expected message fragment)
MUTATIONS = [
    ("probe on another port", "k8s/deployment.yaml",
     "readinessProbe:\n            grpc:\n              port: 50051",
     "readinessProbe:\n            grpc:\n              port: 8080", "readinessProbe.grpc.port 8080"),
    ("memory limit removed", "k8s/deployment.yaml", "              memory: 512Mi\n", "",
     "resources.limits.memory not set"),
    ("termination grace too short", "k8s/deployment.yaml", "terminationGracePeriodSeconds: 75",
     "terminationGracePeriodSeconds: 40", "terminationGracePeriodSeconds 40"),
    ("service not headless", "k8s/service.yaml", "clusterIP: None", "type: ClusterIP", "headless"),
    ("no max connection age", "k8s/deployment.yaml", "MSPDDP_MAX_CONNECTION_AGE_S",
     "MSPDDP_UNUSED_AGE", "MSPDDP_MAX_CONNECTION_AGE_S"),
    ("runtime as root", "Dockerfile", "USER 10001:10001", "USER root", "non-root"),
    ("entrypoint passes an unknown flag", "entrypoint.sh", '--workers="${MSPDDP_WORKERS:-0}"',
     '--workers="${MSPDDP_WORKERS:-0}" \\\n  --no_such_flag=1', "--no_such_flag"),
    ("yaml syntax broken", "k8s/pdb.yaml", "  minAvailable: 1", "  minAvailable: 1\n bad: [", "yamllint"),
]


def run(root):
    proc = subprocess.run([sys.executable, CHECK, "--root", root], capture_output=True, text=True,
                          check=False)
    return proc.returncode, proc.stdout + proc.stderr


def main():
    failures = []
    code, out = run(ROOT)
    print(out)
    if code != 0:
        failures.append("real deploy/ fails the check")
    for desc, rel, old, new, expected in MUTATIONS:
        with tempfile.TemporaryDirectory() as tmp:
            shutil.copytree(os.path.join(ROOT, "deploy"), os.path.join(tmp, "deploy"))
            os.makedirs(os.path.join(tmp, "server"))
            shutil.copy(os.path.join(ROOT, "server", "main.cc"), os.path.join(tmp, "server"))
            path = os.path.join(tmp, "deploy", rel)
            with open(path, encoding="utf-8") as f:
                text = f.read()
            if old not in text:
                failures.append(f"{desc}: pattern not found in {rel} (update the test)")
                continue
            with open(path, "w", encoding="utf-8") as f:
                f.write(text.replace(old, new, 1))
            code, out = run(tmp)
            if code == 0 or expected not in out:
                failures.append(f"{desc}: exit {code}, expected failure mentioning {expected!r}:\n{out}")
            else:
                print(f"ok: {desc} -> rejected")
    for failure in failures:
        print("FAIL " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
