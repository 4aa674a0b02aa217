#!/usr/bin/env python3
"""Input-to-display latency and frame rate of `dtvr view` while dragging (issue #12, 6).

For each configuration (scene x rank count) it starts `dtvr view --port 0`, opens the
page in headless Chromium, waits for the first full-quality frame, then drags on the
view canvas: a continuous orbit (the pointer goes round a circle) with Selenium's
ActionChains, pointer moves at ~60 Hz for ~5 s, then releases. Repeated --drags
times. From the page's own timestamps (window.dtvr.frames: t = the patch's
performance.now(), drawnAt, latency = drawnAt - t) it reports per drag:

  fps          interactive frames drawn per second between the first move and the release
  latency      median and p90 of drawnAt - t over those frames (input to display)
  level        the interactive level (scale, spacing factor, image size) most drawn
  release      release to the first full-quality frame drawn after it
  full_ms      that full frame's stats.frame_ms (render only, on the server)

and, to see where the time goes, per interactive frame: the server's stats (shadow,
render, composite, frame_ms), `server` = the frame message's arrival - t (the wait for
the frame loop, render, encode and send), and `page` = drawn - the image's arrival
(decode and draw). Those come from a hook added before the page loads (a wrapper of
WebSocket that timestamps each frame message and image; the page is not changed).

The tables hold the medians over the drags. Writes bench/results/view_latency.json,
.csv and .png (fps and latency per configuration beside the targets: >= 10 fps while
dragging, full frame <= 1.5 s after release), and with --screenshot a 1400x900 picture of
the page on frog after a full frame (docs/images/viewer.png).

Usage: /usr/bin/python3 bench/view_bench.py [--build build] [--drags 3] [--seconds 5]
       [--configs default:1,default:2,frog:1,frog:2] [--bricks2 2,1,1] [--fps 10]
       [--screenshot docs/images/viewer.png] [--out bench/results/view_latency]
       /usr/bin/python3 bench/view_bench.py --chart-from bench/results/view_latency.json
"""
import argparse
import collections
import csv
import json
import math
import os
import re
import signal
import statistics
import subprocess
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOKEN = "viewbench-token-0123456789"
SCENES = {"default": None, "frog": os.path.join(ROOT, "scenes", "frog.json")}
TARGET_FPS = 10.0
TARGET_RELEASE_S = 1.5
MOVES_PER_S = 60
# The duration of each pointer-move action given to ChromeDriver: it adds ~4-5 ms of its
# own per action, so 12 ms gives moves ~16.7 ms apart (60 Hz; measured: move_interval_ms).
ACTION_TICK_MS = 12
URL_LINE = re.compile(r"dtvr view: (http://\S+)")

# Runs before the page's own scripts: every frame message and image on the page's
# WebSocket gets the performance.now() of its arrival, every patch sent its send time,
# every pointer event on #view its time (to check the pace of the synthetic drag).
HOOK = r"""
(() => {
  const bench = window.__bench = {headers: [], sent: [], pointer: [], drawn: [], scenes: []};
  const Native = window.WebSocket;
  function Hooked(url, protocols) {
    const ws = protocols === undefined ? new Native(url) : new Native(url, protocols);
    ws.addEventListener('message', (e) => {
      const now = performance.now();
      if (typeof e.data === 'string') {
        const m = JSON.parse(e.data);
        if (m.type === 'scene') bench.scenes.push(now);
        else if (m.type === 'frame') bench.headers.push({frame: m.frame, quality: m.quality, t: m.t,
          level: m.level, stats: m.stats, width: m.width, height: m.height, metaAt: now});
      } else {
        const h = bench.headers[bench.headers.length - 1];
        if (h && h.imageAt === undefined) { h.imageAt = now; h.bytes = e.data.size; }
      }
    });
    const send = ws.send.bind(ws);
    ws.send = (data) => {
      try { const m = JSON.parse(data); bench.sent.push({at: performance.now(), t: m.t, interactive: m.interactive}); }
      catch (err) {}
      return send(data);
    };
    return ws;
  }
  Hooked.prototype = Native.prototype;
  for (const k of ['CONNECTING', 'OPEN', 'CLOSING', 'CLOSED']) Hooked[k] = Native[k];
  window.WebSocket = Hooked;
  // Captured on the way down and seen again on the way up: between the two the page's
  // own handlers ran (for a move: the orbit, the patch, the panel's refresh).
  let down = null;
  for (const type of ['pointerdown', 'pointermove', 'pointerup']) {
    window.addEventListener(type, (e) => {
      down = performance.now();
      if (e.target && e.target.id === 'view') bench.pointer.push({type, at: down});
    }, true);
    window.addEventListener(type, (e) => {
      const p = bench.pointer[bench.pointer.length - 1];
      if (p && p.at === down) p.handled_ms = performance.now() - down;
    });
  }
})();
"""

