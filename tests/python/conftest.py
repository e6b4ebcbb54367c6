import os
import pathlib
import struct
import subprocess
import zlib

import numpy as np
import pytest

import relnav

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def relnav_bin():
    path = os.environ.get("RELNAV_BIN", str(ROOT / "build" / "relnav"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"RELNAV_BIN={path} is not an executable relnav (ctest sets it)")
    return path


def run_cli(relnav_bin, *args):
    return subprocess.run([relnav_bin, *map(str, args)], capture_output=True, text=True)


def read_png(path):
    """8-bit RGB or 16-bit grey, non-interlaced PNG (what relnav writes) as an array."""
    data = pathlib.Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    assert interlace == 0 and (depth, colour) in ((8, 2), (16, 0)), header
    channels, bpp = (3, 3) if colour == 2 else (1, 2)
    stride = width * bpp
    raw = zlib.decompress(idat)
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        cur = np.zeros(stride, dtype=np.int32)
        for x in range(stride):
            a = cur[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[x] = (line[x] + p) & 0xFF
        out[y] = cur
        prev = cur
    if colour == 2:
        return out.reshape(height, width, 3)
    return out.view(">u2").reshape(height, width).astype(np.uint16)


@pytest.fixture
def env2d():
    env = relnav.make("2d", distractors="0:6", width=64, height=64)
    yield env
    env.close()


@pytest.fixture(scope="module")
def env3d():
    env = relnav.make("3d", distractors=4, width=64, height=64, max_episode_steps=12)
    yield env
    env.close()
