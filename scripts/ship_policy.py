#!/usr/bin/env python3
"""Copies a finished `umv train` run into policies/NAME/ for shipping: the policy, the exact
configuration, the training log thinned to every 10th iteration (plus the last), and
training.json with what the README quotes: iterations, env steps, the summed iteration time,
the machine, and the env steps at which the full-height stunt first reached 90% success
over 20 consecutive iterations. The log is cut at the policy's own iteration count, so a
run's policy.bin copied aside mid-run (a snapshot) ships with the log that made it. Files are
written to a temporary name, then renamed."""
import argparse
import json
import os
import platform
import shutil
import struct
import sys


def atomic_write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def policy_iterations(path):
    """The training iterations a policy file records (rl/core/src/policy.cc, format version 1: a
    20-byte header, then the strings stunt, stunt_file and config_yaml, each a uint32 length
    and its bytes, then int64 iterations)."""
    data = open(path, "rb").read()
    if data[:8] != b"UMVPOLCY":
        sys.exit(f"error: {path} is not a policy file (no UMVPOLCY magic)")
    (version,) = struct.unpack_from("<I", data, 8)
    if version != 1:
        sys.exit(f"error: {path} has policy format version {version}; this script reads "
                 "version 1 (update policy_iterations to rl/core/src/policy.cc's layout)")
    offset = 20
    for _ in range(3):
        (n,) = struct.unpack_from("<I", data, offset)
        offset += 4 + n
    return struct.unpack_from("<q", data, offset)[0]


def level(line):
    """The curriculum level of a log line (older logs call it curriculum_height)."""
    return line.get("curriculum_level", line.get("curriculum_height", 1.0))


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("run", help="run directory of umv train")
    ap.add_argument("name", help="folder under policies/, e.g. minihop")
    ap.add_argument("--command", required=True, help="the command line(s) that trained it")
    ap.add_argument("--note", default="", help="anything about how it was trained")
    ap.add_argument("--checkpoint", action="store_true",
                    help="ship checkpoint.bin too, for runs that start --init-from this policy")
    a = ap.parse_args()
    for f in ("policy.bin", "config.yaml", "log.jsonl"):
        if not os.path.exists(os.path.join(a.run, f)):
            sys.exit(f"error: {a.run}/{f} is missing: is {a.run} a finished umv train run?")
    upto = policy_iterations(os.path.join(a.run, "policy.bin"))
    lines = [json.loads(l) for l in open(os.path.join(a.run, "log.jsonl")) if l.strip()]
    lines = [l for l in lines if l["iteration"] <= upto]
    if not lines:
        sys.exit(f"error: {a.run}/log.jsonl has no iteration up to the policy's {upto}")
    out = os.path.join("policies", a.name)
    os.makedirs(out, exist_ok=True)

    # first iteration at full height with 90% success summed over a 20-iteration window
    reached = None
    for i in range(len(lines)):
        w = lines[max(0, i - 19): i + 1]
        if len(w) < 20 or any(level(x) < 1.0 - 1e-9 for x in w):
            continue
        trig = sum(x["stunts_triggered"] for x in w)
        if trig > 0 and sum(x["stunts_succeeded"] for x in w) >= 0.9 * trig:
            reached = lines[i]
            break
    # the learning curve: per 100 iterations, the level and the success over that window
    curve = []
    for start in range(0, len(lines), 100):
        w = lines[start: start + 100]
        trig = sum(x["stunts_triggered"] for x in w)
        curve.append({
            "iteration": w[-1]["iteration"], "env_steps": w[-1]["env_steps"],
            "level": round(level(w[-1]), 3),
            "success_rate": round(sum(x["stunts_succeeded"] for x in w) / trig, 3) if trig else None,
            "mean_return": round(sum(x["mean_return"] for x in w) / len(w), 2),
            "mean_length": round(sum(x["mean_length"] for x in w) / len(w), 1)})
    summary = {
        "command": a.command,
        "note": a.note,
        "iterations": lines[-1]["iteration"],
        "env_steps": lines[-1]["env_steps"],
        "iteration_time_s": round(sum(x["collect_s"] + x["update_s"] for x in lines), 1),
        "env_steps_to_90pct": reached["env_steps"] if reached else None,
        "iteration_at_90pct": reached["iteration"] if reached else None,
        "curve": curve,
        "machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                    "system": platform.platform()},
    }
    try:
        with open("/proc/cpuinfo") as f:
            for l in f:
                if l.startswith("model name"):
                    summary["machine"]["cpu"] = l.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    shutil.copyfile(os.path.join(a.run, "policy.bin"), os.path.join(out, "policy.bin.tmp"))
    os.replace(os.path.join(out, "policy.bin.tmp"), os.path.join(out, "policy.bin"))
    if a.checkpoint:
        shutil.copyfile(os.path.join(a.run, "checkpoint.bin"), os.path.join(out, "checkpoint.bin.tmp"))
        os.replace(os.path.join(out, "checkpoint.bin.tmp"), os.path.join(out, "checkpoint.bin"))
    atomic_write(os.path.join(out, "config.yaml"), open(os.path.join(a.run, "config.yaml")).read())
    thin = [l for l in lines if l["iteration"] % 10 == 0 or l is lines[-1]]
    atomic_write(os.path.join(out, "log.jsonl"), "".join(json.dumps(l) + "\n" for l in thin))
    atomic_write(os.path.join(out, "training.json"), json.dumps(summary, indent=2) + "\n")
    print(f"{out}: policy.bin, config.yaml, log.jsonl ({len(thin)} of {len(lines)} lines), training.json")


if __name__ == "__main__":
    main()
