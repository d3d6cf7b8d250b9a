#!/usr/bin/python3
"""Offline checks of deploy/: yamllint, `kubectl kustomize` (where kubectl exists) and the deployment rules.

No container engine or cluster runs on the development machines, so this checks what can be checked:
  - the manifests lint clean and kustomize renders them;
  - the gRPC probes dial the server's own port, resources have requests and limits,
    terminationGracePeriodSeconds > preStop + drain grace + longest solve, max_connection_age is set,
    the Service is headless on the server port, HPA/PDB target the Deployment's pods;
  - the Dockerfile and compose file agree with that (port, non-root, health check, stop grace).

Usage: check_deploy.py [--root REPO_ROOT]   (exit 0 when all rules hold, 1 with one line per violation)
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

import yaml

MAX_SOLVE_ANNOTATION = "planner.mspddp.io/max-solve-seconds"


class Checker:
    def __init__(self):
        self.errors = []

    def require(self, ok, message):
        if not ok:
            self.errors.append(message)
        return ok


def run_yamllint(deploy_dir, chk):
    if not chk.require(shutil.which("yamllint") is not None,
                       "yamllint not found (apt package yamllint, see scripts/setup.sh)"):
        return
    config = os.path.join(deploy_dir, ".yamllint.yaml")
    proc = subprocess.run(["yamllint", "-s", "-f", "parsable", "-c", config, deploy_dir],
                          capture_output=True, text=True, check=False)
    for line in proc.stdout.splitlines():
        chk.errors.append("yamllint: " + line)
    chk.require(proc.returncode == 0 or proc.stdout, "yamllint failed: " + proc.stderr.strip())


def load_manifests(k8s_dir, chk):
    """Renders the kustomization with kubectl where present, else reads the listed resources."""
    if shutil.which("kubectl"):
        proc = subprocess.run(["kubectl", "kustomize", k8s_dir], capture_output=True, text=True,
                              check=False)
        if not chk.require(proc.returncode == 0,
                           "kubectl kustomize failed: " + proc.stderr.strip()):
            return []
        print("check_deploy: rendered with kubectl kustomize")
        return [d for d in yaml.safe_load_all(proc.stdout) if d]
    print("check_deploy: kubectl not found; reading the kustomization's resources directly")
    with open(os.path.join(k8s_dir, "kustomization.yaml"), encoding="utf-8") as f:
        kustomization = yaml.safe_load(f)
    docs = []
    for name in kustomization.get("resources", []):
        with open(os.path.join(k8s_dir, name), encoding="utf-8") as f:
            docs.extend(d for d in yaml.safe_load_all(f) if d)
    return docs


def by_kind(docs, kind):
    return [d for d in docs if d.get("kind") == kind]


def parse_quantity(value):
    """Kubernetes quantity -> float (cpu in cores, memory in bytes)."""
    text = str(value)
    suffixes = {"m": 1e-3, "Ki": 2**10, "Mi": 2**20, "Gi": 2**30, "Ti": 2**40,
                "k": 1e3, "M": 1e6, "G": 1e9, "T": 1e12}
    match = re.fullmatch(r"([0-9.]+)([A-Za-z]*)", text)
    if not match or (match.group(2) and match.group(2) not in suffixes):
        raise ValueError(f"bad quantity {text!r}")
    return float(match.group(1)) * suffixes.get(match.group(2), 1.0)


def env_map(container):
    return {e["name"]: str(e.get("value", "")) for e in container.get("env", [])}


def port_of(address):
    match = re.search(r":(\d+)$", address)
    return int(match.group(1)) if match else None


def check_resources(name, container, chk):
    res = container.get("resources", {})
    for kind in ("cpu", "memory"):
        req = res.get("requests", {}).get(kind)
        lim = res.get("limits", {}).get(kind)
        chk.require(req is not None, f"{name}: resources.requests.{kind} not set")
        chk.require(lim is not None, f"{name}: resources.limits.{kind} not set")
        if req is not None and lim is not None:
            try:
                chk.require(parse_quantity(req) <= parse_quantity(lim),
                            f"{name}: requests.{kind} {req} > limits.{kind} {lim}")
            except ValueError as err:
                chk.errors.append(f"{name}: {err}")


def check_probes(name, container, server_port, chk):
    for probe_name in ("readinessProbe", "livenessProbe", "startupProbe"):
        probe = container.get(probe_name)
        if probe is None:
            chk.require(probe_name == "startupProbe", f"{name}: {probe_name} missing")
            continue
        grpc = probe.get("grpc")
        if not chk.require(grpc is not None, f"{name}: {probe_name} is not a native grpc probe"):
            continue
        chk.require(grpc.get("port") == server_port,
                    f"{name}: {probe_name}.grpc.port {grpc.get('port')} != server port {server_port}")


def prestop_sleep_s(container):
    command = container.get("lifecycle", {}).get("preStop", {}).get("exec", {}).get("command", [])
    if len(command) == 2 and command[0] == "sleep":
        return float(command[1])
    return 0.0


def check_deployment(dep, chk):
    """Returns (server_port, pod_labels, drain_grace_s) for the cross-object checks."""
    name = "Deployment/" + dep["metadata"]["name"]
    pod = dep["spec"]["template"]
    spec = pod["spec"]
    containers = spec.get("containers", [])
    if not chk.require(len(containers) == 1, f"{name}: expected one container"):
        return None, {}, 0.0
    container = containers[0]
    env = env_map(container)
    server_port = port_of(env.get("MSPDDP_LISTEN", ""))
    chk.require(server_port is not None, f"{name}: MSPDDP_LISTEN has no port")
    chk.require(env.get("MSPDDP_LISTEN", "").startswith("0.0.0.0:"),
                f"{name}: MSPDDP_LISTEN must bind 0.0.0.0 (probes dial the pod IP)")
    ports = [p.get("containerPort") for p in container.get("ports", [])]
    chk.require(server_port in ports, f"{name}: containerPort {ports} lacks server port {server_port}")
    check_probes(name, container, server_port, chk)
    check_resources(name, container, chk)
    age = env.get("MSPDDP_MAX_CONNECTION_AGE_S")
    chk.require(age is not None and float(age) > 0,
                f"{name}: MSPDDP_MAX_CONNECTION_AGE_S (server max_connection_age) not set")
    drain_s = float(env.get("MSPDDP_GRACE_S", "0"))
    chk.require(drain_s > 0, f"{name}: MSPDDP_GRACE_S (drain grace) not set")
    solve_s = float(dep["metadata"].get("annotations", {}).get(MAX_SOLVE_ANNOTATION, "0"))
    chk.require(solve_s > 0, f"{name}: annotation {MAX_SOLVE_ANNOTATION} not set")
    grace = float(spec.get("terminationGracePeriodSeconds", 30))
    needed = prestop_sleep_s(container) + drain_s + solve_s
    chk.require(grace > needed, f"{name}: terminationGracePeriodSeconds {grace:g} <= preStop + drain + "
                f"longest solve = {needed:g}")
    sec = spec.get("securityContext", {})
    chk.require(sec.get("runAsNonRoot") is True, f"{name}: runAsNonRoot not set")
    return server_port, pod["metadata"].get("labels", {}), drain_s


def selects(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def check_service(svc, server_port, pod_labels, chk):
    name = "Service/" + svc["metadata"]["name"]
    spec = svc["spec"]
    chk.require(spec.get("clusterIP") == "None",
                f"{name}: must be headless (clusterIP: None) for per-call round_robin")
    chk.require(any(p.get("port") == server_port for p in spec.get("ports", [])),
                f"{name}: no port {server_port}")
    chk.require(selects(spec.get("selector", {}), pod_labels), f"{name}: selector misses the pods")


def check_hpa_pdb(docs, dep, pod_labels, chk):
    hpas = by_kind(docs, "HorizontalPodAutoscaler")
    chk.require(len(hpas) == 1, "expected one HorizontalPodAutoscaler")
    min_replicas = dep["spec"].get("replicas", 1)
    for hpa in hpas:
        spec = hpa["spec"]
        name = "HorizontalPodAutoscaler/" + hpa["metadata"]["name"]
        target = spec.get("scaleTargetRef", {})
        chk.require(target.get("kind") == "Deployment" and
                    target.get("name") == dep["metadata"]["name"], f"{name}: wrong scaleTargetRef")
        cpu = [m for m in spec.get("metrics", [])
               if m.get("type") == "Resource" and m.get("resource", {}).get("name") == "cpu"]
        chk.require(bool(cpu), f"{name}: no CPU metric")
        min_replicas = spec.get("minReplicas", 1)
        chk.require(spec.get("maxReplicas", 0) >= min_replicas, f"{name}: maxReplicas < minReplicas")
    pdbs = by_kind(docs, "PodDisruptionBudget")
    chk.require(len(pdbs) == 1, "expected one PodDisruptionBudget")
    for pdb in pdbs:
        name = "PodDisruptionBudget/" + pdb["metadata"]["name"]
        spec = pdb["spec"]
        chk.require(selects(spec.get("selector", {}).get("matchLabels", {}), pod_labels),
                    f"{name}: selector misses the pods")
        min_available = spec.get("minAvailable")
        if isinstance(min_available, int):
            # Otherwise a node drain could never evict a pod.
            chk.require(min_available < min_replicas,
                        f"{name}: minAvailable {min_available} >= minimum replicas {min_replicas}")


def check_dockerfile(deploy_dir, server_port, chk):
    with open(os.path.join(deploy_dir, "Dockerfile"), encoding="utf-8") as f:
        text = f.read()
    stages = re.findall(r"^FROM\s+(\S+)", text, re.MULTILINE)
    chk.require(len(stages) >= 2 and stages[0].startswith("debian:bookworm") and
                stages[-1] == "debian:bookworm-slim",
                f"Dockerfile: expected debian:bookworm build and debian:bookworm-slim runtime, got {stages}")
    exposed = [int(p) for p in re.findall(r"^EXPOSE\s+(\d+)", text, re.MULTILINE)]
    chk.require(server_port in exposed, f"Dockerfile: EXPOSE {exposed} lacks server port {server_port}")
    users = re.findall(r"^USER\s+(\S+)", text, re.MULTILINE)
    chk.require(bool(users) and users[-1].split(":")[0] not in ("root", "0"),
                "Dockerfile: runtime must run as a non-root USER")
    runtime = text[text.rfind("FROM "):]
    chk.require("-dev" not in runtime, "Dockerfile: runtime stage installs -dev packages")


def check_entrypoint(deploy_dir, dep, chk):
    with open(os.path.join(deploy_dir, "entrypoint.sh"), encoding="utf-8") as f:
        text = f.read()
    for var in env_map(dep["spec"]["template"]["spec"]["containers"][0]):
        if var.startswith("MSPDDP_"):
            chk.require("${" + var in text, f"entrypoint.sh ignores {var} set by the Deployment")


def check_server_flags(root, deploy_dir, chk):
    """Every flag entrypoint.sh passes must exist in server/main.cc, or the container cannot start."""
    main_cc = os.path.join(root, "server", "main.cc")
    if not chk.require(os.path.exists(main_cc), "server/main.cc not found"):
        return
    with open(main_cc, encoding="utf-8") as f:
        defined = set(re.findall(r"ABSL_FLAG\(\s*[^,]+,\s*(\w+)", f.read()))
    with open(os.path.join(deploy_dir, "entrypoint.sh"), encoding="utf-8") as f:
        passed = re.findall(r"^\s*--(\w+)=", f.read(), re.MULTILINE)
    for flag in passed:
        chk.require(flag in defined, f"entrypoint.sh passes --{flag}, which server/main.cc does not define")


def check_compose(deploy_dir, server_port, chk):
    with open(os.path.join(deploy_dir, "compose.yaml"), encoding="utf-8") as f:
        compose = yaml.safe_load(f)
    services = compose.get("services", {})
    if not chk.require(len(services) >= 1, "compose.yaml: no services"):
        return
    svc = next(iter(services.values()))
    chk.require("test" in svc.get("healthcheck", {}), "compose.yaml: no healthcheck")
    chk.require(any(str(p).endswith(f":{server_port}") for p in svc.get("ports", [])),
                f"compose.yaml: port {server_port} not published")
    drain_s = float(svc.get("environment", {}).get("MSPDDP_GRACE_S", "0"))
    stop = re.fullmatch(r"(\d+)s", str(svc.get("stop_grace_period", "10s")))
    chk.require(stop is not None and float(stop.group(1)) > drain_s,
                f"compose.yaml: stop_grace_period must exceed MSPDDP_GRACE_S {drain_s:g}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--root", default=default_root, help="repository root holding deploy/")
    args = parser.parse_args()
    deploy_dir = os.path.join(args.root, "deploy")
    chk = Checker()
    run_yamllint(deploy_dir, chk)
    docs = load_manifests(os.path.join(deploy_dir, "k8s"), chk)
    deployments = by_kind(docs, "Deployment")
    if chk.require(len(deployments) == 1, "expected one Deployment"):
        dep = deployments[0]
        server_port, pod_labels, _ = check_deployment(dep, chk)
        services = by_kind(docs, "Service")
        chk.require(len(services) == 1, "expected one Service")
        for svc in services:
            check_service(svc, server_port, pod_labels, chk)
        check_hpa_pdb(docs, dep, pod_labels, chk)
        check_dockerfile(deploy_dir, server_port, chk)
        check_entrypoint(deploy_dir, dep, chk)
        check_server_flags(args.root, deploy_dir, chk)
        check_compose(deploy_dir, server_port, chk)
    for error in chk.errors:
        print("check_deploy: FAIL " + error)
    if chk.errors:
        return 1
    print(f"check_deploy: OK ({len(docs)} manifests)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