# window.dtvr.frames keeps the newest 200; this keeps every record the page makes.
KEEP_ALL_FRAMES = """
const f = window.dtvr.frames;
if (!f.__kept) { f.__kept = true; f.push = function (x) { window.__bench.drawn.push(x);
  return Array.prototype.push.call(this, x); }; }
"""


def percentile(values, p):
    if not values:
        return None
    s = sorted(values)
    k = (len(s) - 1) * p
    lo, hi = math.floor(k), math.ceil(k)
    return s[lo] + (s[hi] - s[lo]) * (k - lo)


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


# ---- the server ----
class Server:
    def __init__(self, build, scene, ranks, bricks2, fps):
        dtvr = os.path.join(build, "dtvr")
        cmd = [dtvr, "view", "--port", "0", "--token", TOKEN, "--fps", str(fps)]
        if scene:
            cmd += ["--scene", scene]
        env = dict(os.environ)
        if ranks > 1:
            cmd = ["mpirun", "-np", str(ranks), "--oversubscribe"] + cmd + ["--bricks", bricks2]
            env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1", POCL_MAX_PTHREAD_COUNT="1")
        else:
            env.update(POCL_MAX_PTHREAD_COUNT="2")
        self.cmd = cmd
        self.proc = subprocess.Popen(cmd, env=env, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True)
        self.stderr = []
        threading.Thread(target=lambda: self.stderr.extend(self.proc.stderr), daemon=True).start()
        self.url = self._read_url()

    def _read_url(self):
        for line in self.proc.stdout:
            m = URL_LINE.search(line)
            if m:
                threading.Thread(target=lambda: [None for _ in self.proc.stdout], daemon=True).start()
                return m.group(1)
        self.proc.wait()
        raise RuntimeError(f"{' '.join(self.cmd)} ended without a URL: {''.join(self.stderr)[-2000:]}")

    def stop(self):
        # mpirun forwards SIGINT; rank 0 ends the view and tells the others.
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


# ---- the browser ----
def browser(width=1400, height=900):
    from selenium import webdriver
    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              f"--window-size={width},{height}"):
        options.add_argument(a)
    from selenium.webdriver.chrome.service import Service
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    driver.execute_cdp_cmd("Page.addScriptToEvaluateOnNewDocument", {"source": HOOK})
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
    return driver


def wait_for(driver, script, timeout, what):
    t0 = time.time()
    while time.time() - t0 < timeout:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.05)
    raise RuntimeError(f"timed out after {timeout} s waiting for {what}")


def open_page(driver, url):
    driver.get(url)
    wait_for(driver, "return window.dtvr && window.dtvr.connected", 60, "the WebSocket")
    driver.execute_script(KEEP_ALL_FRAMES)
    wait_for(driver, "return window.dtvr.frames.some(f => f.quality === 'full')", 300, "the first full frame")


def circle_moves(seconds, radius=120, turns_per_s=0.5):
    """Integer pointer steps round a circle, MOVES_PER_S a second (a user orbiting)."""
    n = int(seconds * MOVES_PER_S)
    steps, x, y = [], 0.0, 0.0
    done_x = done_y = 0
    for i in range(1, n + 1):
        a = 2 * math.pi * turns_per_s * i / MOVES_PER_S
        x, y = radius * math.cos(a) - radius, radius * math.sin(a)
        dx, dy = round(x) - done_x, round(y) - done_y
        done_x += dx
        done_y += dy
        steps.append((dx, dy))
    return steps


def drag(driver, seconds):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    view = driver.find_element(By.ID, "view")
    # duration: each pointer move is one W3C action tick of that length, so ChromeDriver
    # paces the moves (real input events through DevTools), not Python round trips.
    chain = ActionChains(driver, duration=ACTION_TICK_MS)
    chain.move_to_element(view).click_and_hold()
    for dx, dy in circle_moves(seconds):
        chain.move_by_offset(dx, dy)
    chain.release()
    chain.perform()


def collect(driver):
    return driver.execute_script("""
      const b = window.__bench, out = {...b};
      for (const k of Object.keys(b)) b[k] = [];
      return out;""")


def wait_full_after(driver, release_at, timeout=120):
    wait_for(driver, f"return window.__bench.drawn.some(f => f.quality === 'full' && f.drawnAt > {release_at})",
             timeout, "the full frame after the release")


