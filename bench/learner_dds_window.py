#!/usr/bin/env python3
"""The DDS learner's speed in a real run, for bench/suites/learner.

Runs `wingman launch --algo ddqn --workers 4 --no-dashboard` with the defaults, apart from what
makes it train for a fixed window (no test tiers at the end, no target success, an unreachable
budget, a wall-clock cap), and reads the learner's metrics.jsonl: the window opens --warmup
seconds after the first update and lasts --seconds; the rates are the medians of the learner's
per-second records in it. Then SIGINT to the launcher (the learner stops as at its budget).

Besides the rates it says who waited on whom:
  - the learner's training thread (the learner process's main thread) from
    /proc/PID/task/PID/schedstat over the window: the share of the window it ran, waited for a
    CPU (runnable), and slept (waiting for data, a lock or the disk); updates per CPU second of
    that thread, comparable with the standalone benchmark's rate;
  - the inbox: the share of records in which it held transport.inbox_batches batches (full: the
    workers wait on the learner, which owes updates) and the back-pressure waits per second.
With --perf FILE, `perf record -e cpu-clock -g` of the learner process over the window.
Prints one JSON object.
"""
import argparse
import json
import os
import re
import shutil
import signal
import statistics
import subprocess
import sys
import tempfile
import time


def read_records(path, seen):
    """New learner/eval records of metrics.jsonl since `seen` complete lines; returns (records, seen)."""
    out = []
    try:
        with open(path) as f:
            lines = f.read().split("\n")
    except FileNotFoundError:
        return out, seen
    complete = lines[:-1]  # the last piece may be a line being written
    for line in complete[seen:]:
        if line.strip():
            out.append(json.loads(line))
    return out, len(complete)


def learner_pid(launch_pid):
    """The `wingman learner` child of the launcher, or None."""
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            if ppid != launch_pid:
                continue
            with open(f"/proc/{d}/cmdline", "rb") as f:
                argv = f.read().split(b"\0")
            if len(argv) > 1 and argv[1] == b"learner":
                return int(d)
        except (OSError, IndexError, ValueError):
            continue
    return None


