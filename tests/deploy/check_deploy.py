#!/usr/bin/env python3
"""Checks of deploy/ that read the files as their engines would: bash -n of every script, a YAML parse
of every manifest (python3-yaml), the Kubernetes objects' cross-references, one binary path
everywhere, the Containerfile's use of deploy/install-deps.sh, the systemd hardening, and that every
`soilsweep CMD --flag` written in deploy/ is a flag that `soilsweep CMD --help` lists.

Usage: check_deploy.py SOURCE_DIR CHECK [SOILSWEEP_BIN]; prints one line per problem, exit 1 if any.
"""
import os
import re
import shlex
import subprocess
import sys

import yaml

BIN_PATH = "/usr/local/bin/soilsweep"
problems = []


def problem(msg):
    problems.append(msg)


def files_under(root, pred):
    out = []
    for d, _, names in os.walk(root):
        for n in sorted(names):
            p = os.path.join(d, n)
            if pred(p):
                out.append(p)
    return sorted(out)


def is_shell(path):
    if path.endswith((".sh", ".sbatch")):
        return True
    with open(path, "rb") as f:
        first = f.readline()
    return first.startswith(b"#!") and b"sh" in first


def check_bash(src):
    scripts = files_under(os.path.join(src, "deploy"), is_shell)
    if len(scripts) < 5:
        problem(f"expected the deploy scripts, found only {scripts}")
    for s in scripts:
        r = subprocess.run(["bash", "-n", s], capture_output=True, text=True)
        if r.returncode != 0:
            problem(f"bash -n {s}: {r.stderr.strip()}")
        if not os.access(s, os.X_OK):
            problem(f"{s}: not executable")


def manifests(src):
    return files_under(os.path.join(src, "deploy"), lambda p: p.endswith((".yaml", ".yml")))


def load_k8s(src):
    objs = []
    for m in manifests(src):
        try:
            docs = [d for d in yaml.safe_load_all(open(m)) if d is not None]
        except yaml.YAMLError as e:
            problem(f"{m}: YAML does not parse: {e}")
            continue
        for d in docs:
            for key in ("apiVersion", "kind", "metadata"):
                if key not in d:
                    problem(f"{m}: a document without {key}")
            objs.append((m, d))
    return objs


def containers(obj):
    spec = obj.get("spec", {}).get("template", {}).get("spec", {})
    return spec, spec.get("containers", [])


def check_yaml(src):
    objs = load_k8s(src)
    if not objs:
        problem("no Kubernetes manifests found under deploy/")
    by_kind = {}
    for m, d in objs:
        by_kind.setdefault(d["kind"], []).append((m, d))
    sts = by_kind.get("StatefulSet", [])
    dep = by_kind.get("Deployment", [])
    svc = by_kind.get("Service", [])
    hpa = by_kind.get("HorizontalPodAutoscaler", [])
    if len(sts) != 1 or len(dep) != 1 or len(svc) != 1 or len(hpa) != 1:
        problem(f"expected one StatefulSet, Deployment, Service and HPA; found {sorted(by_kind)}")
        return
    (_, s), (_, w), (_, service), (_, h) = sts[0], dep[0], svc[0], hpa[0]
    if s["spec"].get("replicas") != 1:
        problem("scheduler StatefulSet: replicas must be 1 (one writer of the SQLite file)")
    if not s["spec"].get("volumeClaimTemplates"):
        problem("scheduler StatefulSet: no persistent volume (volumeClaimTemplates)")
    # The Service selects the scheduler pods and names the ports the workers and clients use.
    labels = s["spec"]["template"]["metadata"]["labels"]
    if any(labels.get(k) != v for k, v in service["spec"]["selector"].items()):
        problem("Service selector does not match the scheduler pods")
    svc_name = service["metadata"]["name"]
    ports = {p["port"] for p in service["spec"]["ports"]}
    _, wc = containers(w)
    wargs = " ".join(wc[0].get("args", []))
    m = re.search(r"--connect=tcp://([^:]+):(\d+)", wargs)
    if not m or m.group(1) != svc_name or int(m.group(2)) not in ports:
        problem(f"workers connect to {m.group(0) if m else '?'}, not to Service {svc_name} ports {ports}")
    if h["spec"]["scaleTargetRef"]["name"] != w["metadata"]["name"]:
        problem("HPA does not target the worker Deployment")
    # Threads = CPU limit = CPU request.
    res = wc[0]["resources"]
    if res["requests"]["cpu"] != res["limits"]["cpu"]:
        problem("worker: CPU request != limit (a DEM job uses exactly --threads cores)")
    env = {e["name"]: e for e in wc[0].get("env", [])}
    if "--threads=$(SOILSWEEP_THREADS)" not in wc[0]["args"] or \
            env.get("SOILSWEEP_THREADS", {}).get("valueFrom", {}).get("resourceFieldRef", {}).get("resource") != "limits.cpu":
        problem("worker: --threads does not come from the CPU limit")
    # Probes are real health checks; grace periods cover the SIGTERM handling.
    for name, obj in (("scheduler", s), ("worker", w)):
        spec, cs = containers(obj)
        c = cs[0]
        if c.get("command") != [BIN_PATH]:
            problem(f"{name}: command is {c.get('command')}, expected [{BIN_PATH}]")
        probe = c.get("readinessProbe", {}).get("exec", {}).get("command", [])
        if probe[:2] != [BIN_PATH, "health"]:
            problem(f"{name}: readiness probe is not '{BIN_PATH} health': {probe}")
        if spec.get("terminationGracePeriodSeconds", 30) < 20:
            problem(f"{name}: terminationGracePeriodSeconds too short for the SIGTERM hand-back")
        if not spec.get("securityContext", {}).get("runAsNonRoot"):
            problem(f"{name}: not runAsNonRoot")
        # Every Secret mounted is one that make-secrets.sh writes.
        made = set(re.findall(r"secret (soilsweep-[a-z-]+)", open(os.path.join(src, "deploy/k8s/make-secrets.sh")).read()))
        for v in spec.get("volumes", []):
            if "secret" in v and v["secret"]["secretName"] not in made:
                problem(f"{name}: mounts Secret {v['secret']['secretName']}, which make-secrets.sh does not make ({made})")
    sc = containers(s)[1][0]
    if not sc.get("livenessProbe", {}).get("exec", {}).get("command", [])[:2] == [BIN_PATH, "health"]:
        problem("scheduler: liveness probe is not soilsweep health")


