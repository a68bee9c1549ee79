#!/usr/bin/python3
"""Checks that a change preserves behaviour: every shipped run gives the same run log with two binaries.

Runs, one at a time, with the OLD and the NEW binary:
  - every shipped mission (config/missions/*.yaml except phase_defaults.yaml) with each controller,
  - every experiment point of config/missions/experiments/plan.yaml (as tests/experiments/run_experiments.py
    expands them: experiment x controller x sweep point, with its --set overrides),
  - the walks and the stand run of docs/locomotion.md's table and docs/viewer.md,
then compares each pair: the same exit code, `locoman diff OLD.lmlog NEW.lmlog` finds no differing cycle
(exit 0), and the summaries' state hashes agree. One line per run; exit 1 on any difference, 2 on bad
arguments (e.g. a binary that does not exist or a base revision that does not build).

Usage: tests/make/check_same_runs.py (--old BIN | --base REV) [--new build/locoman] [--quick] [--only TEXT]
         [--keep DIR]
  --base REV   builds REV's `locoman` in a temporary git worktree (Release, ccache, -j2) and uses it as OLD
  --quick      the default mission, open_door and one walk (during development)
  --only TEXT  only the runs whose name contains TEXT
  --keep DIR   write the runs' folders under DIR (default: a temporary folder, removed afterwards)
Example: tests/make/check_same_runs.py --base main --quick
"""

import argparse
import glob
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
CONTROLLERS = ["locomanip", "baseline", "fixed_force"]

# The walks the docs show (docs/locomotion.md's results table, docs/viewer.md) and the stand run (docs/replay.md).
WALKS = [
    ("stand-3s", ["stand", "--seconds", "3"]),
    ("walk-stand", ["walk", "--gait", "stand", "--seconds", "10"]),
    ("walk-trot-in-place", ["walk", "--seconds", "10"]),
    ("walk-vx0.5", ["walk", "--vx", "0.5", "--seconds", "10", "--controller", "baseline"]),
    ("walk-vx1.0", ["walk", "--vx", "1.0", "--seconds", "10"]),
    ("walk-vx1.5", ["walk", "--vx", "1.5", "--seconds", "10"]),
    ("walk-vy0.3", ["walk", "--vy", "0.3", "--seconds", "10"]),
    ("walk-yaw0.5", ["walk", "--yaw-rate", "0.5", "--seconds", "10"]),
    ("walk-yaw1.5", ["walk", "--yaw-rate", "1.5", "--seconds", "10"]),
    ("walk-vx0.5-yaw0.5", ["walk", "--vx", "0.5", "--yaw-rate", "0.5", "--seconds", "10"]),
    ("walk-walkgait-vx0.3", ["walk", "--gait", "walk", "--vx", "0.3", "--seconds", "10"]),
    ("walk-pace-vx0.3", ["walk", "--gait", "pace", "--vx", "0.3", "--seconds", "10"]),
    ("walk-push60", ["walk", "--vx", "0.3", "--push-n", "60", "--push-at-s", "5", "--push-duration-s", "0.1"]),
    ("walk-push200", ["walk", "--vx", "0.3", "--push-n", "200", "--push-at-s", "5", "--push-duration-s", "0.1"]),
    ("walk-box8kg-vx0.4", ["walk", "--vx", "0.4", "--seconds", "10", "--world", "config/world/box_8kg.yaml"]),
    ("walk-crouch", ["walk", "--start", "crouch", "--vx", "0.3", "--seconds", "6"]),
]


def missions():
    runs = []
    for path in sorted(glob.glob(os.path.join(ROOT, "config", "missions", "*.yaml"))):
        name = os.path.splitext(os.path.basename(path))[0]
        if name == "phase_defaults":
            continue
        rel = os.path.relpath(path, ROOT)
        for c in CONTROLLERS:
            runs.append((f"mission-{name}-{c}", ["run", rel, "--controller", c]))
    return runs


