#!/usr/bin/python3
"""Runs the paper's experiments E1-E6 in the simulator and writes docs/results.md.

Every experiment is a mission file under config/missions/experiments/ run by
`build/locoman run` with one controller (locomanip, baseline, fixed_force) and
optional `--set` overrides (sweep points). The plan becomes campaigns
(docs/campaigns.md): one per experiment and one per (ablation, experiment),
its controllers compared on its sweep points (one axis of labelled override
sets), written to out/experiments/campaigns/<name>.yaml and run one after the
other by `locoman campaign --out out/experiments/<name> --engine E -j N`
(engine local by default; parallel and slurm as for any campaign). Every figure
in the report is read from the campaigns' results.csv and the runs'
summary.json and timeseries.csv; nothing is typed by hand.
The ablations of plan.yaml (each addition beyond the paper switched off by
`--set`) re-run their experiments with locomanip; --quick leaves them out.

Usage: tests/experiments/run_experiments.py [--quick] [--jobs N] [--only E1,E3]
         [--engine local|parallel|slurm] [--resume]
         [--binary build/locoman] [--out out/experiments] [--doc docs/results.md]
         [--check] [--no-plots] [--report-only]

Each campaign folder starts afresh (the runs of an earlier build are no results
of this one); --resume keeps their complete runs (the campaign's resume: same
command lines, same build). --report-only writes the report from the campaign
folders an earlier run left in --out, running nothing.

--check (the claim tests of `make test`): every experiment run must reach the
verdict plan.yaml records for it (`expected: reproduced`, `partly_reproduced`
or `not_reproduced`); a claim that starts to hold or stops holding fails the
check until the plan (and so docs/results.md) says so. Exit code 1 on any
mismatch. A verdict is judged on the points that ran (the quick subset judges
the criteria its points decide).
Debian packages: python3, python3-matplotlib, python3-yaml (make deps).
"""

import argparse
import csv
import json
import math
import os
import shutil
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


def repo_relative(text):
    """A text for the report with this checkout's absolute paths made repository-relative."""
    return str(text).replace(ROOT + os.sep, "").replace(ROOT, ".")


def run_id(exp_id, controller, point, ablation=None):
    name = f"{exp_id}-{controller}"
    if point is not None:
        name += "-" + str(point["label"])
    if ablation is not None:
        name += "-no_" + ablation
    return name.replace(" ", "_").replace("/", "_")


def job(exp, controller, point, ablation=None):
    sets = list(exp.get("set", []))
    if point is not None:
        sets += point.get("set", [])
    if ablation is not None:
        sets += ablation.get("set", [])
    return {
        "exp": exp["id"],
        "controller": controller,
        "point": None if point is None else point["label"],
        "value": None if point is None else point.get("value"),
        "ablation": None if ablation is None else ablation["id"],
        "mission": exp["mission"],
        "set": sets,
        "id": run_id(exp["id"], controller, point, None if ablation is None else ablation["id"]),
    }


def expand(plan, only, quick):
    """Yields one job per (experiment, controller, sweep point), then the ablations' jobs (not with quick)."""
    jobs = []
    for exp in plan["experiments"]:
        if only and exp["id"] not in only:
            continue
        points = exp.get("sweep") or [None]
        if quick and exp.get("quick_points") is not None:
            points = [p for p in points if p is None or p["label"] in exp["quick_points"]]
        for controller in exp["controllers"]:
            for point in points:
                jobs.append(job(exp, controller, point))
    abl = plan.get("ablations") or {}
    if not quick:
        for exp in plan["experiments"]:
            if exp["id"] not in abl.get("experiments", []) or (only and exp["id"] not in only):
                continue
            for variant in abl.get("variants", []):
                for point in exp.get("sweep") or [None]:
                    jobs.append(job(exp, abl["controller"], point, variant))
    return jobs


def campaign_groups(jobs):
    """The plan's runs as campaigns: one per experiment and per (ablation variant, experiment), in job order.
    Each is (name, [jobs]); a campaign compares its controllers on its sweep points (docs/campaigns.md)."""
    groups = {}
    for j in jobs:
        name = j["exp"] + ("" if j["ablation"] is None else "-no_" + j["ablation"])
        groups.setdefault(name, []).append(j)
    return list(groups.items())


# The results column of the sweep points' axis (results.csv's `point` is the point's index).
SWEEP_AXIS = "sweep_point"


