"""Shared fixtures of the Python package's tests: a small scenario set and .wnet writing."""
import json
import struct
import zlib

import numpy as np
import pytest

# A few training scenarios on the default city and held-out starts on the same setups: planned in
# about a second, enough to fly episodes of every outcome.
SMALL = {
    "scenarios.mode": "library",
    "scenarios.train_per_place": 3,
    "scenarios.held_out": 6,
    "scenarios.held_out_maps": [],
    "scenarios.starts_per_setup": 3,
    "env.observation": "sensing",
}


@pytest.fixture
def small_config():
    return dict(SMALL)


def write_wnet(path, architecture, params, metadata=None):
    """A network checkpoint as docs/checkpoint-format.md specifies it (version 1)."""
    arch = architecture.encode()
    meta = json.dumps(metadata or {"algo": "test"}).encode()
    params = np.asarray(params, dtype="<f4")
    body = b"WNGMNET\0" + struct.pack("<II", 1, len(arch)) + arch + struct.pack("<I", len(meta)) + meta
    body += struct.pack("<Q", params.size) + params.tobytes()
    with open(path, "wb") as f:
        f.write(body + struct.pack("<I", zlib.crc32(body) & 0xFFFFFFFF))
    return str(path)