# ---- one drag's numbers ----
def level_key(h):
    return (h["level"]["scale"], h["level"]["spacing_factor"], h["width"], h["height"])


def level_rows(counts):
    return [{"scale": k[0], "spacing_factor": k[1], "width": k[2], "height": k[3], "frames": v}
            for k, v in counts.most_common()]


def where_time_goes(pairs, data):
    """Medians over a drag's interactive frames, each a (drawn record, frame message) pair."""
    hs = [h for _, h in pairs]
    stat = lambda key: median([h["stats"][key] for h in hs])
    return {
        **{k: stat(k) for k in ("frame_ms", "shadow_ms", "render_ms", "composite_ms")},
        "server_ms": median([h["metaAt"] - h["t"] for h in hs if h["t"] is not None]),
        "transfer_ms": median([h["imageAt"] - h["metaAt"] for h in hs if "imageAt" in h]),
        "page_ms": median([f["drawnAt"] - h["imageAt"] for f, h in pairs if "imageAt" in h]),
        "bytes": median([h.get("bytes") for h in hs]),
        # the page's own pointermove handling (orbit, patch, panel refresh)
        "move_handler_ms": median([p.get("handled_ms") for p in data["pointer"] if p["type"] == "pointermove"]),
        # patch sent to its scene echo: the server thread's validation and the round trip
        "echo_ms": median([at - sent["at"] for sent, at in zip(data["sent"], data["scenes"])]),
    }


def frame_sequence(pairs, start):
    """Every frame drawn, in order: what the ladder chose and what it cost."""
    return [{"at_ms": round(f["drawnAt"] - start, 1), "quality": f["quality"],
             "latency_ms": f["latency"] and round(f["latency"], 1), "scale": h["level"]["scale"],
             "spacing_factor": h["level"]["spacing_factor"], "frame_ms": round(h["stats"]["frame_ms"], 1)}
            for f, h in pairs]


def drag_rates(data, moves, during, release_at):
    """The drag's pace (pointer moves, patches) and what the page drew: fps and latency."""
    seconds = (release_at - moves[0]) / 1000
    lat = [f["latency"] for f, _ in during if f["latency"] is not None]
    return {
        "drag_s": seconds,
        "moves": len(moves),
        "move_interval_ms": median([b - a for a, b in zip(moves, moves[1:])]),
        "patches_sent": sum(1 for s in data["sent"] if s["interactive"] and s["at"] <= release_at),
        "frames": len(during),
        "fps": len(during) / seconds,
        "latency_median_ms": median(lat),
        "latency_p90_ms": percentile(lat, 0.9),
    }


def analyse_drag(data, release_at):
    moves = [p["at"] for p in data["pointer"] if p["type"] == "pointermove" and p["at"] <= release_at]
    headers = {h["frame"]: h for h in data["headers"]}
    pairs = [(f, headers[f["frame"]]) for f in data["drawn"] if f["frame"] in headers and f["drawnAt"] > moves[0]]
    during = [(f, h) for f, h in pairs if f["quality"] == "interactive" and f["drawnAt"] <= release_at]
    full, fh = next((f, h) for f, h in pairs if f["quality"] == "full" and f["drawnAt"] > release_at)
    return {
        **drag_rates(data, moves, during, release_at),
        "levels": level_rows(collections.Counter(level_key(h) for _, h in during)),
        "interactive": where_time_goes(during, data),
        "sequence": frame_sequence([p for p in pairs if p[0]["drawnAt"] <= full["drawnAt"]], moves[0]),
        "release_to_full_s": (full["drawnAt"] - release_at) / 1000,
        "full_frame_ms": fh["stats"]["frame_ms"],
        "full_stats": fh["stats"],
        "full_page_ms": full["drawnAt"] - fh["imageAt"] if "imageAt" in fh else None,
        "full_bytes": fh.get("bytes"),
    }


def summarise(name, ranks, drags):
    def m(key, sub=None):
        return median([(d[sub] if sub else d)[key] for d in drags])
    levels = collections.Counter()
    for d in drags:
        for lv in d["levels"]:
            levels[(lv["scale"], lv["spacing_factor"], lv["width"], lv["height"])] += lv["frames"]
    top = levels.most_common(1)[0][0] if levels else (None,) * 4
    return {
        "config": f"{name}, {ranks} rank{'s' if ranks > 1 else ''}", "scene": name, "ranks": ranks,
        "drags": len(drags),
        "fps": m("fps"), "latency_median_ms": m("latency_median_ms"), "latency_p90_ms": m("latency_p90_ms"),
        "release_to_full_s": m("release_to_full_s"), "full_frame_ms": m("full_frame_ms"),
        "move_interval_ms": m("move_interval_ms"),
        "level_scale": top[0], "level_spacing_factor": top[1], "level_width": top[2], "level_height": top[3],
        "level_share": levels.get(top, 0) / max(1, sum(levels.values())),
        **{"interactive_" + k: m(k, "interactive") for k in drags[0]["interactive"]},
    }