def campaign_file(name, group, plan, sensors):
    """The campaign (a dict, written as YAML) that runs one group: the experiment's mission and controllers,
    its and the ablation's overrides, its sweep points as one axis of labelled override sets, every output kept
    (the report reads timeseries.csv)."""
    exp = next(e for e in plan["experiments"] if e["id"] == group[0]["exp"])
    abl = None
    if group[0]["ablation"] is not None:
        abl = next(v for v in plan["ablations"]["variants"] if v["id"] == group[0]["ablation"])
    controllers = []
    labels = []
    for j in group:
        if j["controller"] not in controllers:
            controllers.append(j["controller"])
        if j["point"] is not None and j["point"] not in labels:
            labels.append(j["point"])
    c = {"name": f"experiments_{name}",
         "description": f"{exp['id']}: {exp['title']}" + ("" if abl is None else f" ({abl['id']} switched off)"),
         "mission": exp["mission"], "controllers": controllers, "keep": "all"}
    sets = list(exp.get("set", [])) + ([] if abl is None else list(abl.get("set", [])))
    if sets:
        c["set"] = sets
    if sensors:
        c["run_options"] = ["--sensors", sensors]
    if labels:
        points = {str(p["label"]): p for p in exp["sweep"]}
        c["axes"] = [{"name": SWEEP_AXIS, "sets": [{"label": str(l), "set": list(points[str(l)].get("set", []))}
                                                   for l in labels]}]
    return c


def campaign_results(group, camp_dir):
    """The group's jobs with their results, read from the campaign's results.csv (which run is which) and each
    run's summary.json. A run's exit status is its summary's: 0 when it succeeded, 1 otherwise (a run that
    refused its input stops the campaign itself, exit 2)."""
    by_key = {}
    with open(os.path.join(camp_dir, "results.csv")) as f:
        for row in csv.DictReader(f):
            by_key[(row["controller"], row.get(SWEEP_AXIS))] = row
    out = []
    for j in group:
        result = dict(j)
        row = by_key.get((j["controller"], None if j["point"] is None else str(j["point"])))
        result.update({"exit": -1, "out": "", "summary": None, "log": ""})
        if row is None:
            result["log"] = f"not in {camp_dir}/results.csv"
            out.append(result)
            continue
        result["out"] = os.path.join(camp_dir, "runs", row["run"])
        try:
            with open(os.path.join(result["out"], "summary.json")) as f:
                result["summary"] = json.load(f)
            result["exit"] = 0 if result["summary"].get("success") else 1
        except (OSError, ValueError) as e:
            result["log"] = f"no summary: {e}"
        out.append(result)
    return out


def run_campaigns(plan, jobs, args):
    """Runs (or, --report-only, reads) every campaign of the plan, one after the other, each with
    `locoman campaign --engine E -j N`; returns the jobs' results and the campaigns' wall time."""
    out_root = os.path.abspath(args.out)
    camp_root = os.path.join(out_root, "campaigns")
    os.makedirs(camp_root, exist_ok=True)
    results = []
    for name, group in campaign_groups(jobs):
        path = os.path.join(camp_root, f"{name}.yaml")
        camp_dir = os.path.join(out_root, name)
        if not args.report_only:
            with open(path, "w") as f:
                f.write("# Written by tests/experiments/run_experiments.py from config/missions/experiments/plan.yaml\n")
                yaml.safe_dump(campaign_file(name, group, plan, args.sensors), f, sort_keys=False, width=1000)
            # A fresh folder unless --resume: the runs of an earlier build are no results of this one.
            if not args.resume and os.path.isdir(camp_dir):
                shutil.rmtree(camp_dir)
            cmd = [os.path.abspath(args.binary), "campaign", path, "--out", camp_dir, "--engine", args.engine,
                   "-j", str(max(1, args.jobs)), "--no-plots"]
            print(" ".join(cmd), flush=True)
            code = subprocess.run(cmd, cwd=ROOT).returncode
            if code != 0:
                raise SystemExit(f"campaign {name} exited with status {code} ({camp_dir})")
        for r in campaign_results(group, camp_dir):
            print(f"{r['id']}: exit {r['exit']}, success {success(r)}", flush=True)
            results.append(r)
    return results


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
    return status if status == "succeeded" or not s.get("reason") else repo_relative(s["reason"])


def short_outcome(result):
    """The outcome's first clause: "succeeded", "fell_after_mission", "phase 3 'carry' (carry) failed"."""
    s = result.get("summary") or {}
    if success(result):
        return "succeeded"
    status = s.get("status") or f"exit {result['exit']}"
    reason = s.get("reason") or ""
    if status == "failed" and " at t=" in reason:
        return reason.split(" at t=")[0]
    return status


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    return f"{x:.{digits}f}"


def tick_s(result):
    s = result.get("summary") or {}
    ticks, t = s.get("ticks"), s.get("sim_time_s")
    return t / ticks if ticks and t else float("nan")


def phase_of_type(result, phase_type):
    """The first phase of that type in the summary (name, index, start and end tick), or None."""
    for i, ph in enumerate((result.get("summary") or {}).get("phases", [])):
        if ph.get("type") == phase_type:
            return dict(ph, index=i)
    return None


