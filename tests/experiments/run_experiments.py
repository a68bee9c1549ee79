#!/usr/bin/python3
"""Runs the paper's experiments E1-E6 in the simulator and writes docs/results.md.

Every experiment is a mission file under config/missions/experiments/ run by
`build/locoman run` with one controller (locomanip, baseline, fixed_force) and
optional `--set` overrides (sweep points). Runs go to out/experiments/<id>/ in
parallel processes, up to the core count. Every figure in the report is read
from the runs' summary.json and timeseries.csv; nothing is typed by hand.

Usage: tests/experiments/run_experiments.py [--quick] [--jobs N] [--only E1,E3]
         [--binary build/locoman] [--out out/experiments] [--doc docs/results.md]
         [--check] [--no-plots]

--check (the claim tests of `make test`): every experiment run must reach the
verdict plan.yaml records for it (`expected: reproduced` or `not_reproduced`);
a claim that starts to hold or stops holding fails the check until the plan
(and so docs/results.md) says so. Exit code 1 on any mismatch.
Debian packages: python3, python3-matplotlib, python3-yaml (make deps).
"""

import argparse
import concurrent.futures
import csv
import json
import math
import os
import subprocess
import sys
import time

import yaml

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PLAN = os.path.join(ROOT, "config", "missions", "experiments", "plan.yaml")


def load_plan(path):
    with open(path) as f:
        plan = yaml.safe_load(f)
    return plan


def run_id(exp_id, controller, point):
    name = f"{exp_id}-{controller}"
    if point is not None:
        name += "-" + str(point["label"])
    return name.replace(" ", "_").replace("/", "_")


def expand(plan, only, quick):
    """Yields one job per (experiment, controller, sweep point)."""
    jobs = []
    for exp in plan["experiments"]:
        if only and exp["id"] not in only:
            continue
        points = exp.get("sweep") or [None]
        if quick and exp.get("quick_points") is not None:
            points = [p for p in points if p is None or p["label"] in exp["quick_points"]]
        for controller in exp["controllers"]:
            for point in points:
                sets = list(exp.get("set", []))
                if point is not None:
                    sets += point.get("set", [])
                jobs.append({
                    "exp": exp["id"],
                    "controller": controller,
                    "point": None if point is None else point["label"],
                    "mission": exp["mission"],
                    "set": sets,
                    "id": run_id(exp["id"], controller, point),
                })
    return jobs


def run_job(job, binary, out_root):
    out = os.path.join(out_root, job["id"])
    cmd = [binary, "run", os.path.join(ROOT, job["mission"]), "--controller", job["controller"],
           "--out", out]
    for s in job["set"]:
        cmd += ["--set", s]
    t0 = time.monotonic()
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.monotonic() - t0
    result = dict(job)
    result.update({"exit": proc.returncode, "wall_s": wall, "out": out, "log": proc.stdout[-4000:],
                   "command": " ".join(cmd)})
    summary_path = os.path.join(out, "summary.json")
    result["summary"] = None
    if os.path.exists(summary_path):
        with open(summary_path) as f:
            result["summary"] = json.load(f)
    return result


def read_series(out):
    path = os.path.join(out, "timeseries.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return None
    cols = {k: [] for k in rows[0].keys()}
    for r in rows:
        for k, v in r.items():
            try:
                cols[k].append(float(v))
            except (TypeError, ValueError):
                cols[k].append(float("nan"))
    return cols


def metric(result, name, default=float("nan")):
    s = result.get("summary") or {}
    v = s.get("metrics", {}).get(name, default)
    return default if v is None else v  # null: never measured (e.g. a box never grasped)


def success(result):
    s = result.get("summary") or {}
    return bool(s.get("success", False)) and result["exit"] == 0


def outcome(result):
    """How a run ended, as its summary says: "succeeded", or the status and reason (e.g. fell_after_mission: ...)."""
    s = result.get("summary") or {}
    status = s.get("status") or ("succeeded" if success(result) else f"exit {result['exit']}")
    return status if status == "succeeded" or not s.get("reason") else s["reason"]


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{digits}f}"


# --- verdicts: one function per experiment, numbers from plan.yaml's criteria ---

def by(results, exp, controller=None, point=None):
    out = [r for r in results if r["exp"] == exp]
    if controller is not None:
        out = [r for r in out if r["controller"] == controller]
    if point is not None:
        out = [r for r in out if r["point"] == point]
    return out


