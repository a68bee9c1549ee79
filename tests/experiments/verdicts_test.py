#!/usr/bin/python3
"""The experiment verdicts of run_experiments.py on hand-built run results (no runs): each criterion of
plan.yaml as the paper states it decides reproduced / partly reproduced / not reproduced, and the report is
written from summaries with fields the generator does not know. ctest `experiment_verdicts_test`."""

import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import run_experiments as rx  # noqa: E402

PLAN = rx.load_plan(rx.PLAN)
EXP = {e["id"]: e for e in PLAN["experiments"]}


def run(exp, controller, point=None, value=None, ok=True, ablation=None, status=None, reason="", **metrics):
    summary = {"success": ok, "status": status or ("succeeded" if ok else "failed"), "reason": reason,
               "metrics": dict(metrics), "phases": [], "ticks": 1000, "sim_time_s": 1.0,
               "a_field_added_later": {"nested": [1, 2]}}
    return {"exp": exp, "controller": controller, "point": point, "value": value, "ablation": ablation,
            "mission": EXP[exp]["mission"], "set": [], "id": f"{exp}-{controller}-{point}", "exit": 0 if ok else 1,
            "out": "/nonexistent", "log": "", "summary": summary, "wall_s": 1.0}


def e2(baseline_ok_up_to, locomanip_ok_up_to):
    rs = []
    for kg in range(1, 11):
        rs.append(run("E2", "locomanip", f"{kg}kg", kg, ok=kg <= locomanip_ok_up_to))
        rs.append(run("E2", "baseline", f"{kg}kg", kg, ok=kg <= baseline_ok_up_to))
    return rs


def e3(ff_mid_ok, ff_mid_pitch, ff_fast_ok=False):
    rs = [run("E3", "locomanip", p, v, max_com_height_error_m=0.01, max_pitch_error_rad=0.05)
          for p, v in (("2s", 2.0), ("0.5s", 0.5), ("0.25s", 0.25))]
    rs.append(run("E3", "fixed_force", "2s", 2.0, max_com_height_error_m=0.01, max_pitch_error_rad=0.05))
    rs.append(run("E3", "fixed_force", "0.5s", 0.5, ok=ff_mid_ok, max_com_height_error_m=0.012,
                  max_pitch_error_rad=ff_mid_pitch))
    rs.append(run("E3", "fixed_force", "0.25s", 0.25, ok=ff_fast_ok, max_com_height_error_m=0.3,
                  max_pitch_error_rad=0.8))
    return rs


