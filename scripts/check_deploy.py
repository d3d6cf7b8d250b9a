#!/usr/bin/python3
"""Offline checks of deploy/: yamllint, `kubectl kustomize` (where kubectl exists) and the deployment rules.

No container engine or cluster runs on the development machines, so this checks what can be checked:
  - the manifests lint clean and kustomize renders them, the shell scripts pass shellcheck;
  - the gRPC probes dial the plaintext health port (--health_listen; required with TLS on, since
    a probe cannot do TLS), resources have requests and limits, terminationGracePeriodSeconds >
    preStop + drain grace + longest solve, max_connection_age is set, the Service is headless on
    the server port, HPA/PDB target the Deployment's pods, replicas are spread over nodes;
  - TLS: the certificate flags' files lie in a read-only mounted Secret, under its keys;
  - metrics: --metrics_listen is on, its port declared and annotated for Prometheus, and the
    ServiceMonitor example (servicemonitor.yaml) selects the Service's metrics port;
  - memory: workers x max_total_steps fits the container's memory limit;
  - entrypoint.sh maps an MSPDDP_* variable to every ABSL_FLAG of server/main.cc (read now, so a
    new flag without a variable fails) and passes no flag main.cc lacks;
  - the Dockerfile and compose file agree with that (ports, non-root, health checks on the health
    port, stop grace, a TLS variant).

Usage: check_deploy.py [--root REPO_ROOT] [--no-lint]   (exit 0 when all rules hold, 1 with one line
per violation; --no-lint skips yamllint and shellcheck, for tests of the other rules)
"""
import argparse
import os
import re
import shutil
import subprocess
import sys

import yaml

MAX_SOLVE_ANNOTATION = "planner.mspddp.io/max-solve-seconds"
# Server memory a solve step takes, result in flight included (docs/security.md: 0.32 KiB), and
# the process's own (measured peak RSS 19 MB before any solve), for the memory budget rule.
BYTES_PER_STEP = 0.32 * 1024
BASE_BYTES = 32 * 2**20
TLS_FILE_VARS = ("MSPDDP_TLS_CERT", "MSPDDP_TLS_KEY", "MSPDDP_TLS_CLIENT_CA")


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


def run_shellcheck(deploy_dir, chk):
    if not chk.require(shutil.which("shellcheck") is not None,
                       "shellcheck not found (apt package shellcheck, see scripts/setup.sh)"):
        return
    scripts = sorted(os.path.join(deploy_dir, f) for f in os.listdir(deploy_dir) if f.endswith(".sh"))
    proc = subprocess.run(["shellcheck", "-s", "sh", "-f", "gcc"] + scripts, capture_output=True,
                          text=True, check=False)
    for line in proc.stdout.splitlines():
        chk.errors.append("shellcheck: " + line)
    chk.require(proc.returncode == 0 or proc.stdout, "shellcheck failed: " + proc.stderr.strip())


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
    # What kustomize would add that the checks read: the namespace and the labels' metadata.
    labels = {}
    for entry in kustomization.get("labels", []):
        labels.update(entry.get("pairs", {}))
    for doc in docs:
        meta = doc.setdefault("metadata", {})
        if kustomization.get("namespace") and doc.get("kind") != "Namespace":
            meta["namespace"] = kustomization["namespace"]
        meta.setdefault("labels", {}).update(labels)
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
    """name -> value; a value from valueFrom (the pod's name, ...) reads "<valueFrom>"."""
    return {e["name"]: str(e["value"]) if "value" in e else "<valueFrom>"
            for e in container.get("env", [])}


def port_of(address):
    match = re.search(r":(\d+)$", address or "")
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


def check_probes(name, container, probe_port, chk):
    for probe_name in ("readinessProbe", "livenessProbe", "startupProbe"):
        probe = container.get(probe_name)
        if probe is None:
            chk.require(probe_name == "startupProbe", f"{name}: {probe_name} missing")
            continue
        grpc = probe.get("grpc")
        if not chk.require(grpc is not None, f"{name}: {probe_name} is not a native grpc probe"):
            continue
        chk.require(grpc.get("port") == probe_port,
                    f"{name}: {probe_name}.grpc.port {grpc.get('port')} != health port {probe_port}")