def phase_duration_s(result, phase_type):
    ph = phase_of_type(result, phase_type)
    if ph is None or ph.get("end_tick") is None or ph.get("outcome") != "succeeded":
        return float("nan")
    return (ph["end_tick"] - ph["start_tick"]) * tick_s(result)


def mission_config(result, group, key_path):
    """A value of one of the mission's configuration files (configs: GROUP), e.g. the robot's arm torque limit."""
    try:
        with open(os.path.join(ROOT, result["mission"])) as f:
            mission = yaml.safe_load(f)
        with open(os.path.join(ROOT, mission["configs"][group])) as f:
            node = yaml.safe_load(f)
        for k in key_path:
            node = node[k]
        return float(node)
    except (OSError, KeyError, TypeError, ValueError):
        return float("nan")


def arm_torque_saturation(result, phase_type="lift"):
    """(time at the arm's torque limit in the phase, peak |arm torque|, the limit): from timeseries.csv's
    arm_tau_nm rows of that phase and the robot file's arm.actuator.torque_limit_nm."""
    limit = mission_config(result, "robot", ["arm", "actuator", "torque_limit_nm"])
    ts = read_series(result["out"])
    ph = phase_of_type(result, phase_type)
    if ts is None or ph is None or "arm_tau_nm" not in ts or "phase" not in ts or len(ts.get("t_s", [])) < 2:
        return float("nan"), float("nan"), limit
    dt = ts["t_s"][1] - ts["t_s"][0]
    taus = [abs(t) for t, p in zip(ts["arm_tau_nm"], ts["phase"]) if p == ph["index"]]
    if not taus:
        return float("nan"), float("nan"), limit
    at_limit = sum(1 for t in taus if t >= 0.99 * limit) * dt  # the command's quantisation sits at the limit
    return at_limit, max(taus), limit


def reach_pose(result, phase_type="grasp"):
    """E4: the trunk references of the reach, from timeseries.csv: (stand height ref, lowest height ref in the
    phase, largest pitch ref in the phase, nose down positive)."""
    ts = read_series(result["out"])
    ph = phase_of_type(result, phase_type)
    if ts is None or ph is None or not all(k in ts for k in ("phase", "ref_height_m", "ref_pitch_rad")):
        return float("nan"), float("nan"), float("nan")
    stand = [h for h, p in zip(ts["ref_height_m"], ts["phase"]) if p < ph["index"]]
    h = [v for v, p in zip(ts["ref_height_m"], ts["phase"]) if p == ph["index"]]
    th = [v for v, p in zip(ts["ref_pitch_rad"], ts["phase"]) if p == ph["index"]]
    if not stand or not h:
        return float("nan"), float("nan"), float("nan")
    return stand[-1], min(h), max(th)


# --- verdicts: one function per experiment, numbers from plan.yaml's `pass:` ---
#
# Each verdict is a list of parts, each the paper's statement, whether it holds
# (None: not decided by the points run) and what was measured. All parts hold:
# reproduced; none: not reproduced; some: partly reproduced.

def by(results, exp, controller=None, point=None):
    out = [r for r in results if r["exp"] == exp and r.get("ablation") is None]
    if controller is not None:
        out = [r for r in out if r["controller"] == controller]
    if point is not None:
        out = [r for r in out if r["point"] == point]
    return out


def judge(parts):
    decided = [p for p in parts if p[1] is not None]
    if not decided:
        return "not run", ""
    held = [p for p in decided if p[1]]
    verdict = ("reproduced" if len(held) == len(decided) else "not reproduced" if not held
               else "partly reproduced")
    text = "; ".join(f"{name}: {'yes' if ok else 'NO' if ok is False else 'not run in this subset'}"
                     + (f" ({detail})" if detail else "") for name, ok, detail in parts)
    return verdict, text


def not_held(parts):
    return [name for name, ok, _ in parts if ok is False]


def verdict_e1(results, exp):
    crit = exp["pass"]
    lm, bl = by(results, "E1", "locomanip"), by(results, "E1", "baseline")
    if not lm or not bl:
        return "not run", "", []
    lm, bl = lm[0], bl[0]
    r = crit["max_ratio"]
    eh, ebh = metric(lm, "max_com_height_error_m"), metric(bl, "max_com_height_error_m")
    ep, ebp = metric(lm, "max_pitch_error_rad"), metric(bl, "max_pitch_error_rad")
    parts = [
        ("locomanip completes the task (the whole run)", success(lm), outcome(lm)),
        (f"locomanip holds the CoM height (max error at most {r} x the baseline's)", eh <= r * ebh,
         f"{fmt(eh, 4)} vs {fmt(ebh, 4)} m"),
        (f"locomanip holds the pitch (max error at most {r} x the baseline's)", ep <= r * ebp,
         f"{fmt(ep, 4)} vs {fmt(ebp, 4)} rad"),
    ]
    verdict, text = judge(parts)
    return verdict, text + f". Baseline (reported, not judged): {outcome(bl)}", parts


