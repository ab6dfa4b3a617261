#!/usr/bin/env python3
"""Checks the deployment files against each other and against the server's flags.

- Kubernetes (deploy/k8s/luxpose.yaml): probes on the gRPC container port, which is the
  port --listen binds; the grace period exceeds preStop + drain + shutdown grace; the
  Service is headless and selects the pods; the PodDisruptionBudget leaves a replica.
- systemd (deploy/luxpose.service): a dedicated user, ProtectSystem=strict, a state
  directory, and a stop timeout beyond drain + grace.
- Dockerfile: multi-stage, runs as a non-root user.
- Every flag the image, the manifests and the unit pass exists in `luxpose-server --help`.
- yamllint passes on every YAML file of the repository.
Exits non-zero naming each problem.
"""
import argparse
import pathlib
import re
import shlex
import subprocess
import sys

import yaml

problems = []


def check(ok, what):
    if not ok:
        problems.append(what)


def flag_values(args):
    """--flag value pairs of an argument list (flags without a value map to True)."""
    out = {}
    i = 0
    while i < len(args):
        a = args[i]
        if a.startswith("--"):
            if i + 1 < len(args) and not args[i + 1].startswith("--"):
                out[a] = args[i + 1]
                i += 2
                continue
            out[a] = True
        i += 1
    return out