def check_paths(src):
    """One binary path in every deploy file; the Containerfile builds with deploy/install-deps.sh."""
    deploy = os.path.join(src, "deploy")
    seen = {}
    for p in files_under(deploy, lambda p: True):
        if p.endswith(("install-deps.sh", "quickstart.sh")):
            continue  # the lead's build scripts use build directories, not the installed binary
        for m in re.finditer(r"(?<![\w./])/[\w./-]*/bin/soilsweep\b", open(p).read()):
            seen.setdefault(m.group(0), set()).add(os.path.relpath(p, src))
    if set(seen) != {BIN_PATH}:
        problem(f"binary paths differ across deploy/: {seen}")
    for sub in ("container", "k8s", "slurm", "systemd"):
        if not any(sub in f for fs in seen.values() for f in fs):
            problem(f"deploy/{sub} never names {BIN_PATH}")
    cf = open(os.path.join(deploy, "container/Containerfile")).read()
    stages = re.findall(r"^FROM\s+(\S+)", cf, re.M)
    if len(stages) < 2 or not all("debian:12" in s for s in stages):
        problem(f"Containerfile: expected a multi-stage Debian 12 build, FROM lines: {stages}")
    if not re.search(r"^COPY deploy/install-deps.sh ", cf, re.M) or not re.search(r"^RUN /src/deploy/install-deps.sh", cf, re.M):
        problem("Containerfile: the build stage does not install with deploy/install-deps.sh")
    if not re.search(r"--prefix /usr/local\b", cf) or f'ENTRYPOINT ["{BIN_PATH}"]' not in cf:
        problem(f"Containerfile: install prefix / ENTRYPOINT do not give {BIN_PATH}")
    user = re.findall(r"^USER\s+(\S+)", cf, re.M)
    if not user or user[-1].split(":")[0] in ("root", "0"):
        problem(f"Containerfile: runs as {user[-1] if user else 'root'}, expected a non-root USER")
    if "useradd" not in cf:
        problem("Containerfile: no non-root user is created")


def unit_settings(path):
    text = open(path).read().replace("\\\n", " ")
    out = {}
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith(("#", "[")) and "=" in line:
            k, v = line.split("=", 1)
            out.setdefault(k, []).append(v)
    return out