def sweep_boundary(rs, unit):
    """'succeeds up to X (first failure at Y)' over a sweep's numeric `value`s, in order."""
    pts = sorted((r for r in rs if r.get("value") is not None), key=lambda r: r["value"])
    if not pts:
        return "-"
    last_ok, first_fail = None, None
    for r in pts:
        if success(r) and first_fail is None:
            last_ok = r["value"]
        elif not success(r) and first_fail is None:
            first_fail = r["value"]
    later_ok = [r["value"] for r in pts if first_fail is not None and r["value"] > first_fail and success(r)]
    g = lambda v: f"{v:g} {unit}"
    text = (f"succeeds up to {g(last_ok)}" if last_ok is not None else f"fails from the lightest point, {g(pts[0]['value'])}")
    if first_fail is not None and last_ok is not None:
        text += f", fails from {g(first_fail)}"
    elif first_fail is None:
        text += " (every point run)"
    if later_ok:
        text += f" (succeeds again at {', '.join(g(v) for v in later_ok)})"
    return text


def sweep_step(rs):
    vals = sorted({r["value"] for r in rs if r.get("value") is not None})
    steps = {round(b - a, 9) for a, b in zip(vals, vals[1:])}
    return f"{min(steps):g}" if steps else "-"


def verdict_e2(results, exp):
    crit = exp["pass"]
    lm, bl = by(results, "E2", "locomanip"), by(results, "E2", "baseline")
    if not lm and not bl:
        return "not run", "", []
    b_max, l_min = crit["baseline_max_kg"], crit["locomanip_carries_kg"]

    def all_of(rs, pred_point, want):
        sel = [r for r in rs if r.get("value") is not None and pred_point(r["value"])]
        if not sel:
            return None, "not run"
        bad = [r["point"] for r in sel if success(r) != want]
        return not bad, (f"{'fails' if want else 'succeeds'} at {', '.join(bad)}" if bad
                         else f"{', '.join(r['point'] for r in sel)}")

    ok_b_low, d_b_low = all_of(bl, lambda v: v <= b_max + 1e-9, True)
    ok_b_high, d_b_high = all_of(bl, lambda v: v > b_max + 1e-9, False)
    ok_l, d_l = all_of(lm, lambda v: v <= l_min + 1e-9, True)
    if not any(r.get("value") is not None and abs(r["value"] - l_min) < 1e-9 for r in lm):
        ok_l, d_l = None, f"{l_min:g} kg not run"
    parts = [
        (f"the baseline lifts and carries every payload up to {b_max:g} kg", ok_b_low, d_b_low),
        (f"the baseline fails at every payload above {b_max:g} kg", ok_b_high, d_b_high),
        (f"locomanip lifts and carries {l_min:g} kg (and every lighter payload)", ok_l, d_l),
    ]
    verdict, text = judge(parts)
    text += (f". Measured boundaries (mass step {sweep_step(lm + bl)} kg): baseline {sweep_boundary(bl, 'kg')}; "
             f"locomanip {sweep_boundary(lm, 'kg')}")
    return verdict, text, parts


