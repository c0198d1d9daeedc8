#!/usr/bin/python3
"""An external detector for OccamView (protocol 2) that answers with masks made from depth.

It reads one JSON request per line on stdin and writes one reply per line on stdout
(docs/detectors.md, "External detectors"). For each frame it takes the nearest layer of the depth
image (valid pixels within LAYER_M of the 5th-percentile depth), keeps the 4-connected component
of it that holds the nearest pixel, and returns it as one detection with a run-length mask and its
box. A toy segmenter, but a complete client: numpy and the standard library only.

    detector: {type: external, command: "/usr/bin/python3 examples/detectors/depth_masks.py"}
"""

import json
import struct
import sys
import zlib
from collections import deque

import numpy as np

LAYER_M = 0.4
MIN_PIXELS = 50


def read_png_gray16(path):
    """A 16-bit greyscale, non-interlaced PNG as a uint16 array (the depth PNG of a request)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 16 or colour != 0 or interlace != 0:
                raise ValueError(f"{path}: not a 16-bit greyscale PNG")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride, bpp = width * 2, 2
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        if kind == 0:
            cur = line
        elif kind == 2:
            cur = (line + prev) & 0xFF
        else:  # Sub, Average, Paeth depend on the left neighbour: byte by byte
            for x in range(stride):
                a = cur[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                if kind == 1:
                    pred = a
                elif kind == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                cur[x] = (line[x] + pred) & 0xFF
        out[y] = cur
        prev = cur
    return (out[:, 0::2].astype(np.uint16) << 8) | out[:, 1::2]


def nearest_object(depth_m):
    """The 4-connected component of the nearest depth layer that holds the nearest pixel."""
    valid = depth_m > 0
    if valid.sum() < MIN_PIXELS:
        return None
    near = np.percentile(depth_m[valid], 5)
    layer = valid & (depth_m <= near + LAYER_M)
    h, w = depth_m.shape
    start = np.unravel_index(np.argmin(np.where(layer, depth_m, np.inf)), depth_m.shape)
    mask = np.zeros_like(layer)
    mask[start] = True
    todo = deque([start])
    while todo:
        y, x = todo.popleft()
        for v, u in ((y - 1, x), (y + 1, x), (y, x - 1), (y, x + 1)):
            if 0 <= v < h and 0 <= u < w and layer[v, u] and not mask[v, u]:
                mask[v, u] = True
                todo.append((v, u))
    return mask if mask.sum() >= MIN_PIXELS else None


def rle(mask):
    """Row-major run lengths, alternating outside / inside, starting outside."""
    flat = mask.reshape(-1).astype(np.int8)
    edges = np.concatenate(([0], np.flatnonzero(np.diff(flat)) + 1, [flat.size]))
    runs = [int(r) for r in np.diff(edges)]
    return [0] + runs if flat[0] else runs


def answer(request):
    detections = []
    depth = read_png_gray16(request["depth"]).astype(np.float64) / float(request["depth_scale"])
    mask = nearest_object(depth)
    if mask is not None:
        ys, xs = np.nonzero(mask)
        detections.append({"box": [int(xs.min()), int(ys.min()), int(xs.max()) + 1, int(ys.max()) + 1],
                           "label": "object", "score": 0.9, "mask": {"rle": rle(mask)}})
    return {"frame": request["frame"], "detections": detections}


def main():
    for line in sys.stdin:
        request = json.loads(line)
        if request.get("protocol", 1) < 2:
            reply = {"frame": request.get("frame"), "detections": []}  # no depth to work from
        else:
            reply = answer(request)
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
