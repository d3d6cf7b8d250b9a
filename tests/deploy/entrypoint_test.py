#!/usr/bin/python3
"""deploy/entrypoint.sh runs the real mspddp-server as the Deployment configures it, on loopback.

The Deployment's container environment is read from deploy/k8s/deployment.yaml; its addresses are
moved to free 127.0.0.1 ports, and the TLS Secret is laid out as deploy/README.md creates it
(deploy/make_certs.sh's files under the Secret's keys, at the mount path the flags point to, here
under a temporary folder). The entrypoint is run with the built server in place of
/usr/local/bin/mspddp-server. Then, with the built mspddp-client:

  limits   (--case limits) the limit and worker variables reach the server (GetServerInfo), and
           arguments given to the container win over the environment; the three new flags' ports
           are left off, so this case needs only the flags server/main.cc had before them.
  full     (--case full) all of the Deployment's environment: mutual TLS on the service port
           (a client with the CA's certificate and the cluster DNS name gets through; a plaintext
           client does not), grpc.health.v1 SERVING on the plaintext health port (the probes'),
           GET /metrics answers on the metrics port, JSON log lines; SIGTERM -> exit 0.

The "full" case makes its certificates with deploy/README.md's openssl commands as written.

Usage: entrypoint_test.py --root REPO --server BIN --client BIN --case limits|full
"""
import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request

import yaml


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def deployment_env(root):
    with open(os.path.join(root, "deploy", "k8s", "deployment.yaml"), encoding="utf-8") as f:
        dep = yaml.safe_load(f)
    spec = dep["spec"]["template"]["spec"]
    container = spec["containers"][0]
    env = {e["name"]: e.get("value") for e in container["env"]}
    return env, container, spec


def memory_limit_mib(container):
    """The container's limits.memory in MiB (the Deployment writes it as <n>Mi or <n>Gi)."""
    limit = container["resources"]["limits"]["memory"]
    units = {"Mi": 1, "Gi": 1024}
    return int(limit[:-2]) * units[limit[-2:]]


class Failures:
    def __init__(self):
        self.items = []

    def check(self, ok, message):
        print(("ok: " if ok else "FAIL: ") + message)
        if not ok:
            self.items.append(message)
        return ok


def run_client(client, *args):
    proc = subprocess.run([client, *args], capture_output=True, text=True, timeout=30, check=False)
    return proc.returncode, proc.stdout, proc.stderr


def wait_health(client, target, tls_args, proc, tries=100):
    """Polls `mspddp-client health` until SERVING; bounded (tries x at most ~0.1 s + the call),
    and over as soon as the server has exited."""
    out = ""
    for _ in range(tries):
        if proc.poll() is not None:
            return False, out + f" (the server exited {proc.returncode})"
        code, out, err = run_client(client, "health", "--server", target, *tls_args)
        if code == 0:
            return True, out
        out = out + err
        time.sleep(0.1)
    return False, out


