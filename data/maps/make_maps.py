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
office.png (280 × 200 px, 0.05 m, origin [0, 0]): a 14 m × 10 m office floor, walls
  everywhere except the carved-out free space (world coordinates, metres):
  - main corridor x ∈ [0.4, 13.6], y ∈ [4.2, 5.8] (1.6 m wide): the direct west–east route;
  - a cross junction at its middle: a north branch x ∈ [6.2, 7.8], y ∈ [5.8, 8.0] to the north
    corridor and a south branch x ∈ [6.2, 7.8], y ∈ [2.6, 4.2] into a dead-end south hall
    x ∈ [3.0, 11.0], y ∈ [0.4, 2.6];
  - the loop around the blocks of rooms: west and east corridors x ∈ [0.4, 2.0] and
    x ∈ [12.0, 13.6], y ∈ [4.2, 9.6], joined by the north corridor x ∈ [0.4, 13.6],
    y ∈ [8.0, 9.6] (1.6 m wide everywhere);
  - two dead-end rooms between the main and the north corridor: x ∈ [2.3, 5.9],
    y ∈ [6.1, 7.7] with a 1 m door x ∈ [3.6, 4.6] onto the main corridor, and
    x ∈ [8.1, 11.7], y ∈ [6.1, 7.7] with a 1 m door x ∈ [9.4, 10.4] onto the north corridor.
  From (1.2, 5) to (12.8, 5) the direct route (11.6 m) passes the junction at (7, 5); the
  loop by the west, north and east corridors (≈ 19 m) keeps > 3 m from it.
junction.png (240 × 240 px, 0.05 m, origin [0, 0]): a 12 m × 12 m cross junction inside a
  square ring road. Free: the horizontal arm x ∈ [0.4, 11.6], y ∈ [5.2, 6.8], the vertical
  arm x ∈ [5.2, 6.8], y ∈ [0.4, 11.6] (both 1.6 m wide, crossing at (6, 6)), and the ring
  of points whose Chebyshev distance max(|x − 6|, |y − 6|) from the centre lies in
  [2.8, 4.4] (1.6 m wide, centre line at 3.6). From the west arm to the east arm the direct
  route crosses the junction; the north or south half of the ring is the longer loop, at
  least 2.8 m from the centre.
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


def carved_map(width_m, height_m, res, is_free):
    """Occupied everywhere except the pixels whose centre satisfies is_free(x, y)."""
    width, height = int(round(width_m / res)), int(round(height_m / res))
    rows = [[OCCUPIED] * width for _ in range(height)]
    for r in range(height):
        y = (height - 1 - r + 0.5) * res  # centre of the pixel, row 0 at the top
        for c in range(width):
            if is_free((c + 0.5) * res, y):
                rows[r][c] = FREE
    return rows


def in_boxes(x, y, boxes):
    return any(x0 <= x <= x1 and y0 <= y <= y1 for x0, x1, y0, y1 in boxes)


OFFICE_FREE = [  # (x0, x1, y0, y1), metres
    (0.4, 13.6, 4.2, 5.8),   # main corridor (direct route)
    (6.2, 7.8, 5.8, 8.0),    # junction: north branch
    (6.2, 7.8, 2.6, 4.2),    # junction: south branch
    (3.0, 11.0, 0.4, 2.6),   # south hall (dead end)
    (0.4, 2.0, 4.2, 9.6),    # west corridor of the loop
    (12.0, 13.6, 4.2, 9.6),  # east corridor of the loop
    (0.4, 13.6, 8.0, 9.6),   # north corridor of the loop
    (2.3, 5.9, 6.1, 7.7),    # room, door onto the main corridor
    (3.6, 4.6, 5.8, 6.1),
    (8.1, 11.7, 6.1, 7.7),   # room, door onto the north corridor
    (9.4, 10.4, 7.7, 8.0),
]


def office_map():
    return carved_map(14.0, 10.0, 0.05, lambda x, y: in_boxes(x, y, OFFICE_FREE))


def junction_map():
    def free(x, y):
        arms = in_boxes(x, y, [(0.4, 11.6, 5.2, 6.8), (5.2, 6.8, 0.4, 11.6)])
        return arms or 2.8 <= max(abs(x - 6.0), abs(y - 6.0)) <= 4.4

    return carved_map(12.0, 12.0, 0.05, free)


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

    write_png(os.path.join(HERE, "office.png"), office_map())
    write_yaml(os.path.join(HERE, "office.yaml"), "office.png", 0.05, (0.0, 0.0), 0)
    write_png(os.path.join(HERE, "junction.png"), junction_map())
    write_yaml(os.path.join(HERE, "junction.yaml"), "junction.png", 0.05, (0.0, 0.0), 0)


if __name__ == "__main__":
    main()
