#!/usr/bin/env python3
"""Consistency of deploy/kubernetes: names, labels, selectors, ports, mounted paths, Secret and
ConfigMap keys, and the CLI flags the containers pass. No container engine or cluster runs
here: nothing is applied or built, the manifests are checked against each other and the CLI.

Usage: kubernetes_test.py DEPLOY_KUBERNETES_DIR SWARMGRID_EXE
"""
import os
import posixpath
import re
import shutil
import subprocess
import sys

try:
    import yaml
except ImportError:
    print("FAIL: python3 has no PyYAML (apt-get install python3-yaml): manifests NOT checked")
    sys.exit(1)

errors = []


def check(cond, msg):
    if not cond:
        errors.append(msg)
    return cond


def main():
    kdir, exe = sys.argv[1], sys.argv[2]
    engines = [e for e in ("podman", "docker", "buildah") if shutil.which(e)]
    print("note: no cluster here; manifests are checked statically.")
    print("note: container engines found: %s; the Containerfile is %s" %
          (engines or "none", "checked by hand only" if not engines else "not built by this test (no engine daemon is assumed)"))

    objs = []
    for f in sorted(os.listdir(kdir)):
        if f.endswith(".yaml"):
            with open(os.path.join(kdir, f)) as fh:
                objs += [(f, d) for d in yaml.safe_load_all(fh) if d]
    by_kind = {}
    for f, d in objs:
        by_kind.setdefault(d["kind"], {})[d["metadata"]["name"]] = d
        check(d["metadata"].get("labels", {}).get("app.kubernetes.io/name") == "swarmgrid",
              "%s %s lacks label app.kubernetes.io/name=swarmgrid" % (d["kind"], d["metadata"]["name"]))
    for kind in ("Job", "Deployment", "Service", "PersistentVolumeClaim", "Secret", "ConfigMap"):
        check(kind in by_kind, "no %s in the manifests" % kind)
    if errors:
        return
    job = by_kind["Job"]["swarmgrid-coordinator"]
    dep = by_kind["Deployment"]["swarmgrid-worker"]
    svc = by_kind["Service"]["swarmgrid-coordinator"]

    # Selectors pick exactly the pods they mean.
    job_labels = job["spec"]["template"]["metadata"]["labels"]
    dep_labels = dep["spec"]["template"]["metadata"]["labels"]
    sel = svc["spec"]["selector"]
    check(all(job_labels.get(k) == v for k, v in sel.items()), "Service selector misses the coordinator pod")
    check(not all(dep_labels.get(k) == v for k, v in sel.items()), "Service selector also selects workers")
    dsel = dep["spec"]["selector"]["matchLabels"]
    check(all(dep_labels.get(k) == v for k, v in dsel.items()), "Deployment selector misses its pods")
    check(job["spec"]["template"]["spec"]["restartPolicy"] in ("Never", "OnFailure"), "Job restartPolicy")

    def args_of(c):
        a, flags = c["args"], {}
        for i, x in enumerate(a):
            if x.startswith("--"):
                flags[x] = a[i + 1] if i + 1 < len(a) and not a[i + 1].startswith("--") else None
        return a[0], flags

    cc = job["spec"]["template"]["spec"]["containers"][0]
    wc = dep["spec"]["template"]["spec"]["containers"][0]
    ccmd, cflags = args_of(cc)
    wcmd, wflags = args_of(wc)
    check(ccmd == "coordinator" and wcmd == "worker", "containers run coordinator / worker")
    check(cc["image"] == wc["image"], "coordinator and workers use different images")

    # Ports: --bind port == containerPort == Service targetPort; worker --connect == Service.
    m = re.fullmatch(r"tcp://([^:]+):(\d+)", cflags.get("--bind") or "")
    check(m, "coordinator --bind is not tcp://HOST:PORT")
    cports = {p["name"]: p["containerPort"] for p in cc.get("ports", [])}
    sp = svc["spec"]["ports"][0]
    target = cports.get(sp["targetPort"], sp["targetPort"])
    if m:
        check(int(m.group(2)) == target, "--bind port %s != Service targetPort %s" % (m.group(2), target))
        check(int(m.group(2)) in cports.values(), "--bind port is not a containerPort")
    wm = re.fullmatch(r"tcp://([^:]+):(\d+)", wflags.get("--connect") or "")
    check(wm and wm.group(1) == svc["metadata"]["name"] and int(wm.group(2)) == sp["port"],
          "worker --connect %s is not the Service %s:%s" % (wflags.get("--connect"), svc["metadata"]["name"], sp["port"]))

    # Non-loopback bind => CURVE keys on both sides.
    for f in ("--curve-secret", "--allow"):
        check(f in cflags, "coordinator binds %s without %s" % (cflags.get("--bind"), f))
    for f in ("--curve-secret", "--coordinator-key"):
        check(f in wflags, "worker lacks %s" % f)

    # Every file flag lies in a mount whose volume exists and holds that file.
    def check_paths(pod, c, flags, names):
        vols = {v["name"]: v for v in pod["volumes"]}
        mounts = c.get("volumeMounts", [])
        for mnt in mounts:
            check(mnt["name"] in vols, "%s mounts undefined volume %s" % (c["name"], mnt["name"]))
        for flag in names:
            path = flags.get(flag)
            if not check(path, "%s has no %s" % (c["name"], flag)):
                continue
            hits = [mn for mn in mounts if path == mn["mountPath"] or path.startswith(mn["mountPath"].rstrip("/") + "/")]
            if not check(hits, "%s %s %s is on no mounted volume" % (c["name"], flag, path)):
                continue
            mn = max(hits, key=lambda x: len(x["mountPath"]))
            v = vols.get(mn["name"], {})
            rel = posixpath.relpath(path, mn["mountPath"])
            if "secret" in v or "configMap" in v:
                kind, name = ("Secret", v["secret"]["secretName"]) if "secret" in v else ("ConfigMap", v["configMap"]["name"])
                obj = by_kind.get(kind, {}).get(name)
                if not check(obj, "%s %s (for %s) is not defined" % (kind, name, flag)):
                    continue
                keys = set(obj.get("data", {}) or {}) | set(obj.get("stringData", {}) or {})
                check(rel == "." or rel in keys, "%s %s has no key %s for %s" % (kind, name, rel, flag))
                check(rel != "." or keys, "%s %s (directory for %s) is empty" % (kind, name, flag))
            elif "persistentVolumeClaim" in v:
                claim = v["persistentVolumeClaim"]["claimName"]
                check(claim in by_kind["PersistentVolumeClaim"], "PVC %s is not defined" % claim)
                pvc = by_kind["PersistentVolumeClaim"].get(claim, {})
                check(pvc.get("spec", {}).get("accessModes") == ["ReadWriteOnce"],
                      "the database PVC must be ReadWriteOnce (SQLite WAL: one host)")
                check(not mn.get("readOnly"), "%s is mounted read-only" % flag)
        return mounts

    jpod, dpod = job["spec"]["template"]["spec"], dep["spec"]["template"]["spec"]
    check_paths(jpod, cc, cflags, ["--spec", "--db", "--curve-secret", "--allow"])
    check_paths(dpod, wc, wflags, ["--curve-secret", "--coordinator-key"])

    # The liveness probe reads the database the coordinator writes.
    probe = cc.get("livenessProbe", {}).get("exec", {}).get("command", [])
    check(probe[:2] == ["swarmgrid", "status"] and "--db" in probe
          and probe[probe.index("--db") + 1] == cflags.get("--db"),
          "liveness probe %s does not run swarmgrid status on --db %s" % (probe, cflags.get("--db")))

    # Resource requests; one thread per requested core.
    for c in (cc, wc):
        req = c.get("resources", {}).get("requests", {})
        check("cpu" in req and "memory" in req, "%s lacks cpu/memory requests" % c["name"])
    cpu = str(wc["resources"]["requests"]["cpu"])
    cores = int(cpu[:-1]) / 1000 if cpu.endswith("m") else float(cpu)
    check(float(wflags.get("--threads", "0")) == cores, "worker --threads != its cpu request")

    # Flags exist in the CLI, the CURVE ones included (the manifests mount keys made by keygen).
    top = subprocess.run([exe, "--help"], capture_output=True, text=True).stdout
    check(re.search(r"^ +keygen ", top, re.M), "this build has no `swarmgrid keygen`")
    for cmd, flags in ((ccmd, cflags), (wcmd, wflags), ("status", {"--db": None})):
        helptext = subprocess.run([exe, cmd, "--help"], capture_output=True, text=True).stdout
        for f in flags:
            check(f in helptext, "swarmgrid %s has no flag %s" % (cmd, f))

    # The Containerfile installs the .deb on Debian and the manifests run its user.
    with open(os.path.join(kdir, "Containerfile")) as fh:
        cf = fh.read()
    check(re.search(r"^FROM debian:", cf, re.M), "Containerfile is not Debian-based")
    check(re.search(r"apt-get install .*swarmgrid_.*\.deb", cf), "Containerfile does not install the .deb")
    uid = re.search(r"^USER (\d+)", cf, re.M)
    for pod in (jpod, dpod):
        check(uid and pod.get("securityContext", {}).get("runAsUser") == int(uid.group(1)),
              "runAsUser differs from the Containerfile USER")


main()
if errors:
    for e in errors:
        print("FAIL:", e)
    sys.exit(1)
print("ok: kubernetes manifests consistent")
