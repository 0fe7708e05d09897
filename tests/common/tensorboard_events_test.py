#!/usr/bin/env python3
"""Integration test: a real `wingman train` run's TensorBoard event file and `wingman export --csv`.

Compiles TensorBoard's own event.proto and summary.proto (tests/data/tensorboard/, with what they
import) with protoc at test time, trains a tiny DDQN run, and reads its
tensorboard/events.out.tfevents.* with the generated classes (Debian's python3-protobuf), checking
the TFRecord framing with a CRC-32C written here from the polynomial. Every event must match a
record of the same run's metrics.jsonl: tag "<kind>/<field>" (nested objects flattened with '/'),
step = env_steps, value = the number as a float32. Then checks the CSV of `wingman export --csv`
against metrics.jsonl, and its errors for a missing run folder and a malformed line.

  tensorboard_events_test.py --wingman BIN --protos tests/data/tensorboard [--protoc protoc]
"""
import argparse
import csv
import importlib
import io
import json
import math
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TRAIN = ["train", "--algo", "ddqn", "--set", "train.budget=20000",
         "--set", "scenarios.train_per_place=5", "--set", "scenarios.held_out=20",
         "--set", "scenarios.held_out_maps=[]", "--set", "eval.episodes=20",
         "--set", "scenarios.mode=library", "--set", "eval.set=held_out", "--set", "eval.tiers=[]",
         "--set", "train.eval_every=10000"]


def crc32c(data):
    c = 0xFFFFFFFF
    for b in data:
        c ^= b
        for _ in range(8):
            c = (c >> 1) ^ (0x82F63B78 if c & 1 else 0)
    return c ^ 0xFFFFFFFF


def masked(crc):
    return (((crc >> 15) | (crc << 17)) + 0xA282EAD8) & 0xFFFFFFFF


def read_tfrecords(path):
    data = path.read_bytes()
    records, at = [], 0
    while at < len(data):
        assert at + 12 <= len(data), f"{path}: torn length at byte {at}"
        header = data[at:at + 8]
        (n,) = struct.unpack("<Q", header)
        (len_crc,) = struct.unpack("<I", data[at + 8:at + 12])
        assert len_crc == masked(crc32c(header)), f"{path}: bad length CRC at byte {at}"
        body = data[at + 12:at + 12 + n]
        assert len(body) == n and at + 16 + n <= len(data), f"{path}: torn record at byte {at}"
        (body_crc,) = struct.unpack("<I", data[at + 12 + n:at + 16 + n])
        assert body_crc == masked(crc32c(body)), f"{path}: bad data CRC at byte {at}"
        records.append(body)
        at += 16 + n
    return records


def record_kind(rec):
    return rec["type"] if isinstance(rec.get("type"), str) else "record"


def scalars(obj, prefix=""):
    out = {}
    for k, v in obj.items():
        name = f"{prefix}/{k}" if prefix else k
        if isinstance(v, dict):
            out.update(scalars(v, name))
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            out[name] = v
    return out


def f32(x):
    return struct.unpack("<f", struct.pack("<f", float(x)))[0]


def check_events(event_pb2, run, t_start, t_end):
    files = sorted((run / "tensorboard").glob("events.out.tfevents.*"))
    assert len(files) == 1, f"expected one event file, found {files}"
    events = []
    for body in read_tfrecords(files[0]):
        e = event_pb2.Event()
        e.ParseFromString(body)
        assert e.SerializeToString() == body, "the event holds fields the .proto does not know"
        events.append(e)
    assert events[0].WhichOneof("what") == "file_version"
    assert events[0].file_version == "brain.Event:2", events[0].file_version

    records = [json.loads(line) for line in (run / "metrics.jsonl").read_text().splitlines()]
    expected, step = [], 0
    for rec in records:
        if isinstance(rec.get("env_steps"), int):
            step = rec["env_steps"]
        kind = record_kind(rec)
        values = {f"{kind}/{k}": v for k, v in scalars(rec).items()}
        if values:
            expected.append((step, values))
    got = events[1:]
    assert len(got) == len(expected), f"{len(got)} scalar events for {len(expected)} records"
    last_wall = 0.0
    for i, (e, (step, values)) in enumerate(zip(got, expected)):
        assert e.WhichOneof("what") == "summary", f"event {i}: {e.WhichOneof('what')}"
        assert e.step == step, f"event {i}: step {e.step}, metrics.jsonl says {step}"
        assert t_start - 1 <= e.wall_time <= t_end + 1, f"event {i}: wall_time {e.wall_time}"
        assert e.wall_time >= last_wall, f"event {i}: wall_time goes back"
        last_wall = e.wall_time
        tb = {}
        for v in e.summary.value:
            assert v.WhichOneof("value") == "simple_value", f"{v.tag}: {v.WhichOneof('value')}"
            tb[v.tag] = v.simple_value
        assert set(tb) == set(values), f"event {i}: tags {sorted(tb)} vs {sorted(values)}"
        for tag, x in values.items():
            assert tb[tag] == f32(x), f"event {i} {tag}: {tb[tag]} vs {x}"
    tags = {t for _, values in expected for t in values}
    for tag in ("learner/train/loss", "eval/eval/success_rate", "learner/env_steps"):
        assert tag in tags, f"no {tag} among {sorted(tags)}"
    print(f"tensorboard: {len(got)} scalar events, {len(tags)} tags, match metrics.jsonl")
    return records