def experiments():
    spec = importlib.util.spec_from_file_location("run_experiments",
                                                  os.path.join(ROOT, "tests", "experiments", "run_experiments.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    runs = []
    for job in mod.expand(mod.load_plan(mod.PLAN), None, False):
        args = ["run", job["mission"], "--controller", job["controller"]]
        for s in job["set"]:
            args += ["--set", s]
        runs.append((job["id"], args))
    return runs


def quick_runs():
    return [("mission-default-locomanip", ["run", "config/missions/default.yaml"]),
            ("mission-open_door-locomanip", ["run", "config/missions/open_door.yaml"]),
            ("walk-vx0.5", dict(WALKS)["walk-vx0.5"])]


def build_base(rev, work):
    """REV's locoman built in a temporary worktree under `work`; returns the binary's path."""
    tree = os.path.join(work, "base-src")
    subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", tree, rev], check=True,
                   stdout=subprocess.DEVNULL)
    try:
        env = dict(os.environ)
        env.setdefault("CCACHE_DIR", "/root/.cache/ccache")
        env.setdefault("CCACHE_BASEDIR", os.path.dirname(ROOT))
        launcher = shutil.which("ccache")
        cfg = ["cmake", "-S", tree, "-B", os.path.join(tree, "build"), "-DCMAKE_BUILD_TYPE=Release"]
        if launcher:
            cfg.append("-DCMAKE_CXX_COMPILER_LAUNCHER=" + launcher)
        subprocess.run(cfg, check=True, env=env, stdout=subprocess.DEVNULL)
        subprocess.run(["cmake", "--build", os.path.join(tree, "build"), "-j2", "--target", "locoman"], check=True,
                       env=env, stdout=subprocess.DEVNULL)
        binary = os.path.join(work, "locoman-" + rev.replace("/", "_"))
        shutil.copy2(os.path.join(tree, "build", "locoman"), binary)
        return binary
    finally:
        subprocess.run(["git", "-C", ROOT, "worktree", "remove", "--force", tree], stdout=subprocess.DEVNULL)


def run_one(binary, args, out):
    proc = subprocess.run([binary] + args + ["--out", out], cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    summary = None
    path = os.path.join(out, "summary.json")
    if os.path.exists(path):
        with open(path) as f:
            summary = json.load(f)
    return proc.returncode, summary, proc.stdout


def compare(name, args, old, new, work):
    """One line for the run; True when both binaries gave the same run."""
    out_old, out_new = os.path.join(work, "old", name), os.path.join(work, "new", name)
    rc_old, sum_old, _ = run_one(old, args, out_old)
    rc_new, sum_new, log_new = run_one(new, args, out_new)
    problems = []
    if rc_old != rc_new:
        problems.append(f"exit {rc_old} -> {rc_new}")
    log_a, log_b = os.path.join(out_old, "run.lmlog"), os.path.join(out_new, "run.lmlog")
    cycles = "?"
    if not (os.path.exists(log_a) and os.path.exists(log_b)):
        problems.append("no run.lmlog" + ("" if os.path.exists(log_b) else ": " + log_new.strip()[-200:]))
    else:
        d = subprocess.run([new, "diff", log_a, log_b], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True)
        first = d.stdout.strip().splitlines()[0] if d.stdout.strip() else ""
        if d.returncode != 0:
            problems.append("diff: " + " | ".join(d.stdout.strip().splitlines()[:3]))
        else:
            cycles = first.split()[0]
    h_old = (sum_old or {}).get("state_hash")
    h_new = (sum_new or {}).get("state_hash")
    if h_old is None or h_old != h_new:
        problems.append(f"state hash {h_old} -> {h_new}")
    status = (sum_new or {}).get("status", "-")
    if problems:
        print(f"DIFF  {name}: " + "; ".join(problems), flush=True)
        return False
    print(f"same  {name}: {cycles} cycles, state hash {h_new}, exit {rc_new}, {status}", flush=True)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--old", help="the old locoman binary")
    g.add_argument("--base", help="a git revision whose locoman is built and used as the old binary")
    ap.add_argument("--new", default=os.path.join(ROOT, "build", "locoman"), help="the new binary")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--only", default=None)
    ap.add_argument("--keep", default=None)
    a = ap.parse_args()

    work = a.keep or tempfile.mkdtemp(prefix="check_same_runs.")
    os.makedirs(work, exist_ok=True)
    try:
        if a.base:
            try:
                old = build_base(a.base, work)
            except subprocess.CalledProcessError as e:
                print(f"check_same_runs: cannot build {a.base}: {e}", file=sys.stderr)
                return 2
        else:
            old = os.path.abspath(a.old)
        new = os.path.abspath(a.new)
        for b in (old, new):
            if not os.access(b, os.X_OK):
                print(f"check_same_runs: {b}: not an executable", file=sys.stderr)
                return 2
        runs = quick_runs() if a.quick else missions() + experiments() + WALKS
        if a.only:
            runs = [r for r in runs if a.only in r[0]]
        failed = [name for name, args in runs if not compare(name, args, old, new, work)]
        print(f"{len(runs) - len(failed)} of {len(runs)} runs the same" +
              ("" if not failed else "; differing: " + ", ".join(failed)))
        return 1 if failed else 0
    finally:
        if not a.keep:
            shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
