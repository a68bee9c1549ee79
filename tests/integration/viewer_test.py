#!/usr/bin/env python3
"""The viewer page of short runs, rendered in headless Chromium (run by ctest).

usage: viewer_test.py LOCOMAN_BINARY WORK_DIR [--docs DIR]

1. runs two short missions, the default one (stand, walk to a box, grasp,
   lift, carry, place) and the first 6 s of the door mission (walk up to the
   door), and writes their pages with `locoman view`;
2. opens each page from a file URL in headless Chromium at slider positions
   set by the URL hash (#t=...), takes a screenshot (--screenshot) and reads
   the page's status line (--dump-dom): ready, renderer, plots drawn, JS
   errors, requests blocked by the page's Content-Security-Policy
   (default-src 'none') and resources loaded;
3. checks in the screenshots that the 3D view region is not blank (many
   colours, much of it unlike the background), that it differs between the
   two slider positions, and that the plot area drew;
4. plays the mission page (#t=0.5&play=1) and checks that the slider moved on;
   renders the page once more without WebGL (--disable-3d-apis): the
   canvas-2D fallback must draw the 3D view;
5. checks that the checks can fail: a copy of the page that throws, and one
   that requests a network resource, must be reported.
With --docs DIR the screenshots are also written there (docs/viewer/).
"""

import html
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

WINDOW = (1400, 1200)
CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic",
    "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-dev-shm-usage", "--hide-scrollbars", "--virtual-time-budget=3000", "--window-size=%d,%d" % WINDOW,
]
failures = []
passes = []


def check(condition, message):
    print(("ok    " if condition else "FAIL  ") + message)
    (passes if condition else failures).append(message)


def run(cmd, ok_codes=(0,), **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=300, **kw)
    if r.returncode not in ok_codes:
        sys.stderr.write(r.stdout.decode(errors="replace") + r.stderr.decode(errors="replace"))
        raise SystemExit("command failed (%d): %s" % (r.returncode, " ".join(cmd)))
    return r.stdout.decode(errors="replace")


def chromium_binary():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    raise SystemExit("chromium not found: install the Debian package chromium (make deps)")


def chromium(page, hash_, extra):
    profile = tempfile.mkdtemp(prefix="locoman-viewer-chromium-")
    try:
        cmd = [chromium_binary()] + CHROMIUM_FLAGS + ["--user-data-dir=" + profile] + extra + ["file://%s#%s" % (page, hash_)]
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=120)
        return r.stdout.decode(errors="replace")
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def page_status(page, hash_, extra=()):
    dom = chromium(page, hash_, ["--dump-dom"] + list(extra))
    m = re.search(r'<pre id="status">LOCOMAN_STATUS (.*?)</pre>', dom, re.S)
    if not m:
        return None
    return json.loads(html.unescape(m.group(1)))


def screenshot(page, hash_, png, extra=()):
    if os.path.exists(png):
        os.remove(png)
    chromium(page, hash_, ["--screenshot=" + png] + list(extra))
    if not os.path.exists(png):
        raise SystemExit("chromium wrote no screenshot for %s#%s" % (page, hash_))
    return read_png(png)


def read_png(path):
    """Decodes an 8-bit RGB/RGBA PNG into (width, height, rows of (r, g, b) tuples)."""
    d = open(path, "rb").read()
    if d[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(path + " is not a PNG")
    i, idat = 8, b""
    while i < len(d):
        n, t = struct.unpack(">I4s", d[i:i + 8])
        c = d[i + 8:i + 8 + n]
        i += 12 + n
        if t == b"IHDR":
            w, h, depth, ctype = struct.unpack(">IIBB", c[:10])
        elif t == b"IDAT":
            idat += c
    if depth != 8 or ctype not in (2, 6):
        raise SystemExit("%s: unsupported PNG (depth %d, colour type %d)" % (path, depth, ctype))
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    prev, rows, o = bytearray(stride), [], 0
    for _ in range(h):
        f, line = raw[o], bytearray(raw[o + 1:o + 1 + stride])
        o += 1 + stride
        if f == 1:
            for x in range(bpp, stride):
                line[x] = (line[x] + line[x - bpp]) & 255
        elif f == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif f == 3:
            for x in range(stride):
                line[x] = (line[x] + (((line[x - bpp] if x >= bpp else 0) + prev[x]) >> 1)) & 255
        elif f == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                b, c = prev[x], (prev[x - bpp] if x >= bpp else 0)
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else (b if pb <= pc else c))) & 255
        rows.append(line)
        prev = line
    return w, h, [[tuple(r[x * bpp:x * bpp + 3]) for x in range(w)] for r in rows]


