"""The plots of a campaign's report.md (docs/campaigns.md), run by `locoman campaign`
(embedded in the program): python3 plots.py SPEC_JSON, SPEC naming results.csv, the
controllers, the axes and the PNG file each plot is written to. Debian: python3-matplotlib.

- plot_axisK.png: success rate per controller along axis K, with the 95 % Wilson
  score interval (a random axis: 5 bins of equal width between its extreme draws);
- plot_heatmap.png: success rate over the first two axes, one panel per controller;
- plot_failures.png: the failure classes, runs per controller.
"""

import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

Z95 = 1.959963984540054
BINS = 5


def wilson(k, n):
    if n == 0:
        return 0.0, 1.0
    p = k / n
    d = 1 + Z95 * Z95 / n
    centre = (p + Z95 * Z95 / (2 * n)) / d
    half = Z95 / d * math.sqrt(p * (1 - p) / n + Z95 * Z95 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def levels_of(rows, axis, binned):
    """(labels, key of a row) for an axis: its values, or bins of a random axis."""
    values = [r[axis] for r in rows]
    if binned:
        nums = [as_number(v) for v in values]
        lo, hi = min(nums), max(nums)
        width = (hi - lo) / BINS or 1.0
        labels = [f"{lo + b * width:.3g}..{lo + (b + 1) * width:.3g}" for b in range(BINS)]
        return labels, lambda r: labels[min(BINS - 1, int((as_number(r[axis]) - lo) / width))]
    seen = list(dict.fromkeys(values))
    if all(as_number(v) is not None for v in seen):
        seen.sort(key=as_number)
    return seen, lambda r: r[axis]


def rate(rows):
    k = sum(1 for r in rows if r["success"] == "1")
    return k, len(rows)


def axis_plot(rows, spec, axis, path):
    labels, key = levels_of(rows, axis["name"], axis["random"])
    fig, ax = plt.subplots(figsize=(7, 4))
    xs = list(range(len(labels)))
    n_ctl = len(spec["controllers"])
    for i, ctl in enumerate(spec["controllers"]):
        ys, lo, hi = [], [], []
        for lab in labels:
            k, n = rate([r for r in rows if r["controller"] == ctl and key(r) == lab])
            p = k / n if n else float("nan")
            a, b = wilson(k, n)
            ys.append(p)
            # max(0, ...): the interval's ends are rounded, p - a may be -1e-17 at p = 0.
            lo.append(max(0.0, p - a) if n else 0)
            hi.append(max(0.0, b - p) if n else 0)
        offset = (i - (n_ctl - 1) / 2) * 0.08
        ax.errorbar([x + offset for x in xs], ys, yerr=[lo, hi], marker="o", capsize=3, label=ctl)
    ax.set_xticks(xs)
    ax.set_xticklabels(labels, rotation=30 if len(labels) > 6 else 0)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel(axis["name"])
    ax.set_ylabel("success rate (95 % Wilson interval)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=90)
    plt.close(fig)


def heatmap(rows, spec, path):
    ax_x, ax_y = spec["axes"][0], spec["axes"][1]
    lx, kx = levels_of(rows, ax_x["name"], ax_x["random"])
    ly, ky = levels_of(rows, ax_y["name"], ax_y["random"])
    ctls = spec["controllers"]
    fig, axes = plt.subplots(1, len(ctls), figsize=(4.5 * len(ctls), 4), squeeze=False)
    for panel, ctl in zip(axes[0], ctls):
        grid = []
        for yl in ly:
            row = []
            for xl in lx:
                k, n = rate([r for r in rows if r["controller"] == ctl and kx(r) == xl and ky(r) == yl])
                row.append(k / n if n else float("nan"))
            grid.append(row)
        im = panel.imshow(grid, origin="lower", vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
        panel.set_xticks(range(len(lx)))
        panel.set_xticklabels(lx, rotation=45, fontsize=7)
        panel.set_yticks(range(len(ly)))
        panel.set_yticklabels(ly, fontsize=7)
        panel.set_xlabel(ax_x["name"])
        panel.set_ylabel(ax_y["name"])
        panel.set_title(ctl)
    fig.colorbar(im, ax=axes[0].tolist(), label="success rate")
    fig.savefig(path, format="png", dpi=90)
    plt.close(fig)


def failures(rows, spec, path):
    failed = [r for r in rows if r["success"] != "1"]
    classes = sorted({r["failure_class"] for r in failed}, key=lambda c: -sum(1 for r in failed if r["failure_class"] == c))
    fig, ax = plt.subplots(figsize=(8, 1.2 + 0.45 * max(1, len(classes))))
    left = [0] * len(classes)
    for ctl in spec["controllers"]:
        counts = [sum(1 for r in failed if r["controller"] == ctl and r["failure_class"] == c) for c in classes]
        ax.barh(range(len(classes)), counts, left=left, label=ctl)
        left = [a + b for a, b in zip(left, counts)]
    ax.set_yticks(range(len(classes)))
    ax.set_yticklabels([c if len(c) < 70 else c[:67] + "..." for c in classes], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("failed runs")
    ax.set_title("failure classes" if classes else "no failed run")
    if classes:
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, format="png", dpi=90)
    plt.close(fig)


def main():
    spec = json.loads(sys.argv[1])
    with open(spec["csv"], newline="") as f:
        rows = list(csv.DictReader(f))
    out = spec["outputs"]
    for i, axis in enumerate(spec["axes"]):
        axis_plot(rows, spec, axis, out[f"plot_axis{i}.png"])
    if len(spec["axes"]) >= 2:
        heatmap(rows, spec, out["plot_heatmap.png"])
    failures(rows, spec, out["plot_failures.png"])


if __name__ == "__main__":
    main()