def prestop_sleep_s(container):
    command = container.get("lifecycle", {}).get("preStop", {}).get("exec", {}).get("command", [])
    if len(command) == 2 and command[0] == "sleep":
        return float(command[1])
    return 0.0


def check_listen(name, env, var, ports, chk):
    """The port of an address variable that must bind every interface and be a containerPort."""
    port = port_of(env.get(var))
    if not chk.require(port is not None, f"{name}: {var} has no port"):
        return None
    chk.require(env[var].startswith("0.0.0.0:"),
                f"{name}: {var} must bind 0.0.0.0 (the kubelet and Prometheus dial the pod IP)")
    chk.require(port in ports, f"{name}: containerPort {ports} lacks {var}'s port {port}")
    return port


def check_tls(name, spec, container, env, chk):
    """The certificate flags point into a read-only Secret volume, at keys it projects."""
    on = [v for v in TLS_FILE_VARS if v in env]
    if not on:
        return False
    chk.require("MSPDDP_TLS_CERT" in env and "MSPDDP_TLS_KEY" in env,
                f"{name}: TLS needs both MSPDDP_TLS_CERT and MSPDDP_TLS_KEY (has {on})")
    volumes = {v["name"]: v for v in spec.get("volumes", [])}
    for var in on:
        path = env[var]
        mounts = [m for m in container.get("volumeMounts", [])
                  if path.startswith(m["mountPath"].rstrip("/") + "/")]
        if not chk.require(bool(mounts), f"{name}: {var} {path} is not in a mounted volume"):
            continue
        mount = mounts[0]
        chk.require(mount.get("readOnly") is True,
                    f"{name}: the volume mounted at {mount['mountPath']} ({var}) is not readOnly")
        secret = volumes.get(mount["name"], {}).get("secret")
        if not chk.require(secret is not None and secret.get("secretName"),
                           f"{name}: {var} {path} is not in a Secret volume"):
            continue
        rel = path[len(mount["mountPath"].rstrip("/")) + 1:]
        items = secret.get("items")
        if items is not None:
            chk.require(rel in [i.get("path") for i in items],
                        f"{name}: {var} {path}: Secret {secret['secretName']} projects no {rel} "
                        f"(items: {[i.get('path') for i in items]})")
        mode = secret.get("defaultMode", 0o644)
        chk.require(mode & 0o007 == 0,
                    f"{name}: Secret {secret['secretName']} defaultMode {mode:o} lets others read the key")
    return True


def check_spread(name, spec, pod_labels, replicas, chk):
    """Replicas on different nodes: a hard hostname spread, or required pod anti-affinity."""
    if replicas < 2:
        return
    spread = [c for c in spec.get("topologySpreadConstraints", [])
              if c.get("topologyKey") == "kubernetes.io/hostname" and c.get("maxSkew") == 1 and
              c.get("whenUnsatisfiable") == "DoNotSchedule" and
              selects(c.get("labelSelector", {}).get("matchLabels", {}), pod_labels)]
    anti = [t for t in spec.get("affinity", {}).get("podAntiAffinity", {})
            .get("requiredDuringSchedulingIgnoredDuringExecution", [])
            if t.get("topologyKey") == "kubernetes.io/hostname" and
            selects(t.get("labelSelector", {}).get("matchLabels", {}), pod_labels)]
    chk.require(bool(spread or anti),
                f"{name}: {replicas} replicas but nothing puts them on different nodes (a "
                "topologySpreadConstraint on kubernetes.io/hostname, maxSkew 1, DoNotSchedule, or "
                "required podAntiAffinity, selecting the pods)")


