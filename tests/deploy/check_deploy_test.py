#!/usr/bin/python3
"""Runs scripts/check_deploy.py on the real deploy/ and server/main.cc (must pass) and on broken
copies (each must fail with the rule it breaks), so the check itself is shown able to fail."""
import concurrent.futures
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = sys.argv[1]
CHECK = os.path.join(ROOT, "scripts", "check_deploy.py")

# (description, file under the root (deploy/ or server/main.cc), text to replace, replacement,
#  expected message fragment)
PROBE = "readinessProbe:\n            grpc:\n              port: 8081"
MUTATIONS = [
    ("probe on another port", "deploy/k8s/deployment.yaml", PROBE,
     "readinessProbe:\n            grpc:\n              port: 8080", "readinessProbe.grpc.port 8080"),
    ("probe on the TLS service port", "deploy/k8s/deployment.yaml", PROBE,
     "readinessProbe:\n            grpc:\n              port: 50051",
     "readinessProbe.grpc.port 50051 != health port 8081"),
    ("no health port while TLS is on", "deploy/k8s/deployment.yaml",
     "- name: MSPDDP_HEALTH_LISTEN", "- name: MSPDDP_UNUSED_HEALTH", "MSPDDP_HEALTH_LISTEN is not set"),
    ("secret mounted where the flags do not point", "deploy/k8s/deployment.yaml",
     "mountPath: /etc/mspddp/tls", "mountPath: /etc/mspddp/certs",
     "MSPDDP_TLS_CERT /etc/mspddp/tls/tls.crt is not in a mounted volume"),
    ("secret mounted writable", "deploy/k8s/deployment.yaml",
     "mountPath: /etc/mspddp/tls\n              readOnly: true", "mountPath: /etc/mspddp/tls",
     "is not readOnly"),
    ("client CA not projected from the secret", "deploy/k8s/deployment.yaml",
     "- key: ca.crt\n                path: ca.crt", "- key: ca.crt\n                path: client-ca.crt",
     "projects no ca.crt"),
    ("certificate in an emptyDir, not the secret", "deploy/k8s/deployment.yaml",
     "secret:\n            secretName: mspddp-planner-tls", "emptyDir: {}\n          x-secret:\n"
     "            secretName: mspddp-planner-tls", "is not in a Secret volume"),
    ("key readable by others", "deploy/k8s/deployment.yaml", "defaultMode: 0440",
     "defaultMode: 0444", "lets others read the key"),
    ("metrics off", "deploy/k8s/deployment.yaml", "- name: MSPDDP_METRICS_LISTEN",
     "- name: MSPDDP_UNUSED_METRICS", "MSPDDP_METRICS_LISTEN not set"),
    ("no scrape annotation", "deploy/k8s/deployment.yaml", 'prometheus.io/scrape: "true"',
     'prometheus.io/scrape: "false"', "prometheus.io/scrape"),
    ("ServiceMonitor on a port the Service lacks", "deploy/k8s/servicemonitor.yaml",
     "- port: metrics", "- port: prometheus", "the Service has no port 'prometheus'"),
    ("replicas may share a node", "deploy/k8s/deployment.yaml",
     "topologyKey: kubernetes.io/hostname\n          whenUnsatisfiable: DoNotSchedule",
     "topologyKey: kubernetes.io/hostname\n          whenUnsatisfiable: ScheduleAnyway",
     "different nodes"),
    ("memory budget over the limit", "deploy/k8s/deployment.yaml", 'value: "600000"',
     'value: "2000000"', "memory budget"),
    ("memory limit removed", "deploy/k8s/deployment.yaml", "              memory: 512Mi\n", "",
     "resources.limits.memory not set"),
    ("memory budget not from the limit", "deploy/k8s/deployment.yaml",
     "resource: limits.memory", "resource: requests.memory", "MSPDDP_MEMORY_LIMIT_MB must come"),
    ("termination grace too short", "deploy/k8s/deployment.yaml", "terminationGracePeriodSeconds: 75",
     "terminationGracePeriodSeconds: 40", "terminationGracePeriodSeconds 40"),
    ("service not headless", "deploy/k8s/service.yaml", "clusterIP: None", "type: ClusterIP",
     "headless"),
    ("no max connection age", "deploy/k8s/deployment.yaml", "MSPDDP_MAX_CONNECTION_AGE_S",
     "MSPDDP_UNUSED_AGE", "MSPDDP_MAX_CONNECTION_AGE_S"),
    ("runtime as root", "deploy/Dockerfile", "USER 10001:10001", "USER root", "non-root"),
    ("image health check on the service port", "deploy/Dockerfile",
     '"--server", "127.0.0.1:8081"]', '"--server", "127.0.0.1:50051"]', "HEALTHCHECK dials port 50051"),
    ("entrypoint passes an unknown flag", "deploy/entrypoint.sh", "  workers=MSPDDP_WORKERS \\\n",
     "  workers=MSPDDP_WORKERS \\\n  no_such_flag=MSPDDP_NO_SUCH_FLAG \\\n", "--no_such_flag"),
    ("a server flag without an environment variable", "server/main.cc",
     "ABSL_FLAG(int, workers,", 'ABSL_FLAG(int, new_limit, 1, "x");\nABSL_FLAG(int, workers,',
     "no environment variable for --new_limit"),
    ("a limit's variable dropped from the entrypoint", "deploy/entrypoint.sh",
     "  max_total_steps=MSPDDP_MAX_TOTAL_STEPS \\\n", "",
     "no environment variable for --max_total_steps"),
    ("entrypoint ignores a variable the Deployment sets", "deploy/entrypoint.sh",
     "  max_queue=MSPDDP_MAX_QUEUE \\\n", "", "entrypoint.sh ignores MSPDDP_MAX_QUEUE"),
    ("shell script lint", "deploy/entrypoint.sh", 'if [ -n "$value" ]; then', "if [ -n $value ]; then",
     "shellcheck"),
    ("compose TLS variant without the cert mount", "deploy/compose.yaml",
     "- ./tls:/etc/mspddp/tls:ro", "- ./tls:/etc/other:ro", "MSPDDP_TLS_CERT"),
    ("compose health check on the service port", "deploy/compose.yaml",
     '"--server", "127.0.0.1:8081"]', '"--server", "127.0.0.1:50051"]', "healthcheck dials port 50051"),
    ("yaml syntax broken", "deploy/k8s/pdb.yaml", "  minAvailable: 1", "  minAvailable: 1\n bad: [",
     "yamllint"),
]