def api_info(url):
    import urllib.request
    base = url.split("?")[0].rstrip("/")
    with urllib.request.urlopen(f"{base}/api/info?token={TOKEN}", timeout=30) as r:
        return json.load(r)


def run_config(args, driver, name, ranks):
    server = Server(args.build, SCENES[name], ranks, args.bricks2, args.fps)
    try:
        open_page(driver, server.url)
        info = api_info(server.url)
        time.sleep(1.0)
        collect(driver)
        drags = []
        for i in range(args.drags):
            drag(driver, args.seconds)
            release_at = driver.execute_script(
                "return window.__bench.pointer.filter(p => p.type === 'pointerup').pop().at")
            wait_full_after(driver, release_at)
            time.sleep(0.5)
            d = analyse_drag(collect(driver), release_at)
            drags.append(d)
            lv = d["levels"][0]
            print(f"  {name} {ranks}r drag {i + 1}: {d['fps']:.1f} fps, latency {d['latency_median_ms']:.0f}/"
                  f"{d['latency_p90_ms']:.0f} ms, level {lv['scale']}x{lv['spacing_factor']} "
                  f"{lv['width']}x{lv['height']}, release->full {d['release_to_full_s']:.2f} s "
                  f"(render {d['full_frame_ms']:.0f} ms); moves every {d['move_interval_ms']:.1f} ms",
                  flush=True)
            time.sleep(1.0)
        return {"info": info, "drags": drags, "summary": summarise(name, ranks, drags)}
    finally:
        server.stop()


def screenshot(args, driver):
    from PIL import Image
    server = Server(args.build, SCENES["frog"], 1, args.bricks2, args.fps)
    try:
        open_page(driver, server.url)
        driver.execute_script("""
          const box = document.getElementById('show-stats');
          if (!box.checked) box.click();  // the overlay: what the frame cost
          const tf = document.getElementById('tf');
          if (tf.getBoundingClientRect().bottom > innerHeight) tf.scrollIntoView({block: 'center'});""")
        time.sleep(1.5)  # the overlay and the histogram settle
        os.makedirs(os.path.dirname(os.path.abspath(args.screenshot)), exist_ok=True)
        driver.save_screenshot(args.screenshot)
        print(f"screenshot {args.screenshot}: {Image.open(args.screenshot).size}")
    finally:
        server.stop()


# ---- output ----
CSV_KEYS = ["config", "scene", "ranks", "drags", "fps", "latency_median_ms", "latency_p90_ms", "release_to_full_s",
            "full_frame_ms", "level_scale", "level_spacing_factor", "level_width", "level_height", "level_share",
            "interactive_frame_ms", "interactive_shadow_ms", "interactive_render_ms", "interactive_composite_ms",
            "interactive_server_ms", "interactive_transfer_ms", "interactive_page_ms", "interactive_bytes",
            "interactive_echo_ms", "interactive_move_handler_ms",
            "move_interval_ms"]


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_KEYS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()})