def region(img, rect):
    w, h, rows = img
    x0, y0 = max(0, rect["x"]), max(0, rect["y"])
    x1, y1 = min(w, rect["x"] + rect["w"]), min(h, rect["y"] + rect["h"])
    return [row[x0:x1] for row in rows[y0:y1]]


def colours(pixels):
    return len({p for row in pixels for p in row})


def most_common_share(pixels):
    counts = {}
    for row in pixels:
        for p in row:
            counts[p] = counts.get(p, 0) + 1
    total = sum(counts.values())
    return max(counts.values()) / total if total else 1.0


def differing_share(a, b):
    n = diff = 0
    for ra, rb in zip(a, b):
        for pa, pb in zip(ra, rb):
            n += 1
            if sum(abs(x - y) for x, y in zip(pa, pb)) > 24:
                diff += 1
    return diff / n if n else 0.0


def check_status(st, label, t):
    check(st is not None, label + ": the page wrote its status line")
    if st is None:
        return
    check(st["ready"], label + ": page ready")
    check(st["errors"] == [], label + ": no JavaScript error (%s)" % st["errors"])
    check(st["blocked"] == [], label + ": no request blocked by the CSP (%s)" % st["blocked"])
    check(st["resources"] == 0, label + ": no resource loaded (%s)" % st["resources"])
    check(st["renderer"] in ("webgl", "canvas2d"), label + ": 3D renderer " + str(st["renderer"]))
    check(st["plots"] >= 6 and st["plots_drawn"] == st["plots"],
          label + ": %s of %s plots drew" % (st["plots_drawn"], st["plots"]))
    check(abs(st["t"] - t) <= 0.011, label + ": slider at t = %s (asked %s)" % (st["t"], t))
    check(st["view_colours"] is not None and st["view_colours"] >= 8,
          label + ": page-side check, %s colours in the 3D view" % st["view_colours"])


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    locoman, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    docs = os.path.abspath(sys.argv[sys.argv.index("--docs") + 1]) if "--docs" in sys.argv else None
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    walk, door = os.path.join(work, "mission"), os.path.join(work, "door")
    run([locoman, "run", "config/missions/default.yaml", "--out", walk])
    # The door mission's first 6 s: it is at the door by then (a run cut short exits 1).
    run([locoman, "run", "config/missions/open_door.yaml", "--max-seconds", "6", "--out", door], ok_codes=(0, 1))
    for d in (walk, door):
        out = run([locoman, "view", d])
        check(os.path.exists(os.path.join(d, "view.html")), "locoman view wrote %s/view.html (%s)" % (d, out.strip()))
    page = os.path.join(walk, "view.html")
    text = open(page, encoding="utf-8").read()
    check(re.search(r"<script[^>]+src=|<link[^>]+href=|https?://[a-z]", text[:4096]) is None,
          "the page head references no external file")

    shots = {}
    for t, phase in ((2.5, "approach"), (8.5, "carry")):
        st = page_status(page, "t=%s" % t)
        check_status(st, "mission #t=%s" % t, t)
        check(st is not None and st["phase"] == phase, "mission #t=%s: in phase %s (%s)" % (t, phase, st and st["phase"]))
        check(st is not None and st["phase_bands"] >= 8, "mission #t=%s: %s phase bands in the plots" % (t, st and st["phase_bands"]))
        png = os.path.join(work, "mission_t%s.png" % t)
        img = screenshot(page, "t=%s" % t, png)
        view = region(img, st["view_rect"])
        check(colours(view) >= 20, "mission #t=%s: screenshot 3D view has %d colours" % (t, colours(view)))
        check(most_common_share(view) < 0.9,
              "mission #t=%s: screenshot 3D view is not one flat colour (top colour %.2f)" % (t, most_common_share(view)))
        plots = [row for row in img[2][st["view_rect"]["y"] + st["view_rect"]["h"] + 40:]]
        check(colours(plots) >= 20, "mission #t=%s: screenshot plot area has %d colours" % (t, colours(plots)))
        shots[t] = (png, view, st)
    share = differing_share(shots[2.5][1], shots[8.5][1])
    check(share > 0.005, "3D view differs between t=2.5 and t=8.5 (%.1f %% of pixels)" % (100 * share))

    door_page = os.path.join(door, "view.html")
    st = page_status(door_page, "t=4.0&view=behind")
    check_status(st, "door #t=4.0", 4.0)
    door_png = os.path.join(work, "door_t4.0.png")
    img = screenshot(door_page, "t=4.0&view=behind", door_png)
    view = region(img, st["view_rect"])
    check(colours(view) >= 20 and most_common_share(view) < 0.9, "door #t=4.0: screenshot 3D view is not blank")

    # Playback: #play=1 starts playing at 1x; after the virtual-time budget the slider has moved on.
    st = page_status(page, "t=0.5&play=1")
    if st is not None and st["errors"] == [] and st["t"] < 1.0:
        # On a loaded machine (the sanitizer build beside it) Chromium can spend the whole
        # virtual-time budget loading the page before its first animation frame: once more, longer.
        print("note  playback stayed at t=%s within 3 s of virtual time; again with 10 s" % st["t"])
        st = page_status(page, "t=0.5&play=1", ["--virtual-time-budget=10000"])
    check(st is not None and st["errors"] == [] and st["t"] >= 1.0,
          "playback from t=0.5 advanced to t=%s" % (st and st["t"]))

    # Without WebGL the page falls back to its canvas-2D renderer, never a blank view.
    no_gl = ["--disable-3d-apis"]
    st = page_status(page, "t=2.5", no_gl)
    check_status(st, "mission without WebGL #t=2.5", 2.5)
    check(st is not None and st["renderer"] == "canvas2d", "without WebGL the renderer is canvas2d")
    img = screenshot(page, "t=2.5", os.path.join(work, "mission_nogl_t2.5.png"), no_gl)
    view = region(img, st["view_rect"])
    check(colours(view) >= 8 and most_common_share(view) < 0.95,
          "without WebGL: screenshot 3D view is not blank (%d colours, top colour %.2f)" % (colours(view), most_common_share(view)))

    # The detectors must be able to fail.
    bad = os.path.join(work, "bad_error.html")
    open(bad, "w", encoding="utf-8").write(text.replace("</body>", "<script>nosuchfunction();</script></body>"))
    st = page_status(bad, "t=1")
    check(st is not None and len(st["errors"]) > 0, "a page that throws is reported (%s)" % (st and st["errors"]))
    bad = os.path.join(work, "bad_fetch.html")
    open(bad, "w", encoding="utf-8").write(text.replace(
        "</body>", "<img src=\"http://127.0.0.1:9/locoman-viewer-test.png\"></body>"))
    st = page_status(bad, "t=1")
    check(st is not None and len(st["blocked"]) > 0, "a page that requests a network resource is reported (%s)" %
          (st and st["blocked"]))

    if docs:
        os.makedirs(docs, exist_ok=True)
        shutil.copy(shots[8.5][0], os.path.join(docs, "mission_default.png"))
        print("screenshots written to " + docs)
    print("%d passed, %d failed" % (len(passes), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