LINT_RULES = ("yamllint", "shellcheck")


def run(root, lint=True):
    proc = subprocess.run([sys.executable, CHECK, "--root", root] + ([] if lint else ["--no-lint"]),
                          capture_output=True, text=True, check=False)
    return proc.returncode, proc.stdout + proc.stderr


def check_mutation(mutation):
    """None when the broken copy is rejected with the expected message, else the failure."""
    desc, rel, old, new, expected = mutation
    with tempfile.TemporaryDirectory() as tmp:
        shutil.copytree(os.path.join(ROOT, "deploy"), os.path.join(tmp, "deploy"))
        os.makedirs(os.path.join(tmp, "server"))
        shutil.copy(os.path.join(ROOT, "server", "main.cc"), os.path.join(tmp, "server"))
        path = os.path.join(tmp, rel)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        if old not in text:
            return f"{desc}: pattern not found in {rel} (update the test)"
        with open(path, "w", encoding="utf-8") as f:
            f.write(text.replace(old, new, 1))
        # The linters run only for the mutations they must catch (the real tree runs them all).
        code, out = run(tmp, lint=expected in LINT_RULES)
        if code == 0 or expected not in out:
            return f"{desc}: exit {code}, expected failure mentioning {expected!r}:\n{out}"
    return None


def main():
    failures = []
    code, out = run(ROOT)
    print(out)
    if code != 0:
        failures.append("real deploy/ fails the check")
    # Two at a time: each is a few processes (kubectl kustomize, python).
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        for mutation, failure in zip(MUTATIONS, pool.map(check_mutation, MUTATIONS)):
            if failure is None:
                print(f"ok: {mutation[0]} -> rejected")
            else:
                failures.append(failure)
    for failure in failures:
        print("FAIL " + failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
