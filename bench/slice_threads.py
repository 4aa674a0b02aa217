#!/usr/bin/env python3
"""What each PoCL thread does while dtvr-micro's slice kernels run: the one-slice launch
that the eye_slice case times (buffers restored, host wait, one launch, wait) against a
run of consecutive slices as a frame queues them (the slice_run case). dtvr-slice-threads
prints each timed launch's start and end (the device's profiling clock); `perf record`
traces the scheduler's switches and wake-ups (CLOCK_MONOTONIC) meanwhile. PoCL's clock is
offset from perf's: the offset is the one that puts every launch's end right before the
host thread's wake-up (the host waits on the launch, or on a run's last one). Per launch window it reports each
worker's time on a core, how late after the start it first got one, and the time both
were on a core; medians over the launches (a run's window: its first start to last end).

Usage: /usr/bin/python3 bench/slice_threads.py BUILD_DIR [--count 40] [--type uint8] [--json OUT]
Needs perf with the sched tracepoints (root or perf_event_paranoid <= -1); run it with
POCL_MAX_PTHREAD_COUNT=2 (the default on 2 cores).
"""
import argparse
import bisect
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

EVENT = re.compile(r"\s*(\d+)/(\d+)\s+\[(\d+)\]\s+([\d.]+):\s+sched:(\w+):(.*)")


def trace(tool, args):
    """(launch windows in ns, scheduler events) of one dtvr-slice-threads run."""
    with tempfile.TemporaryDirectory() as tmp:
        data = os.path.join(tmp, "sched.data")
        out = subprocess.run(["perf", "record", "-q", "-e", "sched:sched_switch", "-e", "sched:sched_wakeup", "-k",
                              "CLOCK_MONOTONIC", "-a", "-o", data, tool] + args,
                             check=True, capture_output=True, text=True).stdout
        script = subprocess.run(["perf", "script", "-i", data, "-F", "pid,tid,cpu,time,event,trace"], check=True,
                                capture_output=True, text=True).stdout
    pid = int(re.search(r"^pid (\d+)", out, re.M).group(1))
    windows = [(int(a), int(b)) for a, b in re.findall(r"^launch (\d+) (\d+)", out, re.M)]
    return pid, windows, script


def on_cpu_intervals(script, pid):
    """{tid: [(start us, end us)]} of the process's threads, and the host thread's wake-ups (us)."""
    runs, oncpu, wakes, threads = {}, {}, [], set()
    for line in script.splitlines():
        m = EVENT.match(line)
        if not m:
            continue
        cpu, t, ev, rest = int(m.group(3)), round(float(m.group(4)) * 1e6), m.group(5), m.group(6)
        if ev == "sched_wakeup":
            if re.search(r"\bpid=%d\b" % pid, rest):
                wakes.append(t)
            continue
        prev = int(re.search(r"prev_pid=(\d+)", rest).group(1))
        nxt = int(re.search(r"next_pid=(\d+)", rest).group(1))
        if int(m.group(1)) == pid:
            threads.add(prev)
        if cpu in oncpu:
            runs.setdefault(oncpu[cpu][0], []).append((oncpu[cpu][1], t))
        oncpu[cpu] = (nxt, t)
    return {k: v for k, v in runs.items() if k in threads}, sorted(wakes)


def clock_offset(ends_us, wakes):
    """PoCL clock + offset = perf clock: the offset minimizing the median gap from a launch's
    end to the host's next wake-up (searched at 10 us, then 1 us)."""
    def gap(off):
        d = []
        for e in ends_us:
            i = bisect.bisect_left(wakes, e + off)
            d.append(wakes[i] - (e + off) if i < len(wakes) else 1e12)
        return statistics.median(d)
    lo, hi = int(wakes[0] - ends_us[-1]) - 1000, int(wakes[-1] - ends_us[0]) + 1000
    best = min(range(lo, hi, 10), key=gap)
    best = min(range(best - 10, best + 11), key=gap)
    return best, gap(best)


def overlap(intervals, s, e):
    return sum(max(0, min(b, e) - max(a, s)) for a, b in intervals)


def both_on_cpu(a, b, s, e):
    """Time in [s, e) that intervals a and b overlap (each list sorted, non-overlapping)."""
    clipped = lambda iv: [(max(x, s), min(y, e)) for x, y in iv if y > s and x < e]
    a, b = clipped(a), clipped(b)
    i = j = total = 0
    while i < len(a) and j < len(b):
        total += max(0, min(a[i][1], b[j][1]) - max(a[i][0], b[j][0]))
        if a[i][1] < b[j][1]:
            i += 1
        else:
            j += 1
    return total