def verdict_e1(results, crit):
    lm, bl = by(results, "E1", "locomanip"), by(results, "E1", "baseline")
    if not lm or not bl:
        return "not run", ""
    lm, bl = lm[0], bl[0]
    r = crit["max_ratio"]
    h = metric(lm, "max_com_height_error_m") <= r * metric(bl, "max_com_height_error_m")
    p = metric(lm, "max_pitch_error_rad") <= r * metric(bl, "max_pitch_error_rad")
    ok = success(lm) and h and p
    # Over the whole run (the mission and the post-mission hold); whether the baseline falls, and when.
    why = (f"height error {fmt(metric(lm, 'max_com_height_error_m'), 4)} vs {fmt(metric(bl, 'max_com_height_error_m'), 4)} m, "
           f"pitch error {fmt(metric(lm, 'max_pitch_error_rad'), 4)} vs {fmt(metric(bl, 'max_pitch_error_rad'), 4)} rad "
           f"(locomanip vs baseline over the whole run; needed ratio <= {r}); locomanip: {outcome(lm)}; "
           f"baseline: {outcome(bl)}")
    return ("reproduced" if ok else "not reproduced"), why


def verdict_e2(results, crit):
    lm_heavy = [r for r in by(results, "E2", "locomanip") if r["point"] == crit["locomanip_must_carry"]]
    if not lm_heavy:
        return "not run", ""
    ok_heavy = success(lm_heavy[0])
    bl_fail = [r for r in by(results, "E2", "baseline") if not success(r)]
    lm_ok = {r["point"] for r in by(results, "E2", "locomanip") if success(r)}
    bl_fail_where_ours_ok = [r["point"] for r in bl_fail if r["point"] in lm_ok]
    ok = ok_heavy and len(bl_fail_where_ours_ok) > 0
    why = (f"locomanip {'carries' if ok_heavy else 'does not carry'} {crit['locomanip_must_carry']}; "
           f"baseline fails where locomanip succeeds at: {', '.join(map(str, bl_fail_where_ours_ok)) or 'none'}")
    return ("reproduced" if ok else "not reproduced"), why


def verdict_e3(results, crit):
    """The paper's E3: the planner succeeds at every lift time; the fixed force fails at the fast point and
    degrades at the degrade point (fails, or at least min_pitch_ratio times the planner's max pitch error)."""
    fast, slow = crit["fast_point"], crit["degrade_point"]
    lm_all = by(results, "E3", "locomanip")
    lm, ff = by(results, "E3", "locomanip", fast), by(results, "E3", "fixed_force", fast)
    if not lm or not ff:
        return "not run", ""
    ratio = crit["min_pitch_ratio"]
    planner_ok = all(success(r) for r in lm_all)
    ff_fails_fast = not success(ff[0])
    lm_slow, ff_slow = by(results, "E3", "locomanip", slow), by(results, "E3", "fixed_force", slow)
    if lm_slow and ff_slow:
        degrades = (not success(ff_slow[0])) or (
            metric(ff_slow[0], "max_pitch_error_rad") >= ratio * metric(lm_slow[0], "max_pitch_error_rad"))
        slow_why = (f"at {slow}: fixed force {outcome(ff_slow[0])} (pitch error "
                    f"{fmt(metric(ff_slow[0], 'max_pitch_error_rad'), 4)} vs the planner's "
                    f"{fmt(metric(lm_slow[0], 'max_pitch_error_rad'), 4)} rad; degraded: {fmt(degrades)})")
    else:
        degrades = True  # not run in this subset (the claim test): judged on the points run
        slow_why = f"{slow} not run in this subset"
    ok = planner_ok and ff_fails_fast and degrades
    why = (f"planner at {', '.join(str(r['point']) for r in lm_all)}: "
           f"{'all succeed' if planner_ok else 'not all succeed'} "
           f"({'; '.join(str(r['point']) + ' ' + outcome(r) for r in lm_all if not success(r)) or 'none failed'}); "
           f"at {fast}: fixed force {outcome(ff[0])} (pitch error {fmt(metric(ff[0], 'max_pitch_error_rad'), 4)} vs the "
           f"planner's {fmt(metric(lm[0], 'max_pitch_error_rad'), 4)} rad); {slow_why}")
    return ("reproduced" if ok else "not reproduced"), why