def chart(result, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = [c["summary"] for c in result["configs"]]
    names = [r["config"] for r in rows]
    x = range(len(rows))
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    ax = axes[0]
    bars = ax.bar(x, [r["fps"] for r in rows], color="tab:blue")
    # the level most drawn: what that frame rate bought
    ax.bar_label(bars, [f"{r['fps']:.1f}\n{r['level_width']}×{r['level_height']}" for r in rows], fontsize=7)
    ax.axhline(TARGET_FPS, color="tab:red", linestyle="--", label=f"target {TARGET_FPS:g} fps")
    ax.set_title("frames drawn per second while dragging")
    ax.set_ylabel("fps")
    ax = axes[1]
    med = [r["latency_median_ms"] for r in rows]
    p90 = [r["latency_p90_ms"] for r in rows]
    ax.bar_label(ax.bar([i - 0.2 for i in x], med, width=0.4, label="median", color="tab:green"), fmt="%.0f",
                 fontsize=7)
    ax.bar_label(ax.bar([i + 0.2 for i in x], p90, width=0.4, label="p90", color="tab:olive"), fmt="%.0f",
                 fontsize=7)
    ax.axhline(1000 / TARGET_FPS, color="tab:red", linestyle=":", label="one frame at 10 fps")
    ax.set_title("input to display while dragging")
    ax.set_ylabel("ms")
    ax = axes[2]
    ax.bar_label(ax.bar(x, [r["release_to_full_s"] for r in rows], color="tab:purple",
                        label="release → full frame drawn"), fmt="%.2f", fontsize=7)
    ax.bar(x, [r["full_frame_ms"] / 1000 for r in rows], width=0.4, color="tab:gray",
           label="of which its render (stats.frame_ms)")
    ax.axhline(TARGET_RELEASE_S, color="tab:red", linestyle="--", label=f"target {TARGET_RELEASE_S:g} s")
    ax.set_title("release to full-quality frame")
    ax.set_ylabel("s")
    for ax, where in zip(axes, ("upper right", "upper right", "upper left")):
        ax.set_ylim(0, ax.get_ylim()[1] * 1.35)  # room for the legend above the bars
        ax.set_xticks(list(x))
        ax.set_xticklabels(names, rotation=20, ha="right", fontsize=8)
        ax.legend(fontsize=7, loc=where)
    m = result["machine"]
    fig.suptitle(f"dtvr view, medians of {rows[0]['drags']} drags of {result['seconds']:g} s · {m['nproc']} cores · "
                 f"load {m['load_before']} → {m['load_after']} · {m['date']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def machine(load_before):
    return {"nproc": os.cpu_count(), "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "load_before": load_before, "load_after": " ".join(f"{x:.2f}" for x in os.getloadavg())}


def print_table(rows):
    print(f"{'config':18} {'fps':>5} {'lat50':>6} {'lat90':>6} {'level':>16} {'release':>8} {'full_ms':>8} "
          f"{'i.frame':>8} {'i.server':>8} {'i.page':>7}")
    for r in rows:
        lvl = f"{r['level_scale']}x{r['level_spacing_factor']} {r['level_width']}x{r['level_height']}"
        print(f"{r['config']:18} {r['fps']:5.1f} {r['latency_median_ms']:6.0f} {r['latency_p90_ms']:6.0f} {lvl:>16} "
              f"{r['release_to_full_s']:8.2f} {r['full_frame_ms']:8.0f} {r['interactive_frame_ms']:8.1f} "
              f"{r['interactive_server_ms']:8.1f} {r['interactive_page_ms']:7.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--drags", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--configs", default="default:1,default:2,frog:1,frog:2")
    ap.add_argument("--bricks2", default="2,1,1", help="--bricks of the 2-rank runs")
    ap.add_argument("--fps", type=float, default=TARGET_FPS, help="dtvr view --fps")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results", "view_latency"))
    ap.add_argument("--screenshot", help="also save the page on frog (1400x900) here")
    ap.add_argument("--chart-from", help="only draw the chart of an earlier JSON")
    args = ap.parse_args()
    if args.chart_from:
        with open(args.chart_from) as f:
            chart(json.load(f), os.path.splitext(args.chart_from)[0] + ".png")
        return
    load_before = " ".join(f"{x:.2f}" for x in os.getloadavg())
    driver = browser()
    configs = []
    try:
        if args.screenshot:
            screenshot(args, driver)
        for spec in filter(None, args.configs.split(",")):
            name, ranks = spec.split(":")
            print(f"{name}, {ranks} rank(s)", flush=True)
            c = run_config(args, driver, name, int(ranks))
            c["summary"]["bricks"] = args.bricks2 if int(ranks) > 1 else "1,1,1"
            configs.append(c)
    finally:
        driver.quit()
    result = {"machine": machine(load_before), "seconds": args.seconds, "moves_per_s": MOVES_PER_S,
              "drag": "Selenium ActionChains on #view: pointer down, a circle of radius 120 px at 0.5 turn/s in "
                      f"pointer moves of {ACTION_TICK_MS} ms action ticks (~{MOVES_PER_S} Hz), release",
              "targets": {"fps": TARGET_FPS, "release_to_full_s": TARGET_RELEASE_S}, "configs": configs}
    rows = [c["summary"] for c in configs]
    print_table(rows)
    if not rows:
        return
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out + ".json", "w") as f:
        json.dump(result, f, indent=1)
    write_csv(rows, args.out + ".csv")
    chart(result, args.out + ".png")
    print(f"wrote {args.out}.json, .csv, .png")


if __name__ == "__main__":
    sys.exit(main())