def port_of(address):
    return int(address.rsplit(":", 1)[1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--server", required=True, help="the luxpose-server binary")
    ap.add_argument("--root", required=True, help="the repository")
    a = ap.parse_args()
    root = pathlib.Path(a.root)
    help_text = subprocess.run([a.server, "--help"], capture_output=True, text=True).stdout
    known = set(re.findall(r"--[a-z][a-z0-9-]*", help_text))
    check("--listen" in known, "luxpose-server --help lists no --listen")

    def known_flags(flags, where):
        for f in flags:
            check(f in known, f"{where}: {f} is not a luxpose-server flag")

    # Kubernetes.
    docs = list(yaml.safe_load_all((root / "deploy/k8s/luxpose.yaml").read_text()))
    kinds = {d["kind"]: d for d in docs}
    for k in ("Deployment", "Service", "PodDisruptionBudget"):
        check(k in kinds, f"k8s: no {k}")
    dep = kinds["Deployment"]
    pod = dep["spec"]["template"]
    container = pod["spec"]["containers"][0]
    args = container["args"]
    flags = flag_values(args)
    known_flags([x for x in args if x.startswith("--")], "k8s args")
    ports = {p["name"]: p["containerPort"] for p in container["ports"]}
    check(port_of(flags["--listen"]) == ports.get("grpc"),
          "k8s: --listen port is not the grpc container port")
    check(port_of(flags["--metrics-listen"]) == ports.get("metrics"),
          "k8s: --metrics-listen port is not the metrics container port")
    for probe in ("readinessProbe", "livenessProbe"):
        p = container.get(probe, {})
        check("grpc" in p, f"k8s: {probe} is not a native gRPC probe")
        check(p.get("grpc", {}).get("port") == ports.get("grpc"),
              f"k8s: {probe} port is not the grpc container port")
    pre_stop = container["lifecycle"]["preStop"]["exec"]["command"]
    pre_stop_s = float(pre_stop[-1]) if pre_stop[0] == "sleep" else 0
    drain_s = int(flags.get("--drain-ms", 0)) / 1000
    grace_s = int(flags.get("--shutdown-grace-ms", 10000)) / 1000
    period = pod["spec"]["terminationGracePeriodSeconds"]
    check(period > pre_stop_s + drain_s + grace_s,
          f"k8s: terminationGracePeriodSeconds {period} does not exceed preStop "
          f"{pre_stop_s} + drain {drain_s} + grace {grace_s} s")
    check("--tokens" in flags, "k8s: the replicas serve without --tokens")
    mounts = {m["mountPath"] for m in container.get("volumeMounts", [])}
    check(any(str(flags.get("--tokens", "")).startswith(m + "/") for m in mounts),
          "k8s: the --tokens file is not on a mounted volume")
    secrets = [v for v in pod["spec"].get("volumes", []) if "secret" in v]
    check(bool(secrets), "k8s: the tokens do not come from a Secret")
    check(flags.get("--db") == "$(LUXPOSE_DB_URL)", "k8s: --db is not the database URL")
    envs = {e["name"]: e for e in container.get("env", [])}
    check("secretKeyRef" in envs.get("LUXPOSE_DB_URL", {}).get("valueFrom", {}),
          "k8s: LUXPOSE_DB_URL does not come from a Secret")
    check(dep["spec"]["replicas"] >= 3, "k8s: fewer than 3 replicas")
    labels = pod["metadata"]["labels"]
    svc = kinds["Service"]
    check(svc["spec"].get("clusterIP") == "None", "k8s: the Service is not headless")
    check(all(labels.get(k) == v for k, v in svc["spec"]["selector"].items()),
          "k8s: the Service does not select the pods")
    for p in svc["spec"]["ports"]:
        check(p["targetPort"] in ports or p["targetPort"] in ports.values(),
              f"k8s: Service port {p['name']} targets no container port")
    pdb = kinds["PodDisruptionBudget"]
    check(all(labels.get(k) == v for k, v in pdb["spec"]["selector"]["matchLabels"].items()),
          "k8s: the PodDisruptionBudget does not select the pods")
    check(pdb["spec"]["minAvailable"] < dep["spec"]["replicas"],
          "k8s: the PodDisruptionBudget allows no disruption")

    # systemd.
    unit = (root / "deploy/luxpose.service").read_text()
    unit_flat = re.sub(r"\\\n\s*", " ", unit)
    settings = dict(re.findall(r"^(\w+)=(.*)$", unit_flat, re.M))
    check("DynamicUser" in settings or "User" in settings, "systemd: no dedicated user")
    check(settings.get("ProtectSystem") == "strict", "systemd: ProtectSystem is not strict")
    check("StateDirectory" in settings, "systemd: no StateDirectory")
    exec_args = shlex.split(settings["ExecStart"])
    known_flags([x for x in exec_args if x.startswith("--")], "systemd ExecStart")
    unit_flags = flag_values(exec_args)
    stop_s = int(settings.get("TimeoutStopSec", "90").rstrip("s"))
    check(stop_s > int(unit_flags.get("--drain-ms", 0)) / 1000 +
          int(unit_flags.get("--shutdown-grace-ms", 10000)) / 1000,
          "systemd: TimeoutStopSec does not exceed drain + grace")

    # Dockerfile.
    docker = (root / "deploy/Dockerfile").read_text()
    docker_flat = re.sub(r"\\\n\s*", " ", docker)
    check(len(re.findall(r"^FROM ", docker, re.M)) >= 2, "Dockerfile: not multi-stage")
    users = re.findall(r"^USER (\S+)", docker, re.M)
    check(bool(users) and users[-1] not in ("0", "root"), "Dockerfile: runs as root")
    entry = re.search(r"^ENTRYPOINT (\[.*\])", docker_flat, re.M)
    check(entry and "luxpose-server" in entry.group(1), "Dockerfile: entry point is not the server")
    cmd = re.search(r"^CMD (\[.*\])", docker_flat, re.M)
    if cmd:
        known_flags([x for x in yaml.safe_load(cmd.group(1)) if x.startswith("--")],
                    "Dockerfile CMD")

    # yamllint on every YAML file.
    files = sorted(str(p) for p in root.rglob("*.y*ml")
                   if not any(part.startswith("build") for part in p.relative_to(root).parts))
    files.append(str(root / ".yamllint"))
    lint = subprocess.run(["yamllint", "-c", str(root / ".yamllint"), "-f", "parsable", *files],
                          capture_output=True, text=True)
    check(lint.returncode == 0, "yamllint:\n" + lint.stdout + lint.stderr)

    for p in problems:
        print("deploy check: " + p, file=sys.stderr)
    print(f"deploy check: {len(files)} YAML files linted, "
          f"{'OK' if not problems else str(len(problems)) + ' problems'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
