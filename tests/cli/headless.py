"""Headless Chromium for the page tests: screenshots decoded to numpy arrays, and the DOM
after the page's scripts ran. Network off: every host name resolves to nothing."""
import os, shutil, struct, subprocess, sys, zlib
import numpy as np

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# software WebGL (SwiftShader) for three.js pages; no network, no scrollbars
FLAGS = ["--headless", "--no-sandbox", "--hide-scrollbars", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--host-resolver-rules=MAP * ~NOTFOUND",
         "--virtual-time-budget=10000"]


def read_png(path):
    """RGB(A) 8-bit non-interlaced PNG -> H x W x C uint8 (what Chromium writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, (depth, ctype, interlace)
            c = 3 if ctype == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), dtype=np.uint8).reshape(h, 1 + w * c)
    out = np.zeros((h, w * c), dtype=np.int32)
    prev = np.zeros(w * c, dtype=np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        elif f == 1:  # sub: a running sum along each channel
            cur = (np.cumsum(line.reshape(w, c), axis=0) & 255).reshape(-1)
        else:  # sub, average, paeth: left-dependent, per pixel
            cur = np.zeros_like(line)
            for x in range(w * c):
                a = cur[x - c] if x >= c else 0
                b = prev[x]
                cc = prev[x - c] if x >= c else 0
                if f == 1:
                    pr = a
                elif f == 3:
                    pr = (a + b) // 2
                else:
                    p = a + b - cc
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
                    pr = a if pa <= pb and pa <= pc else (b if pb <= pc else cc)
                cur[x] = (line[x] + pr) & 255
        out[y] = cur
        prev = cur
    return out.reshape(h, w, c)[:, :, :3]


def screenshot(url, png, w, h):
    p = subprocess.run([CHROMIUM, *FLAGS, f"--window-size={w},{h}", f"--screenshot={png}", url],
                       capture_output=True, text=True, timeout=120)
    if p.returncode != 0 or not os.path.exists(png):
        sys.exit(f"FAIL: chromium could not render {url}:\n{p.stderr[-2000:]}")
    return read_png(png)




def dump_dom(url, w=1000, h=700):
    """The page's DOM after its scripts ran (the virtual time budget)."""
    p = subprocess.run([CHROMIUM, *FLAGS, f"--window-size={w},{h}", "--dump-dom", url],
                       capture_output=True, text=True, timeout=120)
    if p.returncode != 0:
        sys.exit(f"FAIL: chromium could not load {url}:\n{p.stderr[-2000:]}")
    return p.stdout
