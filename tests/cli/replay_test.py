#!/usr/bin/env python3
"""umv eval --record and umv replay end to end: a shipped MiniHop policy's episode is recorded,
replayed as a page that headless Chromium opens with the network off (the scene draws, the
robot's pixels move between two slider positions, no script error, no request), as SVG views,
overlaid with a second recording; broken recordings end with exit 2, a clear message and
nothing written.

Usage: replay_test.py UMV_BINARY   (from the project root)
"""
import json, os, re, subprocess, sys, tempfile
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from headless import CHROMIUM, dump_dom, screenshot  # noqa: E402

UMV = sys.argv[1]
BLUE = np.array([0x1f, 0x77, 0xb4])  # the first trial's colour


def run(*args, expect=0):
    p = subprocess.run([UMV, *args], capture_output=True, text=True, timeout=600)
    if p.returncode != expect:
        sys.exit(f"FAIL: umv {' '.join(args)} exited {p.returncode} (expected {expect}):\n{p.stdout}\n{p.stderr}")
    return p


def status(html_path, fragment):
    dom = dump_dom("file://" + html_path + fragment)
    m = re.search(r'<div id="status" data-state="(\w+)"(?: data-requests="(\d+)")?>([^<]*)', dom)
    if not m:
        sys.exit("FAIL: the page has no status element:\n" + dom[-2000:])
    return m.group(1), m.group(2), m.group(3)


def robot_pixels(img):
    """Pixels shaded like the first trial's colour (its frame and fork), in the 3D view
    (below the control bar, left of nothing else)."""
    view = img[70:, :, :].astype(np.int32)
    # lit surfaces scale the colour: compare the direction of (r, g, b), not its size
    norm = np.linalg.norm(view, axis=2, keepdims=True) + 1e-9
    ref = BLUE / np.linalg.norm(BLUE)
    close = (view / norm * ref).sum(axis=2) > 0.985
    bright = view.sum(axis=2) > 120
    ys, xs = np.nonzero(close & bright)
    return ys + 70, xs


def main():
    if CHROMIUM is None:
        sys.exit("FAIL: chromium is not installed (scripts/setup.sh installs it)")
    with tempfile.TemporaryDirectory() as tmp:
        rec = os.path.join(tmp, "minihop.jsonl")
        run("eval", "--policy", "policies/minihop/policy.bin", "--episodes", "1", "--seed", "78",
            "--threads", "1", "--record", rec)
        lines = [json.loads(l) for l in open(rec)]
        assert lines[0]["type"] == "header" and lines[0]["version"] == 1, lines[0]
        assert lines[-1] == {"type": "end", "episodes": 1}, lines[-1]
        trig = [l for l in lines if l.get("event") == "triggered"]
        assert len(trig) == 3, f"3 stunts per episode, recorded {len(trig)}"
        t_trigger = trig[0]["t"]

        page, side, top = (os.path.join(tmp, n) for n in ("replay.html", "side.svg", "top.svg"))
        run("replay", rec, "--out", page, "--side", side, "--top", top)
        html = open(page).read()
        assert "@UMV_" not in html, "a template marker was left in the page"
        assert re.search(r"<script[^>]+src=", html) is None, "the page loads a script from elsewhere"

        # the page loads with the network off, draws, and reports no error and no request
        state, requests, text = status(page, f"#t={t_trigger}&paused=1")
        assert state == "ready", f"page status {state}: {text}"
        assert requests == "0", f"the page made {requests} network requests"
        assert "1 trial(s)" in text, text

        # the scene is drawn and the robot moves between two slider positions (fixed camera)
        frag = "#paused=1&paths=0&az=-1.2&el=0.35&dist=5&t="
        a = screenshot("file://" + page + frag + str(t_trigger), os.path.join(tmp, "a.png"), 900, 600)
        b = screenshot("file://" + page + frag + str(t_trigger + 0.6), os.path.join(tmp, "b.png"), 900, 600)
        colours = len({tuple(p) for p in a[70:].reshape(-1, 3)[::7]})
        assert colours > 50, f"the 3D view looks blank ({colours} colours)"
        ya, xa = robot_pixels(a)
        yb, xb = robot_pixels(b)
        assert len(ya) > 200 and len(yb) > 200, f"robot pixels: {len(ya)}, {len(yb)}"
        shift = np.hypot(xb.mean() - xa.mean(), yb.mean() - ya.mean())
        assert shift > 10, f"the robot moved {shift:.1f} px between the two slider positions"
        print(f"robot: {len(ya)} / {len(yb)} px, moved {shift:.1f} px in 0.6 s")

        # the SVG views: one polyline per attempt over the guideline
        for svg in (side, top):
            s = open(svg).read()
            assert s.startswith("<svg") and s.count("<polyline") >= 1 + 3, svg

        # overlay: a second recording, every attempt in its trigger frame
        rec2 = os.path.join(tmp, "minihop2.jsonl")
        run("eval", "--policy", "policies/minihop/policy.bin", "--episodes", "1", "--seed", "78",
            "--threads", "1", "--record", rec2)
        over = os.path.join(tmp, "overlay.html")
        run("replay", rec, rec2, "--align", "--out", over)
        trials2 = sum(1 for l in map(json.loads, open(rec2)) if l.get("event") == "triggered")
        assert trials2 >= 1, "the second recording has no stunt"
        state, requests, text = status(over, "#t=0.3&paused=1")
        assert state == "ready" and f"{3 + trials2} trial(s)" in text, f"{state}: {text}"

        # broken recordings: exit 2, a message naming the file and the problem, nothing written
        open(page, "w").write("keep me")
        whole = open(rec).read()
        cut = os.path.join(tmp, "cut.jsonl")
        open(cut, "w").write(whole[: len(whole) // 2])
        p = run("replay", cut, "--out", page, expect=2)
        assert cut in p.stderr and "truncated" in p.stderr, p.stderr
        old = os.path.join(tmp, "v9.jsonl")
        open(old, "w").write(whole.replace('"version":1', '"version":9', 1))
        p = run("replay", old, "--out", page, expect=2)
        assert "version 9" in p.stderr and old in p.stderr, p.stderr
        p = run("replay", rec, "--episodes", "5", "--out", page, expect=2)
        assert "no episode 5" in p.stderr, p.stderr
        assert open(page).read() == "keep me", "a failed replay touched the output"
    print("umv replay: OK")


if __name__ == "__main__":
    main()