def verdict_e4(results, crit):
    rs = by(results, "E4")
    if not rs:
        return "not run", ""
    all_ok = all(success(r) for r in rs)
    z = {r["point"]: metric(r, "min_com_height_ref_m") for r in rs}
    pitch = {r["point"]: metric(r, "max_abs_pitch_ref_rad") for r in rs}
    order = (z.get("squat", 1) < z.get("baseline", 0) and pitch.get("pitch", 0) > pitch.get("baseline", 1))
    why = ("lowest CoM reference: " + ", ".join(f"{k} {fmt(v, 3)} m" for k, v in z.items()) +
           "; largest pitch reference: " + ", ".join(f"{k} {fmt(v, 3)} rad" for k, v in pitch.items()))
    return ("reproduced" if all_ok and order else "not reproduced"), why


def verdict_e5(results, crit):
    rs = by(results, "E5", "locomanip")
    if not rs:
        return "not run", ""
    r = rs[0]
    ang = metric(r, "door_max_angle_rad")
    contacts = metric(r, "door_frame_contact_ticks")
    ok = success(r) and ang >= math.radians(crit["min_angle_deg"]) - 1e-9 and contacts == 0
    why = f"door reached {fmt(math.degrees(ang) if not math.isnan(ang) else ang, 1)} deg, frame contact ticks {fmt(contacts, 0)}"
    return ("reproduced" if ok else "not reproduced"), why


def verdict_e6(results, crit):
    rs = by(results, "E6", "locomanip")
    if not rs:
        return "not run", ""
    r = rs[0]
    d = metric(r, "object_carry_distance_m")
    ok = success(r) and d >= crit["min_distance_m"]
    why = f"carried {fmt(d, 2)} m"
    return ("reproduced" if ok else "not reproduced"), why


VERDICTS = {"E1": verdict_e1, "E2": verdict_e2, "E3": verdict_e3, "E4": verdict_e4,
            "E5": verdict_e5, "E6": verdict_e6}


def plot_experiment(exp, rs, fig_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = []
    panels = [("z_m", "trunk height (m)", "ref_height_m"), ("pitch_rad", "pitch (rad)", "ref_pitch_rad"),
              ("object_z_m", "object height (m)", None), ("fm_z_n", "manipulation force z (N)", None)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 9), sharex=True)
    drew = False
    for r in rs:
        ts = read_series(r["out"])
        if ts is None or "t_s" not in ts:
            continue
        label = r["controller"] + ("" if r["point"] is None else f" {r['point']}")
        for ax, (col, title, ref) in zip(axes, panels):
            if col in ts:
                line, = ax.plot(ts["t_s"], ts[col], label=label, linewidth=1)
                drew = True
                if ref and ref in ts:
                    ax.plot(ts["t_s"], ts[ref], linestyle="--", color=line.get_color(), linewidth=0.8)
            ax.set_ylabel(title)
    if not drew:
        plt.close(fig)
        return files
    axes[0].legend(fontsize=7, loc="best")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"{exp['id']}: {exp['title']} (dashed: references)")
    fig.tight_layout()
    path = os.path.join(fig_dir, f"{exp['id'].lower()}_timeseries.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    files.append(path)
    if exp["id"] == "E2":
        fig, ax = plt.subplots(figsize=(7, 3))
        for controller in exp["controllers"]:
            pts = [(float(str(r["point"]).rstrip("kg")), 1.0 if success(r) else 0.0)
                   for r in rs if r["controller"] == controller]
            pts.sort()
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=controller)
        ax.set_xlabel("payload (kg)")
        ax.set_ylabel("success (1) / failure (0)")
        ax.set_yticks([0, 1])
        ax.legend()
        fig.tight_layout()
        path = os.path.join(fig_dir, "e2_success_vs_payload.png")
        fig.savefig(path, dpi=90)
        plt.close(fig)
        files.append(path)
    return files


def check_claims(plan, results):
    """Compares each run experiment's verdict with plan.yaml's `expected`; returns the mismatches."""
    bad = []
    for exp in plan["experiments"]:
        if not any(r["exp"] == exp["id"] for r in results):
            continue
        verdict, why = VERDICTS[exp["id"]](results, exp.get("pass", {}))
        expected = str(exp.get("expected", "")).replace("_", " ")
        ok = verdict == expected
        print(f"{'ok  ' if ok else 'FAIL'} {exp['id']}: {verdict} (plan.yaml expects {expected or 'nothing'}): {why}")
        if not ok:
            bad.append(exp["id"])
    return bad