def cell(x):
    return json.dumps(x)  # integers exact; floats shortest round-trip, as C++ writes them


def check_csv(wingman, run, records, work):
    out = work / "metrics.csv"
    r = subprocess.run([wingman, "export", "--csv", str(run), "--out", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    rows = list(csv.reader(io.StringIO(out.read_text())))
    header, rows = rows[0], rows[1:]
    assert header[:3] == ["kind", "env_steps", "wall_s"], header
    assert len(rows) == len(records), f"{len(rows)} rows for {len(records)} records"
    for i, (row, rec) in enumerate(zip(rows, records)):
        assert len(row) == len(header), f"row {i}: {len(row)} cells"
        cells = dict(zip(header, row))
        assert cells["kind"] == record_kind(rec), f"row {i}: kind {cells['kind']}"
        nums = scalars(rec)
        for name in header[1:]:
            want = cell(nums[name]) if name in nums else ""
            got = cells[name]
            if want != got:  # the same number in another spelling (1e-05 vs 1e-5)
                assert want and got and float(want) == float(got), f"row {i} {name}: {got!r} vs {want!r}"
        assert set(nums) <= set(header), f"row {i}: columns missing: {set(nums) - set(header)}"
    print(f"export --csv: {len(rows)} rows, {len(header)} columns, match metrics.jsonl")

    missing = work / "no-such-run"
    r = subprocess.run([wingman, "export", "--csv", str(missing)], capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert str(missing) in r.stderr and "not a run folder" in r.stderr, r.stderr

    bad = work / "bad-run"
    bad.mkdir()
    lines = (run / "metrics.jsonl").read_text().splitlines()
    lines.insert(1, '{"type": "learner", "env_steps": ')
    (bad / "metrics.jsonl").write_text("\n".join(lines) + "\n")
    r = subprocess.run([wingman, "export", "--csv", str(bad)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert f"{bad / 'metrics.jsonl'}:2: not JSON" in r.stderr, r.stderr
    assert "1 malformed lines skipped" in r.stderr, r.stderr
    assert len(list(csv.reader(io.StringIO(r.stdout)))) == 1 + len(records)
    print("export --csv: missing folder and malformed line reported")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--wingman", required=True)
    p.add_argument("--protos", required=True, help="folder holding tensorboard/compat/proto/")
    p.add_argument("--protoc", default="protoc")
    a = p.parse_args()
    protoc = shutil.which(a.protoc)
    if protoc is None:
        print(f"{a.protoc} is missing: install Debian's protobuf-compiler (deploy/lib.sh)")
        return 1
    try:
        import google.protobuf  # noqa: F401
    except ImportError:
        print(f"{sys.executable} has no google.protobuf: install Debian's python3-protobuf")
        return 1

    work = Path(tempfile.mkdtemp(prefix="wingman-tb-"))
    try:
        gen = work / "gen"
        gen.mkdir()
        protos = Path(a.protos)
        sources = sorted(str(f) for f in (protos / "tensorboard/compat/proto").glob("*.proto"))
        subprocess.run([protoc, f"-I{protos}", f"--python_out={gen}", *sources], check=True)
        sys.path.insert(0, str(gen))
        event_pb2 = importlib.import_module("tensorboard.compat.proto.event_pb2")

        t_start = time.time()
        subprocess.run([a.wingman, *TRAIN, "--set", f"run.dir={work / 'runs'}",
                        "--set", "run.name=tb"], check=True, timeout=300,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t_end = time.time()
        run = work / "runs" / "tb"
        records = check_events(event_pb2, run, t_start, t_end)
        check_csv(a.wingman, run, records, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