def perf_windows(windows, wakes, per_window):
    """The launch windows in perf's clock (us), a run's launches merged into one window;
    and the fitted clock offset with its median end-to-wake-up gap."""
    us = [(a / 1e3, b / 1e3) for a, b in windows]
    # The host waits on each launch (single) or on each run's last one.
    off, gap = clock_offset([e for _, e in us][per_window - 1::per_window], wakes)
    us = [(a + off, b + off) for a, b in us]
    if per_window > 1:  # a run: first start to last end of each group of launches
        us = [(us[i][0], us[i + per_window - 1][1]) for i in range(0, len(us) - per_window + 1, per_window)]
    return us[2:], off, gap  # the first windows overlap start-up work


def window_row(runs, workers, s, e):
    w = [runs.get(t, []) for t in workers]
    first = [min([max(a, s) for a, b in iv if b > s and a < e] or [e]) - s for iv in w]
    return {"window_ms": (e - s) / 1e3,
            "worker_on_cpu_ms": [overlap(iv, s, e) / 1e3 for iv in w],
            "worker_first_on_cpu_ms": [f / 1e3 for f in first],
            "both_on_cpu_ms": both_on_cpu(w[0], w[1], s, e) / 1e3 if len(w) == 2 else 0.0}


def summary(rows):
    med = lambda f: statistics.median(f(r) for r in rows)
    return {"windows": len(rows), "median_window_ms": med(lambda r: r["window_ms"]),
            "median_busier_worker_ms": med(lambda r: max(r["worker_on_cpu_ms"])),
            "median_idler_worker_ms": med(lambda r: min(r["worker_on_cpu_ms"])),
            "median_later_first_on_cpu_ms": med(lambda r: max(r["worker_first_on_cpu_ms"])),
            "median_both_on_cpu_ms": med(lambda r: r["both_on_cpu_ms"]),
            "both_on_cpu_fraction": sum(r["both_on_cpu_ms"] for r in rows) / sum(r["window_ms"] for r in rows)}


def analyse(pid, windows, script, per_window):
    runs, wakes = on_cpu_intervals(script, pid)
    us, off, gap = perf_windows(windows, wakes, per_window)
    # The workers: the two threads other than the host with the most time inside the windows.
    busy = {tid: sum(overlap(iv, s, e) for s, e in us) for tid, iv in runs.items() if tid != pid}
    workers = sorted(busy, key=busy.get, reverse=True)[:2]
    rows = [window_row(runs, workers, s, e) for s, e in us]
    return dict(summary(rows), clock_offset_us=off, end_to_wakeup_us=gap, rows=rows)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("build")
    p.add_argument("--count", type=int, default=40)
    p.add_argument("--type", default="uint8")
    p.add_argument("--json", default=None)
    a = p.parse_args()
    tool = os.path.join(a.build, "bench", "dtvr-slice-threads")
    load_before = os.getloadavg()
    result = {"command": " ".join(["/usr/bin/python3", "bench/slice_threads.py"] + sys.argv[1:]),
              "POCL_MAX_PTHREAD_COUNT": os.environ.get("POCL_MAX_PTHREAD_COUNT", ""),
              "load_average_before": load_before, "cases": {}}
    cases = {"single eye_slice launch": (["single"], 1),
             "run, post-classified": (["run"], 32), "run, pre-integrated": (["run", "--preintegrated"], 32)}
    print(f"{'case':26} {'window ms':>9} {'busier':>7} {'idler':>7} {'later on':>8} {'both on':>8} {'both':>6}")
    for name, (args, per_window) in cases.items():
        count = a.count if per_window == 1 else max(3, a.count // 8)
        r = analyse(*trace(tool, args + ["--type", a.type, "--count", str(count)]), per_window)
        result["cases"][name] = r
        print(f"{name:26} {r['median_window_ms']:9.3f} {r['median_busier_worker_ms']:7.3f} "
              f"{r['median_idler_worker_ms']:7.3f} {r['median_later_first_on_cpu_ms']:8.3f} "
              f"{r['median_both_on_cpu_ms']:8.3f} {100 * r['both_on_cpu_fraction']:5.1f}%")
    result["load_average_after"] = os.getloadavg()
    print("(ms per window, medians: the busier / idler worker's time on a core, how late the later one first got "
          "a core, the time both were on one; both: that share of all window time)")
    print(f"load average before {load_before[0]:.2f}, after {result['load_average_after'][0]:.2f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