def check_memory_budget(name, container, env, chk):
    """workers x max_total_steps steps at once must fit the memory limit."""
    limit = container.get("resources", {}).get("limits", {}).get("memory")
    workers = env.get("MSPDDP_WORKERS", "0")
    cpu = container.get("resources", {}).get("limits", {}).get("cpu")
    if not chk.require(workers.isdigit() and int(workers) > 0,
                       f"{name}: MSPDDP_WORKERS must be set > 0 (0 counts the node's cores)"):
        return
    if cpu is not None:
        chk.require(int(workers) <= parse_quantity(cpu),
                    f"{name}: MSPDDP_WORKERS {workers} > limits.cpu {cpu}")
    steps = env.get("MSPDDP_MAX_TOTAL_STEPS")
    if not chk.require(steps is not None and steps.isdigit(),
                       f"{name}: MSPDDP_MAX_TOTAL_STEPS not set (the memory budget: the server's "
                       "default is sized for about 650 MB a worker)"):
        return
    # The server-wide budget comes from the container's limit (the entrypoint halves it).
    limit_refs = [e for e in container.get("env", []) if e.get("name") == "MSPDDP_MEMORY_LIMIT_MB"]
    field = (limit_refs[0].get("valueFrom", {}).get("resourceFieldRef", {}) if limit_refs else {})
    chk.require(field.get("resource") == "limits.memory" and field.get("divisor") == "1Mi",
                f"{name}: MSPDDP_MEMORY_LIMIT_MB must come from the container's limits.memory "
                "(valueFrom.resourceFieldRef, divisor 1Mi): the server's --memory_budget_mb")
    if limit is None:
        return
    need = int(workers) * int(steps) * BYTES_PER_STEP + BASE_BYTES
    chk.require(need <= parse_quantity(limit),
                f"{name}: memory budget: {workers} workers x {steps} steps x "
                f"{BYTES_PER_STEP:g} B + {BASE_BYTES // 2**20} MiB = {need / 2**20:.0f} MiB > "
                f"limits.memory {limit}")


def check_deployment(dep, chk):
    """Returns a dict of what the cross-object checks need (ports, labels, env)."""
    name = "Deployment/" + dep["metadata"]["name"]
    pod = dep["spec"]["template"]
    spec = pod["spec"]
    containers = spec.get("containers", [])
    if not chk.require(len(containers) == 1, f"{name}: expected one container"):
        return None
    container = containers[0]
    env = env_map(container)
    ports = [p.get("containerPort") for p in container.get("ports", [])]
    server_port = check_listen(name, env, "MSPDDP_LISTEN", ports, chk)
    tls = check_tls(name, spec, container, env, chk)
    health_port = None
    if env.get("MSPDDP_HEALTH_LISTEN"):
        health_port = check_listen(name, env, "MSPDDP_HEALTH_LISTEN", ports, chk)
        chk.require(health_port != server_port,
                    f"{name}: MSPDDP_HEALTH_LISTEN must be a port of its own")
    elif tls:
        chk.errors.append(f"{name}: TLS is on but MSPDDP_HEALTH_LISTEN is not set: the kubelet's "
                          "gRPC probes cannot do TLS and need the plaintext health port")
    check_probes(name, container, health_port if health_port is not None else server_port, chk)
    metrics_port = None
    if chk.require(bool(env.get("MSPDDP_METRICS_LISTEN")),
                   f"{name}: MSPDDP_METRICS_LISTEN not set (metrics are on in the deployment)"):
        metrics_port = check_listen(name, env, "MSPDDP_METRICS_LISTEN", ports, chk)
        notes = pod["metadata"].get("annotations", {})
        chk.require(notes.get("prometheus.io/scrape") == "true",
                    f"{name}: pod annotation prometheus.io/scrape is not \"true\"")
        chk.require(notes.get("prometheus.io/port") == str(metrics_port),
                    f"{name}: pod annotation prometheus.io/port {notes.get('prometheus.io/port')} "
                    f"!= metrics port {metrics_port}")
    check_resources(name, container, chk)
    check_memory_budget(name, container, env, chk)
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
    pod_labels = pod["metadata"].get("labels", {})
    check_spread(name, spec, pod_labels, dep["spec"].get("replicas", 1), chk)
    return {"server_port": server_port, "health_port": health_port, "metrics_port": metrics_port,
            "pod_labels": pod_labels, "env": env, "container": container}