def thread_times(pid):
    """{tid: (run_s, runnable_wait_s)} of every thread of pid (schedstat: ns on CPU, ns waiting)."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/schedstat") as f:
                run, wait, _ = f.read().split()
            out[int(tid)] = (int(run) / 1e9, int(wait) / 1e9)
        except (OSError, ValueError):
            continue
    return out


def config_value(run_dir, section, key, default):
    """A number from the run's config.yaml (two-level keys only)."""
    try:
        text = open(os.path.join(run_dir, "config.yaml")).read()
    except OSError:
        return default
    m = re.search(rf"^{section}:\n(?:  .*\n)*?  {key}: ([0-9.e+]+)", text, re.M)
    return float(m.group(1)) if m else default


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--wingman", required=True, help="the wingman binary")
    ap.add_argument("--seconds", type=float, default=30, help="measured window (s)")
    ap.add_argument("--warmup", type=float, default=15, help="from the first update to the window (s)")
    ap.add_argument("--workers", type=int, default=4)
    ap.add_argument("--domain", type=int, default=150 + os.getpid() % 60, help="DDS domain id")
    ap.add_argument("--set", action="append", default=[], help="more --set KEY=VALUE for the launch")
    ap.add_argument("--perf", help="perf record the learner over the window into this file")
    ap.add_argument("--keep", help="keep the run folder here instead of deleting it")
    args = ap.parse_args()

    tmp = tempfile.mkdtemp(prefix="wingman-bench-dds-", dir=os.environ.get("TMPDIR", "/tmp"))
    run = os.path.join(tmp, "dds")
    # Start-up (scenarios, the validation set, discovery) takes 10-60 s on a busy 2-core machine:
    # the cap only stops a run that never trains.
    cap = 240 + args.warmup + args.seconds
    argv = [args.wingman, "launch", "--algo", "ddqn", "--workers", str(args.workers), "--no-dashboard",
            "--set", f"run.dir={tmp}", "--set", "run.name=dds", "--set", "eval.tiers=[]",
            "--set", "launch.target_success=0", "--set", "train.budget=1000000000000",
            "--set", f"launch.max_seconds={cap}", "--set", f"transport.domain_id={args.domain}"]
    for kv in args.set:
        argv += ["--set", kv]
    log = open(os.path.join(tmp, "launch.log"), "w")
    launch = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT)
    metrics = os.path.join(run, "metrics.jsonl")
    records, seen = [], 0
    first_update = window_start = None
    pid = before = after = perf = None
    t_before = t_after = 0.0
    try:
        while launch.poll() is None:
            time.sleep(0.25)
            new, seen = read_records(metrics, seen)
            records += new
            learner = [r for r in records if r["type"] == "learner"]
            if not learner:
                continue
            now = learner[-1]["wall_s"]
            if first_update is None:
                first_update = next((r["wall_s"] for r in learner if r["updates"] > 0), None)
                if first_update is None:
                    continue
            if window_start is None and now >= first_update + args.warmup:
                window_start = now
                pid = learner_pid(launch.pid)
                if pid:
                    before, t_before = thread_times(pid), time.monotonic()
                    if args.perf:
                        perf = subprocess.Popen(["perf", "record", "-e", "cpu-clock", "-g", "-p", str(pid),
                                                 "-o", args.perf], stdout=subprocess.DEVNULL,
                                                stderr=subprocess.DEVNULL)
            if window_start is not None and now >= window_start + args.seconds:
                if pid:
                    after, t_after = thread_times(pid), time.monotonic()
                break
    finally:
        if perf:
            perf.send_signal(signal.SIGINT)
            perf.wait()
        if launch.poll() is None:
            launch.send_signal(signal.SIGINT)
        try:
            launch.wait(timeout=300)
        except subprocess.TimeoutExpired:
            launch.kill()
            launch.wait()
        log.close()

    learner = [r for r in records if r["type"] == "learner"]
    if window_start is None:
        print(open(os.path.join(tmp, "launch.log")).read()[-2000:], file=sys.stderr)
        sys.exit("learner_dds_window: the run ended before its window")
    end = window_start + args.seconds
    # A record covers the second before it: the first one in the window is the one after its start.
    win = [r for r in learner if window_start < r["wall_s"] <= end + 1e-6]
    capacity = config_value(run, "transport", "inbox_batches", 16)
    evals = [r for r in records if r["type"] == "eval" and window_start < r["wall_s"] <= end]
    span = win[-1]["wall_s"] - window_start
    base = next(r for r in learner if r["wall_s"] == window_start)
    out = {
        "updates_per_s": statistics.median(r["updates_per_s"] for r in win),
        "env_steps_per_s": statistics.median(r["env_steps_per_s"] for r in win),
        "mean_updates_per_s": (win[-1]["updates"] - base["updates"]) / span,
        "mean_env_steps_per_s": (win[-1]["env_steps"] - base["env_steps"]) / span,
        "records": len(win),
        "window_s": span,
        "startup_s": first_update,
        "inbox_full_fraction": sum(r["inbox"]["queued"] >= capacity for r in win) / len(win),
        "queue_waits_per_s": (win[-1]["inbox"]["queue_waits"] - base["inbox"]["queue_waits"]) / span,
        "evaluations": len(evals),
        "replay_size_end": win[-1]["train"]["replay_size"],
        "lost_batches": win[-1]["inbox"]["lost_batches"],
    }
    out["paced_by"] = "learner" if out["inbox_full_fraction"] >= 0.5 else "workers"
    if before and after:
        dt = t_after - t_before
        main_run = after[pid][0] - before[pid][0]
        main_wait = after[pid][1] - before[pid][1]
        others = sum(after[t][0] - before.get(t, (0, 0))[0] for t in after if t != pid)
        updates = out["mean_updates_per_s"] * dt
        out.update({
            "train_thread_running": main_run / dt,
            "train_thread_runnable": main_wait / dt,
            "train_thread_sleeping": max(0.0, 1 - (main_run + main_wait) / dt),
            "updates_per_train_thread_cpu_s": updates / main_run if main_run > 0 else None,
            "other_threads_cpu": others / dt,
        })
    if args.keep:
        shutil.copytree(run, args.keep, dirs_exist_ok=True)
    shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