def write_report(plan, results, doc_path, fig_dir, elapsed_s, jobs_n, quick, plots=True):
    os.makedirs(fig_dir, exist_ok=True)
    lines = ["# Results: the paper's experiments in our simulator", "",
             "Written by `make experiments` (tests/experiments/run_experiments.py) from the runs' "
             "summary.json and timeseries.csv; do not edit by hand.", "",
             f"Run: {len(results)} missions in {elapsed_s:.0f} s wall time with {jobs_n} parallel processes "
             f"on this machine ({os.cpu_count()} cores){' (quick subset)' if quick else ''}.", "",
             "`make test` runs the cheapest of them as a claim test (ctest `experiment_claims_test`: E1, "
             "E2 at its quick point with both controllers, E3 at 0.25 s with both variants, E5): each "
             "verdict must be the one `config/missions/experiments/plan.yaml` records as `expected`, so a "
             "claim that starts or stops holding fails the test until the plan says so.", "",
             "## Pass criteria", ""]
    for exp in plan["experiments"]:
        lines.append(f"- **{exp['id']}** ({exp['title']}): {exp['criterion']}")
    lines.append("")
    for exp in plan["experiments"]:
        rs = [r for r in results if r["exp"] == exp["id"]]
        lines += [f"## {exp['id']}: {exp['title']}", "", f"Paper's claim: {exp['claim']}", "",
                  f"Mission: `{exp['mission']}`" + (f", overrides {', '.join('`'+s+'`' for s in exp.get('set', []))}" if exp.get("set") else ""), ""]
        if not rs:
            lines += ["Not run in this report.", ""]
            continue
        lines += ["| controller | point | success | max CoM height error (m) | max pitch error (rad) | object rise (m) | time to complete (s) | exit |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in rs:
            lines.append(f"| {r['controller']} | {r['point'] or '-'} | {fmt(success(r))} | "
                         f"{fmt(metric(r, 'max_com_height_error_m'), 4)} | {fmt(metric(r, 'max_pitch_error_rad'), 4)} | "
                         f"{fmt(metric(r, 'object_max_rise_m'), 3)} | {fmt(metric(r, 'time_to_complete_s'), 2)} | {r['exit']} |")
        verdict, why = VERDICTS[exp["id"]](results, exp.get("pass", {}))
        lines += ["", f"**Verdict: {verdict}.** {why}", ""]
        if exp.get("finding"):
            label = "Reason found" if verdict != "reproduced" else "Measured"
            lines += [f"{label}: {exp['finding']}", ""]
        failed = [r for r in rs if not success(r)]
        for r in failed:
            s = r.get("summary") or {}
            reason = s.get("failure_reason") or s.get("error") or r["log"].strip().splitlines()[-1:] 
            lines.append(f"- {r['id']} failed: {reason}")
        if failed:
            lines.append("")
        for path in (plot_experiment(exp, rs, fig_dir) if plots else []):
            rel = os.path.relpath(path, os.path.dirname(doc_path))
            lines += [f"![{exp['id']}]({rel})", ""]
    with open(doc_path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "locoman"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "experiments"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "results.md"))
    ap.add_argument("--plan", default=PLAN)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--only", default="")
    ap.add_argument("--quick", action="store_true", help="only each experiment's quick_points")
    ap.add_argument("--check", action="store_true", help="fail unless every verdict is plan.yaml's expected one")
    ap.add_argument("--no-plots", action="store_true", help="write the report without plots")
    args = ap.parse_args()
    plan = load_plan(args.plan)
    only = {s.strip() for s in args.only.split(",") if s.strip()}
    jobs = expand(plan, only, args.quick)
    t0 = time.monotonic()
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = [pool.submit(run_job, j, args.binary, args.out) for j in jobs]
        for fut in concurrent.futures.as_completed(futures):
            r = fut.result()
            print(f"{r['id']}: exit {r['exit']}, success {success(r)}, {r['wall_s']:.1f} s", flush=True)
            results.append(r)
    order = {j["id"]: i for i, j in enumerate(jobs)}
    results.sort(key=lambda r: order[r["id"]])
    elapsed = time.monotonic() - t0
    os.makedirs(os.path.dirname(os.path.abspath(args.doc)), exist_ok=True)
    write_report(plan, results, args.doc, os.path.join(os.path.dirname(args.doc), "results"), elapsed,
                 args.jobs, args.quick, plots=not args.no_plots)
    print(f"wrote {args.doc} ({len(results)} runs, {elapsed:.0f} s)")
    if args.check:
        bad = check_claims(plan, results)
        if bad:
            print("claim check FAILED for " + ", ".join(bad))
            return 1
        print("claim check passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