def selects(selector, labels):
    return bool(selector) and all(labels.get(k) == v for k, v in selector.items())


def check_service(svc, server_port, pod_labels, chk):
    name = "Service/" + svc["metadata"]["name"]
    spec = svc["spec"]
    chk.require(server_port is not None, f"{name}: no server port to check against")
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


def check_servicemonitor(k8s_dir, svc, ctx, namespace, chk):
    """The example ServiceMonitor (not in the kustomization) scrapes the Service's metrics port."""
    path = os.path.join(k8s_dir, "servicemonitor.yaml")
    if not chk.require(os.path.exists(path), "k8s/servicemonitor.yaml missing"):
        return
    with open(path, encoding="utf-8") as f:
        monitor = yaml.safe_load(f)
    name = "ServiceMonitor/" + monitor.get("metadata", {}).get("name", "?")
    spec = monitor.get("spec", {})
    chk.require(selects(spec.get("selector", {}).get("matchLabels", {}),
                        svc["metadata"].get("labels", {})),
                f"{name}: selector misses the Service's labels {svc['metadata'].get('labels', {})}")
    names = spec.get("namespaceSelector", {}).get("matchNames")
    chk.require(names is None or namespace in names, f"{name}: namespaceSelector misses {namespace}")
    container_ports = {p.get("name"): p.get("containerPort") for p in ctx["container"].get("ports", [])}
    for endpoint in spec.get("endpoints", []):
        ports = [p for p in svc["spec"].get("ports", []) if p.get("name") == endpoint.get("port")]
        if not chk.require(bool(ports), f"{name}: the Service has no port {endpoint.get('port')!r}"):
            continue
        target = ports[0].get("targetPort")
        target = container_ports.get(target, target)
        chk.require(target == ctx["metrics_port"],
                    f"{name}: port {endpoint.get('port')} reaches {target}, not the metrics port "
                    f"{ctx['metrics_port']}")
        chk.require(endpoint.get("path", "/metrics") == "/metrics", f"{name}: path is not /metrics")
    chk.require(bool(spec.get("endpoints")), f"{name}: no endpoints")


def healthcheck_port(test):
    """The --server port of an `mspddp-client health --server HOST:PORT` health check."""
    words = test if isinstance(test, list) else str(test).split()
    for i, word in enumerate(words):
        if word == "--server" and i + 1 < len(words):
            return port_of(words[i + 1])
        if word.startswith("--server="):
            return port_of(word.split("=", 1)[1])
    return None


def check_dockerfile(deploy_dir, server_port, chk):
    with open(os.path.join(deploy_dir, "Dockerfile"), encoding="utf-8") as f:
        text = f.read()
    stages = re.findall(r"^FROM\s+(\S+)", text, re.MULTILINE)
    chk.require(len(stages) >= 2 and stages[0].startswith("debian:bookworm") and
                stages[-1] == "debian:bookworm-slim",
                f"Dockerfile: expected debian:bookworm build and debian:bookworm-slim runtime, got {stages}")
    exposed = [int(p) for line in re.findall(r"^EXPOSE\s+(.+)$", text, re.MULTILINE)
               for p in re.findall(r"(\d+)", line)]
    chk.require(server_port in exposed, f"Dockerfile: EXPOSE {exposed} lacks server port {server_port}")
    env = dict(re.findall(r"\b(MSPDDP_\w+)=(\S+)", text))
    health = port_of(env.get("MSPDDP_HEALTH_LISTEN")) or port_of(env.get("MSPDDP_LISTEN"))
    chk.require(health in exposed, f"Dockerfile: EXPOSE {exposed} lacks the health port {health}")
    checks = re.findall(r"^HEALTHCHECK\b.*?\bCMD\s+(\[.*?\])", text, re.MULTILINE | re.DOTALL)
    if chk.require(len(checks) == 1, "Dockerfile: expected one HEALTHCHECK ... CMD [...]"):
        port = healthcheck_port(yaml.safe_load(checks[0]))
        chk.require(port == health, f"Dockerfile: HEALTHCHECK dials port {port}, not the plaintext "
                    f"health port {health} (MSPDDP_HEALTH_LISTEN)")
    users = re.findall(r"^USER\s+(\S+)", text, re.MULTILINE)
    chk.require(bool(users) and users[-1].split(":")[0] not in ("root", "0"),
                "Dockerfile: runtime must run as a non-root USER")
    runtime = text[text.rfind("FROM "):]
    chk.require("-dev" not in runtime, "Dockerfile: runtime stage installs -dev packages")


