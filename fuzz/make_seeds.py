#!/usr/bin/env python3
"""Writes the binary seeds of fuzz/corpus/map and fuzz/corpus/caches: small valid files in the
formats of src/core/map_io.cpp and sim/world/cache_file.hpp (the text seeds are copies of
shipped scene, mesh and config files). Run from the repository root: python3 fuzz/make_seeds.py
"""
import math
import struct
import zlib


def crc(b):
    return struct.pack("<I", zlib.crc32(b) & 0xFFFFFFFF)


def map_file(box_min, box_max, res, fill, version=1):
    dims = [math.ceil((hi - lo) / res - 1e-9) for lo, hi in zip(box_min, box_max)]
    n = dims[0] * dims[1] * dims[2]
    b = b"VXPLRMAP" + struct.pack("<I", version)
    b += struct.pack("<3d", *box_min) + struct.pack("<3d", *box_max)
    # version 1: no_return_is_far, frontier option; 2: the depth pixel policy's two flags first
    b += struct.pack("<ddiBB", res, 3.0, 1000, 1, 1) if version == 1 else struct.pack("<ddiBBB", res, 3.0, 1000, 0, 1, 0)
    b += struct.pack("<3i", *dims) + struct.pack("<Q", n)
    for i in range(n):
        tsdf, w = fill(i, n)
        b += struct.pack("<fH", tsdf if w else 0.0, w)
    return b + crc(b)


def envelope(magic, version, payload):
    b = magic + struct.pack("<IQ", version, len(payload)) + payload
    return b + crc(b)


def runs_of(mask):
    runs, cur, run = [], 0, 0
    for m in mask:
        if m != cur:
            runs.append(run)
            run, cur = 0, m
        run += 1
    runs.append(run)
    return struct.pack("<Q", len(runs)) + b"".join(struct.pack("<I", r) for r in runs)


def observable_payload(dims):
    total = dims[0] * dims[1] * dims[2]
    mask = [1 if (i % 7) else 0 for i in range(total)]
    poses = [1 if (m and i % 3 == 0) else 0 for i, m in enumerate(mask)]
    return struct.pack("<3i", *dims) + runs_of(mask) + runs_of(poses)


def ground_truth_payload(points, saturated):
    b = struct.pack("<QQQdB", len(points), 432, 5000, 0.0048, saturated)
    for p in points:
        b += struct.pack("<3f", *p)
    return b


def write(path, data):
    with open(path, "wb") as f:
        f.write(data)


write("fuzz/corpus/map/cube_0.2m.vxm", map_file((0, 0, 0), (1, 1, 1), 0.2, lambda i, n: (0.5, 3) if i % 4 else (0.1, 1)))
write("fuzz/corpus/map/slab_0.1m.vxm", map_file((-0.3, -0.2, 0), (0.3, 0.2, 0.2), 0.1, lambda i, n: (-0.2, 7) if i % 5 == 0 else (0.0, 0)))
write("fuzz/corpus/map/v2_real_sensor_0.25m.vxm", map_file((0, 0, 0), (1, 0.5, 0.5), 0.25, lambda i, n: (0.3, 2) if i % 3 else (-0.1, 4), 2))
write("fuzz/corpus/map/unknown_0.5m.vxm", map_file((0, 0, 0), (1.5, 1, 0.5), 0.5, lambda i, n: (0.0, 0)))
obs = observable_payload((20, 15, 10))
write("fuzz/corpus/caches/0_observable_file.bin", b"\x00" + envelope(b"VXPLOBSV", 3, obs))
write("fuzz/corpus/caches/1_observable_payload.bin", b"\x01" + obs)
write("fuzz/corpus/caches/2_ground_truth_payload.bin", b"\x02" + ground_truth_payload([(0.1 * i, 1.0, 2.0 - 0.05 * i) for i in range(40)], 1))
write("fuzz/corpus/caches/2_ground_truth_empty.bin", b"\x02" + ground_truth_payload([], 0))