def verdict_e3(results, exp):
    """The paper's E3: both variants succeed at the quasi-static lift; the fixed force degrades (still completes,
    height or pitch error at least min_error_ratio times the planner's) at the degrade point and fails at the
    fast point; the planner succeeds at every lift time."""
    crit = exp["pass"]
    slow, mid, fast = crit["quasi_static_point"], crit["degrade_point"], crit["fast_point"]
    lm_all = by(results, "E3", "locomanip")
    if not lm_all and not by(results, "E3", "fixed_force"):
        return "not run", "", []
    ratio = crit["min_error_ratio"]

    def one(controller, point):
        rs = by(results, "E3", controller, point)
        return rs[0] if rs else None

    ff_slow, ff_mid, ff_fast, lm_mid = one("fixed_force", slow), one("fixed_force", mid), one("fixed_force", fast), \
        one("locomanip", mid)
    parts = [("with the planner every lift time succeeds (the whole run)",
              all(success(r) for r in lm_all) if lm_all else None,
              "; ".join(f"{r['point']} {short_outcome(r)}" for r in lm_all)),
             (f"with the fixed force the {slow} lift succeeds", None if ff_slow is None else success(ff_slow),
              "" if ff_slow is None else short_outcome(ff_slow))]
    if ff_mid is not None and lm_mid is not None:
        rh = metric(ff_mid, "max_com_height_error_m") / max(metric(lm_mid, "max_com_height_error_m"), 1e-12)
        rp = metric(ff_mid, "max_pitch_error_rad") / max(metric(lm_mid, "max_pitch_error_rad"), 1e-12)
        degraded = success(ff_mid) and (rh >= ratio or rp >= ratio)
        parts.append((f"with the fixed force the {mid} lift degrades: it completes, with a max height or pitch "
                      f"error at least {ratio:g} x the planner's", degraded,
                      f"{short_outcome(ff_mid)}; errors {fmt(rh, 2)} x (height) and {fmt(rp, 2)} x (pitch) the planner's"))
    else:
        parts.append((f"with the fixed force the {mid} lift degrades", None, ""))
    parts.append((f"with the fixed force the {fast} lift fails", None if ff_fast is None else not success(ff_fast),
                  "" if ff_fast is None else short_outcome(ff_fast)))
    verdict, text = judge(parts)
    lifts = []
    for r in by(results, "E3"):
        at, peak, limit = arm_torque_saturation(r)
        lifts.append(f"{r['controller']} {r['point']}: {fmt(phase_duration_s(r, 'lift'), 2)} s, "
                     f"{fmt(at, 2)} s at the limit (peak {fmt(peak, 1)} N m)")
        lim = limit
    text += (f". Measured lift duration (the lift phase, set lift time to the arm within its tolerance of the set "
             f"angle) and the arm's time at its {fmt(lim, 0)} N m torque limit in it: " + "; ".join(lifts))
    return verdict, text, parts


def verdict_e4(results, exp):
    crit = exp["pass"]
    rs = by(results, "E4")
    if not rs:
        return "not run", "", []
    tol_h, tol_p = crit["height_change_m"], crit["pitch_change_rad"]
    pose = {}
    for r in rs:
        stand, hmin, pmax = reach_pose(r)
        pose[r["point"]] = (stand - hmin, pmax)  # the squat (m) and the pitch (rad) of the reach pose
    b = pose.get("baseline")

    def lower(p):
        return None if p not in pose or b is None else pose[p][0] > b[0] + tol_h

    def pitched(p):
        return None if p not in pose or b is None else pose[p][1] > b[1] + tol_p

    mixed = None if lower("mixed") is None else lower("mixed") and pitched("mixed")
    parts = [
        ("every preset completes the lift", all(success(r) for r in rs),
         "; ".join(f"{r['point']} {short_outcome(r)}" for r in rs)),
        (f"the baseline pose keeps the stand's height and pitch and reaches with the arm (within {tol_h:g} m and "
         f"{tol_p:g} rad)", None if b is None else (b[0] <= tol_h and abs(b[1]) <= tol_p),
         "" if b is None else f"{fmt(b[0], 3)} m lower, {fmt(b[1], 3)} rad pitch"),
        (f"the squat pose trades CoM height (more than {tol_h:g} m lower than the baseline)", lower("squat"), ""),
        (f"the pitch pose trades body rotation (more than {tol_p:g} rad more pitch than the baseline)",
         pitched("pitch"), ""),
        ("the mixed pose uses all DOFs (lower and more pitched than the baseline, by those margins)", mixed, ""),
    ]
    verdict, text = judge(parts)
    text += (". Reach pose against the stand's reference (grasp phase, timeseries ref_height_m / ref_pitch_rad, "
             "nose down positive): " + ", ".join(f"{k} {fmt(v[0], 3)} m lower and {fmt(v[1], 3)} rad"
                                               for k, v in pose.items()))
    return verdict, text, parts


def door_line(r):
    ang = metric(r, "door_max_angle_rad")
    return (f"{fmt(math.degrees(ang) if not math.isnan(ang) else ang, 1)} deg, "
            f"{fmt(metric(r, 'door_frame_contact_ticks'), 0)} frame-contact ticks, {short_outcome(r)}")


def verdict_e5(results, exp):
    crit = exp["pass"]
    nominal = by(results, "E5", "locomanip", crit["nominal_point"])
    if not nominal:
        return "not run", "", []
    r = nominal[0]
    ang = metric(r, "door_max_angle_rad")
    parts = [
        ("locomanip turns the handle and pushes the door open (the whole run succeeds)", success(r), outcome(r)),
        (f"the door past {crit['min_angle_deg']} degrees", ang >= math.radians(crit["min_angle_deg"]) - 1e-9,
         f"{fmt(math.degrees(ang) if not math.isnan(ang) else ang, 1)} deg"),
    ]
    # Collision-free in the motion at every door resistance of collision_free_points (issue 20, item 3);
    # a point not in this run's subset (--quick) is not judged.
    for point in crit.get("collision_free_points", [crit["nominal_point"]]):
        rp = by(results, "E5", "locomanip", point)
        contacts = metric(rp[0], "door_frame_contact_ticks") if rp else float("nan")
        parts.append((f"collision-free with the door frame at {point} (0 robot-frame contact ticks)",
                      None if not rp else contacts == 0, f"{fmt(contacts, 0)} ticks" if rp else ""))
    verdict, text = judge(parts)
    others = [x for x in by(results, "E5") if x is not r]
    if others:
        text += (". Measured at every door resistance (success and angle not judged): " +
                 "; ".join(f"{x['controller']} {x['point']}: {door_line(x)}" for x in others))
    return verdict, text, parts