def readme_openssl_commands(root):
    """The openssl walk-through of deploy/README.md (the sh block after "It runs these openssl
    commands"), which makes certs/ in the current folder."""
    with open(os.path.join(root, "deploy", "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = text[text.index("It runs these openssl commands"):]
    block = section[section.index("```sh\n") + len("```sh\n"):]
    return block[:block.index("```")]


def layout_secret(root, spec, container, tmp):
    """The certificates made by deploy/README.md's openssl commands, as written (make_certs.sh
    runs the same; client/python's tests use that), under the Secret's keys as the README's
    kubectl create secret names them, at the Deployment's mount path under tmp. Returns
    (mount path -> folder, the certs folder)."""
    certs = os.path.join(tmp, "certs")
    proc = subprocess.run(["/bin/sh", "-e", "-c", readme_openssl_commands(root)], cwd=tmp,
                          capture_output=True, text=True, timeout=60, check=False)
    if proc.returncode != 0:
        raise RuntimeError("deploy/README.md's openssl commands failed:\n" + proc.stderr)
    # Secret key -> file, from the README's `kubectl create secret ... --from-file=KEY=certs/FILE`.
    with open(os.path.join(root, "deploy", "README.md"), encoding="utf-8") as f:
        readme = f.read()
    create = readme[readme.index("create secret generic mspddp-planner-tls"):]
    create = create[:create.index("```")]
    from_file = dict(re.findall(r"--from-file=([\w.]+)=certs/([\w.]+)", create))
    if not from_file:
        raise RuntimeError("deploy/README.md: no kubectl create secret --from-file=KEY=certs/FILE")
    mounts = {}
    volumes = {v["name"]: v for v in spec.get("volumes", [])}
    for mount in container.get("volumeMounts", []):
        secret = volumes[mount["name"]].get("secret")
        if secret is None:
            continue
        folder = os.path.join(tmp, mount["mountPath"].lstrip("/"))
        os.makedirs(folder, exist_ok=True)
        for item in secret.get("items", [{"key": k, "path": k} for k in from_file]):
            if item["key"] not in from_file:
                raise RuntimeError(f"the Deployment mounts Secret key {item['key']}, which "
                                   "deploy/README.md's kubectl create secret does not make")
            shutil.copy(os.path.join(certs, from_file[item["key"]]),
                        os.path.join(folder, item["path"]))
        mounts[mount["mountPath"]] = folder
    return mounts, certs


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    parser.add_argument("--server", required=True)
    parser.add_argument("--client", required=True)
    parser.add_argument("--case", choices=("limits", "full"), required=True)
    args = parser.parse_args()
    f = Failures()
    env_k8s, container, spec = deployment_env(args.root)

    with tempfile.TemporaryDirectory() as tmp:
        entrypoint = os.path.join(tmp, "entrypoint.sh")
        with open(os.path.join(args.root, "deploy", "entrypoint.sh"), encoding="utf-8") as src:
            text = src.read()
        if not f.check("/usr/local/bin/mspddp-server" in text, "entrypoint.sh execs the server"):
            return 1
        with open(entrypoint, "w", encoding="utf-8") as out:
            out.write(text.replace("/usr/local/bin/mspddp-server", args.server))

        # Only the Deployment's variables, and the sanitizers' options of scripts/test.sh's stages
        # (their suppression files).
        env = {"PATH": "/usr/bin:/bin"}
        env.update({k: v for k, v in os.environ.items() if k.endswith("SAN_OPTIONS")})
        for name, value in env_k8s.items():
            if value is not None:
                env[name] = value
        env["MSPDDP_INSTANCE_ID"] = "pod-under-test"  # valueFrom: metadata.name in the cluster
        ports = {}
        for name in ("MSPDDP_LISTEN", "MSPDDP_HEALTH_LISTEN", "MSPDDP_METRICS_LISTEN"):
            if name in env:
                ports[name] = free_port()
                env[name] = f"127.0.0.1:{ports[name]}"
        extra_args = []
        if args.case == "limits":
            # Only the flags the server has had all along: TLS and the new ports off.
            for name in ("MSPDDP_TLS_CERT", "MSPDDP_TLS_KEY", "MSPDDP_TLS_CLIENT_CA",
                         "MSPDDP_METRICS_LISTEN", "MSPDDP_LOG_FORMAT"):
                env.pop(name, None)
            env["MSPDDP_HEALTH_LISTEN"] = ""  # empty: off (unset would mean the container default)
            env["MSPDDP_MAX_WAYPOINTS"] = "77"
            env["MSPDDP_MAX_STEPS"] = "5000"
            env["MSPDDP_MAX_REQUEST_BYTES"] = "300000"
            env["MSPDDP_PROGRESS_EVERY"] = "7"
            # valueFrom: resourceFieldRef limits.memory (divisor 1Mi) in the cluster.
            env["MSPDDP_MEMORY_LIMIT_MB"] = str(memory_limit_mib(container))
            extra_args = ["--max_queue=5"]  # the container's arguments win
        else:
            mounts, certs = layout_secret(args.root, spec, container, tmp)
            for name in ("MSPDDP_TLS_CERT", "MSPDDP_TLS_KEY", "MSPDDP_TLS_CLIENT_CA"):
                for mount_path, folder in mounts.items():
                    if env.get(name, "").startswith(mount_path + "/"):
                        env[name] = folder + env[name][len(mount_path):]
                f.check(os.path.exists(env.get(name, "")),
                        f"{name} points into the mounted Secret ({env.get(name)})")

        print("environment:", json.dumps(env, sort_keys=True))
        proc = subprocess.Popen(["/bin/sh", entrypoint, *extra_args], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        lines = []
        reader = threading.Thread(target=lambda: lines.extend(l.rstrip() for l in proc.stdout),
                                  daemon=True)
        reader.start()
        target = f"127.0.0.1:{ports['MSPDDP_LISTEN']}"
        try:
            if args.case == "limits":
                ok, out = wait_health(args.client, target, [], proc)
                if f.check(ok, f"the server answers health on {target}: {out.strip()}"):
                    code, out, err = run_client(args.client, "info", "--server", target)
                    info = json.loads(out) if code == 0 else {}
                    limits = info.get("limits", {})
                    f.check(info.get("workers") == int(env_k8s["MSPDDP_WORKERS"]),
                            f"MSPDDP_WORKERS -> workers {info.get('workers')}")
                    f.check(int(limits.get("max_total_steps", 0)) ==
                            int(env_k8s["MSPDDP_MAX_TOTAL_STEPS"]),
                            f"MSPDDP_MAX_TOTAL_STEPS -> {limits.get('max_total_steps')}")
                    f.check(int(limits.get("memory_budget_mb", 0)) ==
                            memory_limit_mib(container) // 2,
                            f"MSPDDP_MEMORY_LIMIT_MB -> memory_budget_mb "
                            f"{limits.get('memory_budget_mb')} (half the container's limit)")
                    f.check(limits.get("max_waypoints") == 77,
                            f"MSPDDP_MAX_WAYPOINTS -> {limits.get('max_waypoints')}")
                    f.check(limits.get("max_steps_per_segment") == 5000,
                            f"MSPDDP_MAX_STEPS -> {limits.get('max_steps_per_segment')}")
                    f.check(limits.get("max_request_bytes") == 300000,
                            f"MSPDDP_MAX_REQUEST_BYTES -> {limits.get('max_request_bytes')}")
                    f.check(info.get("default_progress_every") == 7,
                            f"MSPDDP_PROGRESS_EVERY -> {info.get('default_progress_every')}")
                    f.check(limits.get("max_queue") == 5,
                            f"container argument --max_queue=5 wins over MSPDDP_MAX_QUEUE=64 -> "
                            f"{limits.get('max_queue')}")
                    f.check(info.get("instance_id") == "pod-under-test",
                            f"MSPDDP_INSTANCE_ID -> {info.get('instance_id')}")
            else:
                health = f"127.0.0.1:{ports['MSPDDP_HEALTH_LISTEN']}"
                ok, out = wait_health(args.client, health, [], proc)
                f.check(ok, f"plaintext health port {health} (the probes'): {out.strip()}")
                mtls = ["--tls-ca", os.path.join(certs, "ca.pem"),
                        "--tls-cert", os.path.join(certs, "client.pem"),
                        "--tls-key", os.path.join(certs, "client.key"),
                        "--tls-server-name", "mspddp-planner.mspddp.svc"]
                code, out, err = run_client(args.client, "info", "--server", target, *mtls)
                info = json.loads(out) if code == 0 else {}
                f.check(code == 0 and info.get("instance_id") == "pod-under-test",
                        f"mutual TLS client with the cluster DNS name: exit {code} {err.strip()}")
                f.check(int(info.get("limits", {}).get("max_total_steps", 0)) ==
                        int(env_k8s["MSPDDP_MAX_TOTAL_STEPS"]), "the memory budget's max_total_steps")
                code, out, err = run_client(args.client, "health", "--server", target)
                f.check(code != 0, f"a plaintext client on the service port is refused: exit {code}")
                code, out, err = run_client(args.client, "health", "--server", target,
                                            "--tls-ca", os.path.join(certs, "ca.pem"),
                                            "--tls-server-name", "mspddp-planner.mspddp.svc")
                f.check(code != 0, f"a TLS client without a certificate is refused: exit {code}")
                url = f"http://127.0.0.1:{ports['MSPDDP_METRICS_LISTEN']}/metrics"
                try:
                    with urllib.request.urlopen(url, timeout=10) as reply:
                        body = reply.read().decode("utf-8", "replace")
                        f.check(reply.status == 200 and "# TYPE" in body,
                                f"GET {url}: {reply.status}, {len(body)} bytes of exposition text")
                except OSError as error:
                    f.check(False, f"GET {url}: {error}")
        finally:
            proc.send_signal(signal.SIGTERM)
            try:
                code = proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
                code = proc.wait(timeout=10)
            reader.join(timeout=10)
        print("server log:\n  " + "\n  ".join(lines))
        f.check(code == 0, f"SIGTERM -> exit {code}")
        if args.case == "full":
            objects = []
            for line in lines:
                if line.startswith("{"):
                    try:
                        objects.append(json.loads(line))
                    except ValueError:
                        f.check(False, f"log line is not JSON: {line}")
            f.check(bool(objects) and all(isinstance(o, dict) for o in objects),
                    f"MSPDDP_LOG_FORMAT=json: {len(objects)} JSON log lines")
    print(f"{'FAILED' if f.items else 'PASSED'}: {len(f.items)} failed")
    return 1 if f.items else 0


if __name__ == "__main__":
    sys.exit(main())
