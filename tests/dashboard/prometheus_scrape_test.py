#!/usr/bin/env python3
"""Integration test: a real Prometheus (Debian's `prometheus`) scrapes the dashboard's /metrics.

Starts `wingman dashboard` on a copy of the fixture run folder and Prometheus with a temporary
config that scrapes it every second, both on loopback only; waits (bounded) for a scrape and asks
Prometheus's HTTP API for wingman_* series, checking their values against the fixture.

  prometheus_scrape_test.py --wingman BIN --fixture DIR [--prometheus /usr/bin/prometheus]
"""
import argparse
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request
from pathlib import Path


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, fn, timeout_s, every_s=0.25):
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout_s:
        value = fn()
        if value:
            return value
        time.sleep(every_s)
    raise TimeoutError(f"timed out after {timeout_s} s waiting for {what}")


def query(prom, expr):
    url = f"http://127.0.0.1:{prom}/api/v1/query?" + urllib.parse.urlencode({"query": expr})
    try:
        with urllib.request.urlopen(url, timeout=5) as r:
            body = json.load(r)
    except OSError:
        return []
    return body["data"]["result"] if body.get("status") == "success" else []


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--wingman", required=True)
    p.add_argument("--fixture", required=True)
    p.add_argument("--prometheus", default="/usr/bin/prometheus")
    p.add_argument("--timeout", type=float, default=90)
    a = p.parse_args()
    if not Path(a.prometheus).exists():
        print(f"{a.prometheus} is missing: install Debian's prometheus (deploy/lib.sh)")
        return 1

    work = Path(tempfile.mkdtemp(prefix="wingman-prom-"))
    procs = []
    try:
        run = work / "fixture-run"
        shutil.copytree(a.fixture, run)
        url_file = work / "url"
        dash_log = open(work / "dashboard.log", "w")
        procs.append(subprocess.Popen(
            [a.wingman, "dashboard", "--no-dds", "--host", "127.0.0.1", "--port", "0",
             "--url-file", str(url_file), "--run-dir", str(run)],
            stdout=dash_log, stderr=subprocess.STDOUT))
        url = wait_for("the dashboard URL", lambda: url_file.exists() and url_file.read_text().strip(), 30)
        target = urllib.parse.urlparse(url).netloc
        print("dashboard at", url)

        prom_port = free_port()
        (work / "prometheus.yml").write_text(
            "global:\n  scrape_interval: 1s\n  scrape_timeout: 1s\n"
            "scrape_configs:\n  - job_name: wingman-dashboard\n"
            f"    static_configs:\n      - targets: ['{target}']\n")
        prom_log = open(work / "prometheus.log", "w")
        procs.append(subprocess.Popen(
            [a.prometheus, f"--config.file={work / 'prometheus.yml'}",
             f"--storage.tsdb.path={work / 'tsdb'}", f"--web.listen-address=127.0.0.1:{prom_port}",
             "--log.level=warn"],
            stdout=prom_log, stderr=subprocess.STDOUT))

        up = wait_for("a successful scrape (up == 1)",
                      lambda: [r for r in query(prom_port, 'up{job="wingman-dashboard"}')
                               if r["value"][1] == "1"], a.timeout)
        print("scraped:", up[0]["metric"])
        episodes = wait_for("wingman_episodes_total",
                            lambda: query(prom_port, 'wingman_episodes_total{run="fixture-run"}'),
                            a.timeout)
        failures = []
        def expect(expr, want):
            got = query(prom_port, expr)
            value = float(got[0]["value"][1]) if got else None
            ok = value is not None and abs(value - want) < 1e-9
            print(("ok   " if ok else "FAIL ") + f"{expr} = {value} (want {want})")
            if not ok:
                failures.append(expr)
        expect('wingman_episodes_total{run="fixture-run"}', 4)
        expect('wingman_episode_return_mean{run="fixture-run"}', 0.5)
        expect('wingman_outcome_rate{run="fixture-run",outcome="goal"}', 0.5)
        expect('wingman_learner_loss{run="fixture-run"}', 0.5)
        expect('wingman_worker_env_steps_per_second{run="fixture-run",worker="1"}', 550)
        expect('wingman_worker_samples_lost_total{run="fixture-run",worker="1"}', 1)
        return 1 if failures or not episodes else 0
    except Exception as e:  # a timeout or a dead process: show the logs
        print("FAIL", e)
        for log in ("dashboard.log", "prometheus.log"):
            if (work / log).exists():
                print(f"--- {log}\n" + (work / log).read_text()[-3000:])
        return 1
    finally:
        for proc in procs:
            proc.terminate()
        for proc in procs:
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