def entrypoint_flags(deploy_dir):
    """flag -> MSPDDP_* variable, from entrypoint.sh's `flag=MSPDDP_VARIABLE` lines."""
    with open(os.path.join(deploy_dir, "entrypoint.sh"), encoding="utf-8") as f:
        return dict(re.findall(r"^\s*(\w+)=(MSPDDP_\w+)\s*\\?\s*$", f.read(), re.MULTILINE))


def check_entrypoint(deploy_dir, variables_set, chk):
    """Every MSPDDP_* variable the manifests set is read by entrypoint.sh."""
    read = set(entrypoint_flags(deploy_dir).values())
    with open(os.path.join(deploy_dir, "entrypoint.sh"), encoding="utf-8") as f:
        # Variables the script reads itself (${VAR-...}), not through a flag line.
        read |= set(re.findall(r"\$\{(MSPDDP_\w+)[-:=}]", f.read()))
    for where, var in variables_set:
        if var.startswith("MSPDDP_"):
            chk.require(var in read, f"entrypoint.sh ignores {var} set by {where}")


def check_server_flags(root, deploy_dir, chk):
    """entrypoint.sh maps a variable to every flag of server/main.cc (read now: a flag added
    without one fails) and passes no flag main.cc lacks (the container could not start)."""
    main_cc = os.path.join(root, "server", "main.cc")
    if not chk.require(os.path.exists(main_cc), "server/main.cc not found"):
        return
    with open(main_cc, encoding="utf-8") as f:
        defined = re.findall(r"^\s*ABSL_FLAG\(\s*[^,]+,\s*(\w+)", f.read(), re.MULTILINE)
    chk.require(bool(defined), "server/main.cc: no ABSL_FLAG found (the check reads them)")
    passed = entrypoint_flags(deploy_dir)
    chk.require(bool(passed), "entrypoint.sh: no flag=MSPDDP_VARIABLE lines found")
    for flag in defined:
        chk.require(flag in passed, f"entrypoint.sh has no environment variable for --{flag} "
                    f"(server/main.cc): add a line {flag}=MSPDDP_{flag.upper()}")
    for flag, var in passed.items():
        chk.require(flag in defined, f"entrypoint.sh passes --{flag}, which server/main.cc does not define")
        chk.require(var in (f"MSPDDP_{flag.upper()}", f"MSPDDP_{flag.upper()}_S"),
                    f"entrypoint.sh: --{flag} from {var}: name it MSPDDP_{flag.upper()} "
                    "(_S for seconds)")