class Verdicts(unittest.TestCase):
    def test_e2_needs_both_boundaries_of_the_paper(self):
        self.assertEqual(rx.verdict_e2(e2(5, 8), EXP["E2"])[0], "reproduced")
        verdict, text, parts = rx.verdict_e2(e2(4, 8), EXP["E2"])
        self.assertEqual(verdict, "partly reproduced")
        self.assertEqual(rx.not_held(parts), ["the baseline lifts and carries every payload up to 5 kg"])
        self.assertIn("baseline succeeds up to 4 kg, fails from 5 kg", text)
        self.assertIn("mass step 1 kg", text)
        # Failing everywhere above 5 kg is half of the claim: a baseline that carries 6 kg does not reproduce it.
        self.assertEqual(rx.not_held(rx.verdict_e2(e2(6, 8), EXP["E2"])[2]),
                         ["the baseline fails at every payload above 5 kg"])
        self.assertEqual(rx.not_held(rx.verdict_e2(e2(7, 4), EXP["E2"])[2]),
                         ["the baseline fails at every payload above 5 kg",
                          "locomanip lifts and carries 8 kg (and every lighter payload)"])
        inverted = [dict(r, summary=dict(r["summary"], success=not rx.success(r)), exit=0) if r["controller"] == "baseline"
                    else r for r in e2(5, 0)]
        self.assertEqual(rx.verdict_e2(inverted, EXP["E2"])[0], "not reproduced")

    def test_e2_quick_subset_judges_only_what_its_points_decide(self):
        rs = [r for r in e2(5, 8) if r["point"] in ("5kg", "6kg", "8kg")]
        self.assertEqual(rx.verdict_e2(rs, EXP["E2"])[0], "reproduced")
        rs = [r for r in e2(5, 8) if r["point"] == "8kg"]
        verdict, text, parts = rx.verdict_e2(rs, EXP["E2"])
        self.assertEqual(verdict, "reproduced")
        self.assertIn("not run in this subset", text)

    def test_e3_degrades_means_completes_with_the_larger_error(self):
        self.assertEqual(rx.verdict_e3(e3(True, 0.11), EXP["E3"])[0], "reproduced")
        # Completes but tracks as well as the planner: no degradation.
        self.assertEqual(rx.not_held(rx.verdict_e3(e3(True, 0.06), EXP["E3"])[2])[0][:40],
                         "with the fixed force the 0.5s lift degra")
        # Falls at 0.5 s: more than the paper's degradation, so that part is not reproduced.
        verdict, _, parts = rx.verdict_e3(e3(False, 0.8), EXP["E3"])
        self.assertEqual(verdict, "partly reproduced")
        self.assertEqual(len(rx.not_held(parts)), 1)
        # The fixed force that survives 0.25 s does not reproduce the failure.
        self.assertIn("with the fixed force the 0.25s lift fails", rx.not_held(rx.verdict_e3(e3(True, 0.11, True),
                                                                                           EXP["E3"])[2]))

    def test_judge(self):
        self.assertEqual(rx.judge([("a", None, "")])[0], "not run")
        self.assertEqual(rx.judge([("a", True, ""), ("b", None, "")])[0], "reproduced")
        self.assertEqual(rx.judge([("a", True, ""), ("b", False, "")])[0], "partly reproduced")
        self.assertEqual(rx.judge([("a", False, "")])[0], "not reproduced")

    def test_e5_needs_no_frame_contact_at_the_shipped_door(self):
        ok = run("E5", "locomanip", "1.0x", 1.0, door_max_angle_rad=1.08, door_frame_contact_ticks=0)
        self.assertEqual(rx.verdict_e5([ok], EXP["E5"])[0], "reproduced")
        touched = run("E5", "locomanip", "1.0x", 1.0, door_max_angle_rad=1.08, door_frame_contact_ticks=3)
        self.assertEqual(rx.verdict_e5([touched], EXP["E5"])[0], "partly reproduced")
        # The harder doors' frame contacts are judged too (collision-free at 1.0x, 1.5x, 2.0x) ...
        harder = run("E5", "locomanip", "1.5x", 1.5, door_max_angle_rad=1.08, door_frame_contact_ticks=300)
        verdict, text, _ = rx.verdict_e5([ok, harder], EXP["E5"])
        self.assertEqual(verdict, "partly reproduced")
        self.assertIn("at 1.5x (0 robot-frame contact ticks): NO (300 ticks)", text)
        self.assertIn("locomanip 1.5x: 61.9 deg, 300 frame-contact ticks", text)
        clean = [ok] + [run("E5", "locomanip", p, v, door_max_angle_rad=0.9, door_frame_contact_ticks=0)
                        for p, v in (("1.5x", 1.5), ("2.0x", 2.0))]
        self.assertEqual(rx.verdict_e5(clean, EXP["E5"])[0], "reproduced")  # ... their success is reported

    def test_report_from_summaries_with_unknown_fields_and_no_timeseries(self):
        results = e2(5, 8) + e3(False, 0.8) + [run("E6", "locomanip", object_carry_distance_m=3.5)]
        results.append(dict(run("E6", "locomanip", ablation="foothold_shift", ok=False,
                                reason=f"phase 3 'carry' (carry) failed at t=3 s: {rx.ROOT}/x.yaml"),
                            id="E6-locomanip-no_foothold_shift"))
        with tempfile.TemporaryDirectory() as d:
            doc = os.path.join(d, "results.md")
            rx.write_report(PLAN, results, doc, os.path.join(d, "results"), 1.0, 1, False, plots=False)
            with open(doc) as f:
                text = f.read()
        self.assertIn("| E2 | reproduced | - |", text)
        self.assertIn("| E3 | partly reproduced |", text)
        self.assertIn("| foothold_shift | - | phase 3 'carry' (carry) failed", text)
        self.assertNotIn(rx.ROOT, text)  # repository-relative paths only


if __name__ == "__main__":
    unittest.main()
