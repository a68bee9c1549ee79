#!/usr/bin/env python3
"""The worst ticks of a mission, without the machine's load: the per-tick minimum
of the controller's CPU time over several runs of tests/bench/mission_bench.cpp
with LOCOMAN_BENCH_TICKS=<file> (the controller is deterministic: every run does
the same work in the same tick, so the minimum over runs drops the time a loaded
host took away from the thread).

  usage: worst_tick.py TICKS_FILE... [--top N]
"""
import sys


def main(argv):
    top = 15
    files = []
    i = 0
    while i < len(argv):
        if argv[i] == "--top":
            top = int(argv[i + 1])
            i += 2
        else:
            files.append(argv[i])
            i += 1
    if not files:
        print(__doc__.strip())
        return 2
    best = {}
    info = {}
    for path in files:
        with open(path) as f:
            for line in f:
                fields = line.split()
                tick, cpu = int(fields[0]), float(fields[1])
                best[tick] = min(best.get(tick, cpu), cpu)
                info[tick] = fields[3:]
    ticks = sorted(best, key=lambda t: -best[t])
    values = sorted(best.values())
    print(f"{len(files)} runs, {len(best)} ticks; per-tick minimum CPU: p50 {values[len(values) // 2]:.1f} us, "
          f"p99 {values[int(0.99 * (len(values) - 1))]:.1f} us, max {values[-1]:.1f} us")
    print("tick      min_cpu_us  phase sub busy slices solves")
    for t in ticks[:top]:
        print(f"{t:6d} {best[t]:12.1f}  " + " ".join(f"{x:>5}" for x in info[t]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