def check_compose(deploy_dir, server_port, chk):
    """Returns the (where, variable) pairs the services set."""
    with open(os.path.join(deploy_dir, "compose.yaml"), encoding="utf-8") as f:
        compose = yaml.safe_load(f)
    services = compose.get("services", {})
    if not chk.require(len(services) >= 1, "compose.yaml: no services"):
        return []
    variables = []
    tls_services = 0
    for svc_name, svc in services.items():
        name = f"compose.yaml {svc_name}"
        env = {k: str(v) for k, v in svc.get("environment", {}).items()}
        variables.extend((name, k) for k in env)
        test = svc.get("healthcheck", {}).get("test")
        if chk.require(test is not None, f"{name}: no healthcheck"):
            health = port_of(env.get("MSPDDP_HEALTH_LISTEN")) or port_of(env.get("MSPDDP_LISTEN"))
            chk.require(healthcheck_port(test) == health,
                        f"{name}: healthcheck dials port {healthcheck_port(test)}, not the plaintext "
                        f"health port {health}")
        chk.require(any(str(p).endswith(f":{server_port}") for p in svc.get("ports", [])),
                    f"{name}: port {server_port} not published")
        drain_s = float(env.get("MSPDDP_GRACE_S", "0"))
        stop = re.fullmatch(r"(\d+)s", str(svc.get("stop_grace_period", "10s")))
        chk.require(stop is not None and float(stop.group(1)) > drain_s,
                    f"{name}: stop_grace_period must exceed MSPDDP_GRACE_S {drain_s:g}")
        tls_vars = [v for v in TLS_FILE_VARS if v in env]
        if not tls_vars:
            continue
        tls_services += 1
        chk.require("MSPDDP_TLS_CERT" in env and "MSPDDP_TLS_KEY" in env,
                    f"{name}: TLS needs both MSPDDP_TLS_CERT and MSPDDP_TLS_KEY")
        chk.require(bool(env.get("MSPDDP_HEALTH_LISTEN")),
                    f"{name}: TLS is on but MSPDDP_HEALTH_LISTEN is not set (the health check)")
        mounts = [str(v).split(":") for v in svc.get("volumes", [])]
        for var in tls_vars:
            inside = [m for m in mounts if len(m) >= 2 and env[var].startswith(m[1].rstrip("/") + "/")]
            if chk.require(bool(inside), f"{name}: {var} {env[var]} is not in a mounted volume"):
                chk.require(len(inside[0]) == 3 and "ro" in inside[0][2].split(","),
                            f"{name}: the volume with {var} is not mounted read-only (:ro)")
    chk.require(tls_services >= 1, "compose.yaml: no TLS variant (a service with MSPDDP_TLS_CERT)")
    return variables


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default_root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--root", default=default_root, help="repository root holding deploy/")
    parser.add_argument("--no-lint", action="store_true", help="skip yamllint and shellcheck")
    args = parser.parse_args()
    deploy_dir = os.path.join(args.root, "deploy")
    k8s_dir = os.path.join(deploy_dir, "k8s")
    chk = Checker()
    if not args.no_lint:
        run_yamllint(deploy_dir, chk)
        run_shellcheck(deploy_dir, chk)
    docs = load_manifests(k8s_dir, chk)
    deployments = by_kind(docs, "Deployment")
    if chk.require(len(deployments) == 1, "expected one Deployment"):
        dep = deployments[0]
        ctx = check_deployment(dep, chk)
        if ctx is not None:
            services = by_kind(docs, "Service")
            chk.require(len(services) == 1, "expected one Service")
            for svc in services:
                check_service(svc, ctx["server_port"], ctx["pod_labels"], chk)
                check_servicemonitor(k8s_dir, svc, ctx, dep["metadata"].get("namespace", ""), chk)
            check_hpa_pdb(docs, dep, ctx["pod_labels"], chk)
            check_dockerfile(deploy_dir, ctx["server_port"], chk)
            variables = [("the Deployment", v) for v in ctx["env"]]
            variables += check_compose(deploy_dir, ctx["server_port"], chk)
            check_entrypoint(deploy_dir, variables, chk)
            check_server_flags(args.root, deploy_dir, chk)
    for error in chk.errors:
        print("check_deploy: FAIL " + error)
    if chk.errors:
        return 1
    print(f"check_deploy: OK ({len(docs)} manifests)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