def check_systemd(src):
    d = os.path.join(src, "deploy/systemd")
    for unit in ("soilsweep-scheduler.service", "soilsweep-worker@.service"):
        s = unit_settings(os.path.join(d, unit))
        for k, v in (("NoNewPrivileges", "yes"), ("ProtectSystem", "strict"), ("KillSignal", "SIGTERM")):
            if s.get(k) != [v]:
                problem(f"{unit}: {k}={s.get(k)}, expected {v}")
        if not s.get("Restart") or s["Restart"][0] not in ("on-failure", "always"):
            problem(f"{unit}: no restart policy")
        if not s.get("User") or s["User"][0] == "root":
            problem(f"{unit}: runs as root")
        rw = " ".join(s.get("ReadWritePaths", []))
        if not rw.startswith("/var/lib/soilsweep"):
            problem(f"{unit}: ReadWritePaths={rw}, expected only the state directory")
        if not s.get("ExecStart", [""])[0].startswith(BIN_PATH + " "):
            problem(f"{unit}: ExecStart does not run {BIN_PATH}")
    if "%i" not in open(os.path.join(d, "soilsweep-worker@.service")).read():
        problem("soilsweep-worker@.service does not use its instance name")
    import shutil
    if shutil.which("systemd-analyze") is None:
        # Not skipped: an unverified unit file is what this check exists to prevent.
        problem("systemd-analyze not found: install the Debian package systemd (deploy/install-deps.sh does)")
    else:
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            for f in os.listdir(d):
                shutil.copy(os.path.join(d, f), tmp)
            shutil.copy(os.path.join(d, "soilsweep-worker@.service"), os.path.join(tmp, "soilsweep-worker@1.service"))
            units = [os.path.join(tmp, u) for u in ("soilsweep-scheduler.service", "soilsweep-worker@1.service",
                                                     "soilsweep-workers.target")]
            r = subprocess.run(["systemd-analyze", "verify"] + units, capture_output=True, text=True)
            for line in (r.stdout + r.stderr).splitlines():
                # The binary is not installed on the test machine; anything else is a real finding.
                if line.strip() and f"Command {BIN_PATH} is not executable" not in line:
                    problem(f"systemd-analyze verify: {line}")


def deploy_invocations(src):
    """(file, subcommand, [flags]) for every soilsweep invocation written in deploy/."""
    out = []
    deploy = os.path.join(src, "deploy")
    for p in files_under(deploy, lambda p: p.endswith((".service", ".sbatch", ".sh"))):
        if p.endswith(("install-deps.sh", "quickstart.sh")):
            continue
        text = open(p).read().replace("\\\n", " ")
        for line in text.splitlines():
            if line.lstrip().startswith("#"):
                continue
            for m in re.finditer(r'(?:/usr/local/bin/soilsweep|"\$bin")\s+([a-z]+)(.*)', line):
                out.append((p, m.group(1), re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", m.group(2))))
            # The Slurm scripts keep the CURVE flags in arrays: sched_curve, worker_curve, client_curve.
            m = re.match(r"\s*(sched|worker|client)_curve=\((.*)\)", line)
            if m:
                cmds = {"sched": ["scheduler"], "worker": ["worker"], "client": ["health", "submit", "status", "cancel"]}
                for c in cmds[m.group(1)]:
                    out.append((p, c, re.findall(r"(?<![\w-])(--[a-z][a-z-]*)", m.group(2))))
    for m, d in load_k8s(src):
        spec = d.get("spec", {}).get("template", {}).get("spec", {})
        for c in spec.get("containers", []):
            cmds = [c.get("command", []) + c.get("args", [])]
            for probe in ("readinessProbe", "livenessProbe", "startupProbe"):
                cmds.append(c.get(probe, {}).get("exec", {}).get("command", []))
            for cmd in cmds:
                if len(cmd) > 1 and cmd[0] == BIN_PATH:
                    out.append((m, cmd[1], [a.split("=")[0] for a in cmd[2:] if a.startswith("--")]))
    return out


def check_flags(src, binary):
    helps = {}
    inv = deploy_invocations(src)
    if len(inv) < 10:
        problem(f"found only {len(inv)} soilsweep invocations in deploy/")
    for path, cmd, flags in inv:
        if cmd not in helps:
            r = subprocess.run([binary, cmd, "--help"], capture_output=True, text=True)
            helps[cmd] = r.stdout if r.returncode == 0 else None
        if helps[cmd] is None:
            problem(f"{os.path.relpath(path, src)}: 'soilsweep {cmd}' is not a command")
            continue
        for f in flags:
            if not re.search(r"(?<![\w-])" + re.escape(f) + r"(?![\w-])", helps[cmd]):
                problem(f"{os.path.relpath(path, src)}: 'soilsweep {cmd} {f}' is not an option of that command")


def main():
    src, check = sys.argv[1], sys.argv[2]
    if check == "bash":
        check_bash(src)
    elif check == "yaml":
        check_yaml(src)
    elif check == "paths":
        check_paths(src)
    elif check == "systemd":
        check_systemd(src)
    elif check == "flags":
        check_flags(src, sys.argv[3])
    else:
        problem(f"unknown check {check}")
    for p in problems:
        print(p)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
