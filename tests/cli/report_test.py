#!/usr/bin/env python3
"""umv report end to end: a real shipped LineRides policy and a freshly trained (tiny)
WASABI-style baseline on MiniHop, evaluated with the same seeds; checks the JSON and CSV
numbers, then renders the HTML page and every figure in headless Chromium and checks that
each figure has drawn content (not blank).

Usage: report_test.py UMV_BINARY   (from the project root)
"""
import json, os, shutil, subprocess, sys, tempfile, re
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from headless import CHROMIUM, screenshot  # noqa: E402

UMV = sys.argv[1]
PALETTE = [(0x1f, 0x77, 0xb4), (0xd6, 0x27, 0x28)]  # the report's first two series colours


def run(*args, expect=0):
    p = subprocess.run([UMV, *args], capture_output=True, text=True, timeout=600)
    if p.returncode != expect:
        sys.exit(f"FAIL: umv {' '.join(args)} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    return p


def main():
    if CHROMIUM is None:
        sys.exit("FAIL: chromium is not installed (scripts/setup.sh installs it)")
    tmp = tempfile.mkdtemp(prefix="umv_report_test_")
    try:
        base = os.path.join(tmp, "wasabi")
        run("train", "--stunt", "stunts/minihop.yaml", "--baseline", "wasabi", "--interval", "0.07",
            "--out", base, "--iterations", "3", "--envs", "32", "--threads", "1")
        out = os.path.join(tmp, "report")
        p = run("report", "--stunt", "stunts/minihop.yaml", "--policies", "policies/minihop/policy.bin",
                os.path.join(base, "policy.bin"), "--episodes", "4", "--threads", "2", "--out", out)
        # the same evaluation through umv eval gives the same numbers (same seeds)
        ev = os.path.join(tmp, "eval.json")
        run("eval", "--policy", "policies/minihop/policy.bin", "--episodes", "4", "--json", ev)
        rep = json.load(open(os.path.join(out, "report.json")))
        pol = rep["policies"]
        assert [x["method"] for x in pol] == ["lineride", "wasabi"], pol
        assert pol[0]["name"] == "LineRides" and pol[1]["name"] == "WASABI 0.07 s", pol
        assert abs(pol[1]["interval"] - 0.07) < 1e-12 and pol[0]["interval"] == 0
        e = json.load(open(ev))
        for k in ("attempts", "successes", "success_rate", "mean_score", "score_histogram"):
            assert pol[0][k] == e[k], (k, pol[0][k], e[k])
        for x in pol:
            assert sum(x["score_histogram"]) == 4
            assert abs(x["mean_score"] - x["successes"] / 4) < 1e-12
            lo, hi = x["success_rate_ci95"]
            assert 0 <= lo <= x["success_rate"] <= hi <= 1, x
        assert pol[0]["success_rate"] >= 0.75, pol[0]  # the shipped MiniHop policy hops
        rows = open(os.path.join(out, "report.csv")).read().strip().split("\n")
        assert len(rows) == 3 and rows[0].startswith("name,method,interval"), rows
        assert rows[2].split(",")[:3] == ["WASABI 0.07 s", "wasabi", "0.07"], rows[2]

        # the page renders, and every figure has content
        html = open(os.path.join(out, "report.html")).read()
        assert "http://" not in html.replace("http://www.w3.org/2000/svg", ""), "the page needs the network"
        figures = re.findall(r'<svg class="figure".*?</svg>', html, flags=re.S)
        assert len(figures) == 2 + 2 * 2 + 1, len(figures)  # bars x2, side+top per policy, curves
        page = screenshot("file://" + os.path.join(out, "report.html"), os.path.join(tmp, "page.png"), 1200, 3000)
        assert (page < 250).any(axis=2).mean() > 0.02, "the page is blank"
        # every figure on one test page, stacked at known offsets: one screenshot, one region each
        sizes = [tuple(int(v) for v in re.search(r'width="(\d+)" height="(\d+)"', svg).groups()) for svg in figures]
        stack = "".join(f"<div style='width:{w}px;height:{h}px;overflow:hidden'>{svg}</div>"
                        for svg, (w, h) in zip(figures, sizes))
        f = os.path.join(tmp, "figures.html")
        open(f, "w").write(f"<html><body style='margin:0;background:white'>{stack}</body></html>")
        img = screenshot("file://" + f, os.path.join(tmp, "figures.png"), max(w for w, _ in sizes),
                         sum(h for _, h in sizes))
        y = 0
        for i, (w, h) in enumerate(sizes):
            region = img[y:y + h, :w]
            y += h
            ink = (region < 200).any(axis=2).mean()  # dark or coloured pixels
            colours = len({tuple(c) for c in region.reshape(-1, 3)[::7]})
            # data drawn in the policies' colours (not only axes and labels)
            data = sum(int((np.abs(region - np.array(p)).sum(axis=2) < 60).sum()) for p in PALETTE)
            # (the 3-iteration baseline may fall before its first trigger: its paths can be empty)
            must_have_data = i not in (4, 5)
            assert ink > 0.01 and colours > 3 and (data >= 20 or not must_have_data), \
                f"figure {i} looks blank: ink {ink:.4f}, {colours} colours, {data} data pixels"
            print(f"figure {i}: {w}x{h}, ink {ink:.3f}, {colours} colours, {data} data pixels")

        # bad input: one name for two policies, and a policy of another stunt
        p = run("report", "--stunt", "stunts/minihop.yaml", "--policies", "policies/minihop/policy.bin",
                os.path.join(base, "policy.bin"), "--names", "only-one", "--out", out, expect=2)
        assert "--names has 1 entries for 2 --policies" in p.stderr, p.stderr
        p = run("report", "--stunt", "stunts/minihop.yaml", "--policies", "policies/largehop/policy.bin",
                "--out", out, expect=2)
        assert "was trained on LargeHop, not on MiniHop" in p.stderr, p.stderr
        assert json.load(open(os.path.join(out, "report.json")))["policies"][1]["method"] == "wasabi"  # kept
        print("report test passed")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