def verdict_e6(results, exp):
    crit = exp["pass"]
    rs = by(results, "E6", "locomanip")
    if not rs:
        return "not run", "", []
    r = rs[0]
    d = metric(r, "object_carry_distance_m")
    parts = [("locomanip lifts the 8 kg box and carries it while walking (the whole run succeeds)", success(r),
              outcome(r)),
             (f"carried at least {crit['min_distance_m']:g} m", d >= crit["min_distance_m"], f"{fmt(d, 2)} m")]
    return (*judge(parts), parts)


VERDICTS = {"E1": verdict_e1, "E2": verdict_e2, "E3": verdict_e3, "E4": verdict_e4,
            "E5": verdict_e5, "E6": verdict_e6}


def verdict_of(results, exp):
    return VERDICTS[exp["id"]](results, exp)


def plot_experiment(exp, rs, fig_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    files = []
    panels = [("z_m", "trunk height (m)", "ref_height_m"), ("pitch_rad", "pitch (rad)", "ref_pitch_rad"),
              ("object_z_m", "object height (m)", None), ("fm_z_n", "manipulation force z (N)", None)]
    if exp["id"] == "E5":
        panels[2] = ("door_angle_rad", "door angle (rad)", None)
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
            pts = [(r["value"], 1.0 if success(r) else 0.0)
                   for r in rs if r["controller"] == controller and r.get("value") is not None]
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
        if not any(r["exp"] == exp["id"] and r.get("ablation") is None for r in results):
            continue
        verdict, why, _ = verdict_of(results, exp)
        expected = str(exp.get("expected", "")).replace("_", " ")
        ok = verdict == expected
        print(f"{'ok  ' if ok else 'FAIL'} {exp['id']}: {verdict} (plan.yaml expects {expected or 'nothing'}): {why}")
        if not ok:
            bad.append(exp["id"])
    return bad


# Columns beyond the common ones, per experiment: (header, function of a run).
EXTRA_COLUMNS = {
    "E3": [("lift duration (s)", lambda r: fmt(phase_duration_s(r, "lift"), 2)),
           ("arm at torque limit in the lift (s)", lambda r: fmt(arm_torque_saturation(r)[0], 2))],
    "E5": [("door max (deg)", lambda r: fmt(math.degrees(metric(r, "door_max_angle_rad")), 1)),
           ("frame-contact ticks", lambda r: fmt(metric(r, "door_frame_contact_ticks"), 0))],
    "E6": [("carried (m)", lambda r: fmt(metric(r, "object_carry_distance_m"), 2))],
    "E2": [("carried (m)", lambda r: fmt(metric(r, "object_carry_distance_m"), 2))],
}


def results_table(exp_id, rs):
    extra = EXTRA_COLUMNS.get(exp_id, [])
    head = (["controller", "point", "success (whole run)", "how it ended", "max CoM height error (m)",
             "max pitch error (rad)", "object rise (m)"] + [h for h, _ in extra] + ["time to complete (s)", "exit"])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rs:
        cells = ([r["controller"], str(r["point"] or "-"), fmt(success(r)), short_outcome(r),
                  fmt(metric(r, "max_com_height_error_m"), 4), fmt(metric(r, "max_pitch_error_rad"), 4),
                  fmt(metric(r, "object_max_rise_m"), 3)] + [f(r) for _, f in extra] +
                 [fmt(metric(r, "time_to_complete_s"), 2), str(r["exit"])])
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def ablation_section(plan, results):
    abl = plan.get("ablations") or {}
    if not abl:
        return []
    lines = ["## Additions beyond the paper, and ablations", "", abl.get("intro", "").strip(), "",
             "| addition | switched off by | why it was added |", "|---|---|---|"]
    for v in abl.get("variants", []):
        if v.get("addition"):
            lines.append(f"| {v['addition']} | {', '.join('`' + s + '`' for s in v['set'])} | {v['why']} |")
    lines.append("")
    rs = [r for r in results if r.get("ablation") is not None]
    if not rs:
        return lines + ["The ablation runs are not in this report (quick subset).", ""]
    exps = [e for e in plan["experiments"] if e["id"] in abl.get("experiments", [])]
    ctrl = abl["controller"]
    head = ["switched off"] + [e["id"] + (" (" + e["ablation_column"] + ")" if e.get("ablation_column") else "")
                               for e in exps]
    lines += [f"{ctrl}, each run judged over the whole run as above; a row's label is what is switched off "
              "(none: the shipped configuration, the rows of the sections above).", "",
              "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def state_hash(r):
        return (r.get("summary") or {}).get("state_hash")

    def shipped_twin(r):
        """The shipped configuration's run of the same experiment and point."""
        twins = [x for x in results if x["exp"] == r["exp"] and x.get("ablation") is None and
                 x["controller"] == r["controller"] and x["point"] == r["point"]]
        return twins[0] if twins else None

    def identical(r):
        t = shipped_twin(r)
        return r.get("ablation") is not None and t is not None and state_hash(t) is not None and \
            state_hash(t) == state_hash(r)

    def cell(exp, group):
        if not group:
            return "-"
        if exp.get("sweep"):
            kg = [r for r in group if r.get("value") is not None]
            same = sum(1 for r in kg if identical(r))
            return sweep_boundary(kg, exp.get("sweep_unit", "")) + (
                "; " + "; ".join(f"{r['point']}: {short_outcome(r)}" for r in kg if not success(r)) if
                any(not success(r) for r in kg) else "") + (
                f"; identical to the shipped run (same state hash) at {same} of {len(kg)} points" if
                group[0].get("ablation") is not None else "")
        r = group[0]
        return (f"{short_outcome(r)}, carried {fmt(metric(r, 'object_carry_distance_m'), 2)} m, max errors "
                f"{fmt(metric(r, 'max_com_height_error_m'), 3)} m / {fmt(metric(r, 'max_pitch_error_rad'), 3)} rad"
                + ("; identical to the shipped run (same state hash)" if identical(r) else ""))

    variants = [{"id": None, "label": "none"}] + [dict(v, label=v["id"]) for v in abl.get("variants", [])]
    for v in variants:
        row = [v["label"]]
        for e in exps:
            group = ([r for r in results if r["exp"] == e["id"] and r.get("ablation") is None and r["controller"] == ctrl]
                     if v["id"] is None else [r for r in rs if r["exp"] == e["id"] and r["ablation"] == v["id"]])
            row.append(cell(e, group))
        lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


SENSOR_DOCS = {"realistic": "docs/results.md", "ideal": "docs/results_ideal.md"}


def sensors_line(sensors):
    """Which sensor profile the runs had, and where the other one's report is."""
    name = sensors or "realistic"
    other = [f"[{k}]({os.path.basename(v)})" for k, v in SENSOR_DOCS.items() if k != name]
    return (f"Sensors: `{name}` (config/sensors/{name}.yaml; the controller estimates its state from them, "
            f"docs/estimation.md). The same experiments with the other profile: {', '.join(other)}.")


def write_report(plan, results, doc_path, fig_dir, elapsed_s, jobs_n, quick, plots=True, reused=False, sensors=None,
                 engine="local"):
    os.makedirs(fig_dir, exist_ok=True)
    main_runs = [r for r in results if r.get("ablation") is None]
    lines = ["# Results: the paper's experiments in our simulator", "",
             "Written by `make experiments` (tests/experiments/run_experiments.py): it runs the plan as "
             "campaigns (`locoman campaign`, docs/campaigns.md: one per experiment and per ablation, the sweep "
             "points an axis) and writes this from their results.csv and the runs' summary.json and "
             "timeseries.csv; do not edit by hand.", "",
             sensors_line(sensors), "",
             (f"Run: {len(results)} missions ({len(main_runs)} experiment runs, {len(results) - len(main_runs)} "
              f"ablation runs) in {elapsed_s:.0f} s wall time, engine `{engine}` with {jobs_n} runs at a time "
              f"on this machine ({os.cpu_count()} cores){' (quick subset)' if quick else ''}." if not reused else
              f"Run: {len(results)} missions ({len(main_runs)} experiment runs, {len(results) - len(main_runs)} "
              f"ablation runs)" + (f" in {reused['elapsed_s']:.0f} s wall time, engine `{reused.get('engine', 'local')}` "
                                   f"with {reused['jobs']} runs at a time" if isinstance(reused, dict) else "") +
              f"; this report was rewritten from their campaign folders (`--report-only`)."), "",
             "`make test` runs the cheapest of them as a claim test (ctest `experiment_claims_test`: "
             "`run_experiments.py --quick --only E1,E2,E3,E5 --check`, each experiment at its `quick_points`): "
             "each verdict must be the one `config/missions/experiments/plan.yaml` records as `expected`, so a "
             "claim that starts or stops holding fails the test until the plan says so.", "",
             plan.get("intro", "").strip(), "",
             "## Pass criteria (the paper's statements)", ""]
    for exp in plan["experiments"]:
        lines.append(f"- **{exp['id']}** ({exp['title']}): {exp['criterion']}")
    lines += ["", "## Verdicts", "", "| experiment | verdict | not reproduced |", "|---|---|---|"]
    for exp in plan["experiments"]:
        verdict, _, parts = verdict_of(results, exp)
        lines.append(f"| {exp['id']} | {verdict} | {'; '.join(not_held(parts)) or '-'} |")
    lines.append("")
    for exp in plan["experiments"]:
        rs = [r for r in main_runs if r["exp"] == exp["id"]]
        lines += [f"## {exp['id']}: {exp['title']}", "", f"Paper's claim: {exp['claim']}", "",
                  f"Mission: `{exp['mission']}`" + (f", overrides {', '.join('`'+s+'`' for s in exp.get('set', []))}" if exp.get("set") else ""), ""]
        if exp.get("sweep"):
            lines += ["Sweep points: " + "; ".join(f"{p['label']}: " + (", ".join(f"`{s}`" for s in p.get("set", []))
                                                                       or "the mission as shipped")
                                                   for p in exp["sweep"]), ""]
        if not rs:
            lines += ["Not run in this report.", ""]
            continue
        lines += results_table(exp["id"], rs)
        verdict, why, parts = verdict_of(results, exp)
        missed = not_held(parts)
        lines += ["", f"**Verdict: {verdict}**" + (f" (not reproduced: {'; '.join(missed)})" if missed and
                                                   verdict == "partly reproduced" else "") + f". {why}", ""]
        if exp.get("finding"):
            lines += [f"Why, and where the simulator differs from the paper: {exp['finding'].strip()}", ""]
        failed = [r for r in rs if not success(r)]
        for r in failed:
            lines.append(f"- {r['id']} failed: {outcome(r)}")
        if failed:
            lines.append("")
        for path in (plot_experiment(exp, rs, fig_dir) if plots else []):
            rel = os.path.relpath(path, os.path.dirname(doc_path))
            lines += [f"![{exp['id']}]({rel})", ""]
    lines += ablation_section(plan, results)
    with open(doc_path, "w") as f:
        f.write("\n".join(repo_relative(l) for l in lines) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--binary", default=os.path.join(ROOT, "build", "locoman"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "experiments"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "results.md"))
    ap.add_argument("--plan", default=PLAN)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="runs at a time (the campaigns' -j)")
    ap.add_argument("--engine", default="local", choices=["local", "parallel", "slurm"],
                    help="the campaigns' engine (docs/campaigns.md)")
    ap.add_argument("--resume", action="store_true",
                    help="keep the campaigns' complete runs in --out (same build only) instead of starting afresh")
    ap.add_argument("--only", default="")
    ap.add_argument("--sensors", default=None, help="the sensor profile of every run (default: the missions' own)")
    ap.add_argument("--quick", action="store_true", help="only each experiment's quick_points, no ablations")
    ap.add_argument("--check", action="store_true", help="fail unless every verdict is plan.yaml's expected one")
    ap.add_argument("--no-plots", action="store_true", help="write the report without plots")
    ap.add_argument("--report-only", action="store_true",
                    help="run nothing: write the report from the run folders in --out (each must hold the same run)")
    args = ap.parse_args()
    plan = load_plan(args.plan)
    only = {s.strip() for s in args.only.split(",") if s.strip()}
    jobs = expand(plan, only, args.quick)
    t0 = time.monotonic()
    results = run_campaigns(plan, jobs, args)
    order = {j["id"]: i for i, j in enumerate(jobs)}
    results.sort(key=lambda r: order[r["id"]])
    elapsed = time.monotonic() - t0
    os.makedirs(os.path.dirname(os.path.abspath(args.doc)), exist_ok=True)
    # The whole run's wall time, for a report rewritten later from the same folders (--report-only).
    timing = os.path.join(args.out, "experiments_run.json")
    reused = args.report_only
    if not args.report_only and os.path.isdir(args.out):
        with open(timing, "w") as f:
            json.dump({"runs": len(results), "elapsed_s": elapsed, "jobs": args.jobs, "engine": args.engine}, f)
    elif args.report_only and os.path.exists(timing):
        with open(timing) as f:
            ran = json.load(f)
        reused = ran if ran.get("runs") == len(results) else True
    # The plots beside the report, in a folder named for it (docs/results.md -> docs/results/).
    write_report(plan, results, args.doc, os.path.splitext(args.doc)[0], elapsed,
                 args.jobs, args.quick, plots=not args.no_plots, reused=reused, sensors=args.sensors,
                 engine=args.engine)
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
