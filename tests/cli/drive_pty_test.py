#!/usr/bin/env python3
"""umv drive in a pseudo-terminal against a real umv serve: ten 'w' presses set the speed
command to 1.0 m/s, '1' triggers the first stunt (MiniHop), and the live status line shows
the command, the robot speed and the stunt's successful result; 'q' quits with code 0. The
terminal is 110 columns wide: the status line is redrawn in place within 109 characters,
never wrapping to a new line.
Usage (from the repository root): drive_pty_test.py UMV"""
import fcntl
import os
import pty
import re
import select
import signal
import subprocess
import struct
import sys
import termios
import time

COLUMNS = 110

umv = sys.argv[1]
domain = str(224 + os.getpid() % 4)
serve = subprocess.Popen([umv, "serve", "--policy", "policies/minihop/policy.bin",
                          "--domain", domain, "--quiet"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
try:
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(umv, [umv, "drive", "--domain", domain])
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 24, COLUMNS, 0, 0))
    out = b""

    def pump(seconds, until=None):
        global out
        end = time.time() + seconds
        while time.time() < end:
            if until and re.search(until, out.decode(errors="replace")):
                return True
            r, _, _ = select.select([fd], [], [], 0.05)
            if r:
                try:
                    out += os.read(fd, 4096)
                except OSError:
                    return False
        return False

    assert pump(15, r"keys: .*1 MiniHop"), "umv drive did not connect:\n" + out.decode(errors="replace")
    for _ in range(10):
        os.write(fd, b"w")
        pump(0.1)
    assert pump(5, r"cmd v \+1\.0"), "the speed command did not reach 1.0"
    pump(3)  # let it ride at the commanded speed
    os.write(fd, b"1")
    assert pump(15, r"MiniHop success"), "no successful MiniHop result on the status line"
    os.write(fd, b"q")
    _, status = os.waitpid(pid, 0)
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, f"umv drive exit status {status}"
    text = out.decode(errors="replace")
    # after the header lines, one status line redrawn with \r: no newline until 'q', and no
    # redraw wider than the terminal
    status = text[text.index("\r\033[K"):]
    assert status.count("\n") <= 1, f"the status line scrolled {status.count(chr(10))} lines"
    widths = [len(seg.replace("\033[K", "").rstrip("\r\n")) for seg in status.split("\r")]
    assert max(widths) < COLUMNS, f"a status line of {max(widths)} columns in a {COLUMNS}-column terminal"
    speeds = [float(v) for v in re.findall(r"\| v ([+-]\d+\.\d+)", text)]
    assert speeds and max(speeds) > 0.7, f"the robot never rode near 1 m/s: {speeds[-5:]}"
    print(f"ok: {len(speeds)} status lines, top speed {max(speeds):.2f} m/s, MiniHop succeeded")
finally:
    serve.send_signal(signal.SIGINT)
    serve.wait(timeout=10)
