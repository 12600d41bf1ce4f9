#!/usr/bin/env python3
"""Writes the shipped map_server maps (images + YAML) into this directory, reproducibly.

Run: /usr/bin/python3 data/maps/make_maps.py   (standard library only)

Pixel convention (map_server, negate 0): 0 = black = occupied, 254 = white = free,
205 = grey = unknown (p = 50/255 ≈ 0.196, between the usual thresholds 0.196 and 0.65).
Image row 0 is the top of the map (largest y).

test_small.pgm (20 × 10 px, 0.1 m, origin [-1, 2]):
  - occupied block: image columns 5..8, image rows 1..3  (grid ix 5..8, iy 6..8)
  - one occupied pixel at image column 15, row 8          (grid ix 15, iy 1)
  - one unknown pixel at image column 0, row 0            (grid ix 0, iy 9)
  - everything else free.
test_small_negate.yaml: the same image with negate: 1 (occupancy of black/white flips).
test_small_inverted.png + yaml: the inverted image (255 − v) with negate: 1, which must load
  to the same occupancy as test_small.yaml (also exercises the PNG decoder).
corridor.png (200 × 200 px, 0.05 m, origin [0, 0]): a 10 m × 10 m world split by a wall at
  y ∈ [4.5, 5.5] across the full width, with gaps at x ∈ [2.0, 3.5] and x ∈ [6.5, 8.0]. A robot
  going from (1, 1) to (9, 9) must pass through one of the gaps.
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
FREE, OCCUPIED, UNKNOWN = 254, 0, 205


def write_pgm(path, rows):
    height, width = len(rows), len(rows[0])
    with open(path, "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (width, height))
        f.write(bytes(v for row in rows for v in row))


def write_png(path, rows):
    """8-bit greyscale PNG, filter 0 on every row."""
    height, width = len(rows), len(rows[0])

    def chunk(tag, data):
        body = tag + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + bytes(row) for row in rows)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def write_yaml(path, image, resolution, origin, negate):
    with open(path, "w") as f:
        f.write("image: %s\n" % image)
        f.write("mode: trinary\n")
        f.write("resolution: %g\n" % resolution)
        f.write("origin: [%g, %g, 0.0]\n" % origin)
        f.write("negate: %d\n" % negate)
        f.write("occupied_thresh: 0.65\n")
        f.write("free_thresh: 0.196\n")


def small_map():
    rows = [[FREE] * 20 for _ in range(10)]
    for r in range(1, 4):
        for c in range(5, 9):
            rows[r][c] = OCCUPIED
    rows[8][15] = OCCUPIED
    rows[0][0] = UNKNOWN
    return rows


def corridor_map():
    size, res = 200, 0.05
    rows = [[FREE] * size for _ in range(size)]
    for r in range(size):
        y = (size - 1 - r + 0.5) * res  # centre of the pixel, row 0 at the top
        if not 4.5 <= y <= 5.5:
            continue
        for c in range(size):
            x = (c + 0.5) * res
            in_gap = 2.0 <= x <= 3.5 or 6.5 <= x <= 8.0
            if not in_gap:
                rows[r][c] = OCCUPIED
    return rows


def main():
    small = small_map()
    write_pgm(os.path.join(HERE, "test_small.pgm"), small)
    write_yaml(os.path.join(HERE, "test_small.yaml"), "test_small.pgm", 0.1, (-1.0, 2.0), 0)
    write_yaml(os.path.join(HERE, "test_small_negate.yaml"), "test_small.pgm", 0.1, (-1.0, 2.0), 1)
    inverted = [[255 - v for v in row] for row in small]
    write_png(os.path.join(HERE, "test_small_inverted.png"), inverted)
    write_yaml(os.path.join(HERE, "test_small_inverted.yaml"), "test_small_inverted.png", 0.1,
               (-1.0, 2.0), 1)

    write_png(os.path.join(HERE, "corridor.png"), corridor_map())
    write_yaml(os.path.join(HERE, "corridor.yaml"), "corridor.png", 0.05, (0.0, 0.0), 0)


if __name__ == "__main__":
    main()
