#!/usr/bin/env python3
"""Every test of the folder test programs (unit_tests, integration_tests) is run
by exactly one ctest entry, and every entry selects at least one test.
CMakeLists.txt gives each test file a ctest entry that filters its folder's program by the file's suites; a test written so that
the suite scan misses it (a macro wrapping TEST, say) would silently never run.
Usage: check-test-filters.py BUILD_DIR"""
import json
import os
import subprocess
import sys


def list_tests(program, gtest_filter=None):
    cmd = [program, "--gtest_list_tests"]
    if gtest_filter is not None:
        cmd.append(gtest_filter)
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    names, suite = [], None
    for line in out.splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            suite = line.split("#")[0].strip()
        else:
            names.append(suite + line.split("#")[0].strip())
    return names


def main():
    build = sys.argv[1]
    shown = subprocess.run(["ctest", "--show-only=json-v1"], cwd=build, check=True,
                           capture_output=True, text=True).stdout
    runs = {}  # test name -> ctest entries that run it
    programs = set()
    for t in json.loads(shown)["tests"]:
        cmd = t.get("command", [])
        if not cmd or os.path.basename(cmd[0]) not in ("unit_tests", "integration_tests"):
            continue
        programs.add(cmd[0])
        filters = [a for a in cmd[1:] if a.startswith("--gtest_filter=")]
        if not filters:
            print(f"ctest entry {t['name']} runs {cmd[0]} without a filter")
            return 1
        selected = list_tests(cmd[0], filters[0])
        if not selected:
            # A filter that selects nothing passes silently under gtest.
            print(f"ctest entry {t['name']} selects no test of {os.path.basename(cmd[0])} ({filters[0]})")
            return 1
        for name in selected:
            runs.setdefault(name, []).append(t["name"])
    if not programs:
        print("no ctest entry runs unit_tests or integration_tests")
        return 1
    bad = 0
    for program in sorted(programs):
        for name in list_tests(program):
            entries = runs.get(name, [])
            if len(entries) != 1:
                print(f"{os.path.basename(program)}: {name} is run by {len(entries)} ctest entries {entries}")
                bad += 1
    total = sum(len(list_tests(p)) for p in programs)
    print(f"{total} tests in {len(programs)} programs, each run by one ctest entry" if not bad else
          f"{bad} tests not run exactly once")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
