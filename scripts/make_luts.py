#!/usr/bin/env python3
"""Writes resources/luts/skin.png and bone.png: the 256x1 lookup tables of docs/RENDERING.md, 1.6.

skin: dark red-brown through flesh to near white; bone: dark brown through ivory to white.
Piecewise-linear through the control colours below; run once, the PNGs are committed.
"""
import os
import struct
import zlib

SKIN = [(0.00, (70, 22, 16)), (0.35, (150, 70, 55)), (0.60, (215, 160, 135)),
        (0.85, (245, 215, 195)), (1.00, (255, 248, 242))]
BONE = [(0.00, (55, 38, 22)), (0.35, (140, 110, 75)), (0.65, (225, 210, 175)),
        (0.85, (245, 238, 218)), (1.00, (255, 255, 252))]


def table(stops):
    out = []
    for i in range(256):
        x = i / 255.0
        for (x0, c0), (x1, c1) in zip(stops, stops[1:]):
            if x0 <= x <= x1:
                w = (x - x0) / (x1 - x0)
                out.append(tuple(round(a + (b - a) * w) for a, b in zip(c0, c1)))
                break
    return out


def write_png(path, rgb):
    raw = b"\x00" + bytes(v for px in rgb for v in px)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", len(rgb), 1, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


if __name__ == "__main__":
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "resources", "luts")
    os.makedirs(here, exist_ok=True)
    write_png(os.path.join(here, "skin.png"), table(SKIN))
    write_png(os.path.join(here, "bone.png"), table(BONE))
