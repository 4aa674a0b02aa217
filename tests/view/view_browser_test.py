"""The viewer page of `dtvr view` in headless Chromium, driven by Selenium (SPEC §7):
it loads with the token and draws a frame, a drag on the view orbits the camera, a
click on the transfer-function editor adds a point, and after the page settles the
served scene renders to the served frame. The page's window.dtvr (host/view/page/
viewer.js) tells when frames have arrived.

Chromium, chromedriver and python3-selenium come from cmake/install_deps.sh; without
them this test fails (it does not skip), so that CI cannot pass without running it.
"""
import base64
import importlib.util
import shutil
import sys
import tempfile
import time

from PIL import Image

import view_harness as vh
from view_harness import get_json

SIZE = 160
CHROMIUM = "/usr/bin/chromium"
CHROMEDRIVER = "/usr/bin/chromedriver"
PAGE_TIMEOUT_S = 60


def require_browser():
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not shutil.which(p)]
    if importlib.util.find_spec("selenium") is None:
        missing.append("python3-selenium")
    if missing:
        print(f"FAIL: the browser test needs {', '.join(missing)} (Debian packages chromium, chromium-driver, "
              "python3-selenium; cmake/install_deps.sh installs them)")
        sys.exit(1)


def start_browser():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for argument in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--window-size=1280,900"):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


class Page:
    def __init__(self, driver, server):
        self.driver, self.server = driver, server

    def js(self, script, *args):
        return self.driver.execute_script(script, *args)

    def wait(self, condition, what, timeout_s=PAGE_TIMEOUT_S):
        return vh.wait_until(lambda: self.js("try { return " + condition + "; } catch (e) { return false; }"),
                             timeout_s, what)

    def last_frame(self):
        return self.js("return dtvr.frames.length ? dtvr.frames[dtvr.frames.length - 1] : null")

    def settle(self, after_frame, quiet_s=1.0):
        """Waits for a full frame newer than `after_frame`, then until no frame has come
        for `quiet_s`; returns the last frame. Where the last is an interactive one (a full
        frame of an earlier request came first, and this request's full frame takes longer
        than `quiet_s` to render: the default scene is pre-integrated, 1.4-1.9x a frame),
        it waits for a full frame after that one, within the page timeout: a page that
        never refines to full still fails."""
        deadline = time.monotonic() + PAGE_TIMEOUT_S
        while True:
            self.wait(f"dtvr.frames.some(f => f.frame > {after_frame} && f.quality === 'full')",
                      f"a full frame after frame {after_frame}", max(0.1, deadline - time.monotonic()))
            count = -1
            while count != self.js("return dtvr.frames.length"):
                count = self.js("return dtvr.frames.length")
                time.sleep(quiet_s)
            frame = self.last_frame()
            if frame["quality"] == "full" or time.monotonic() > deadline:
                break
            after_frame = frame["frame"]
        assert frame["quality"] == "full", f"the page settled on a frame of quality {frame['quality']}"
        return frame

    def canvas_image(self):
        """The #view canvas's pixels (getImageData), as a PIL image."""
        data = self.js("""
            const c = document.getElementById('view');
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            let s = ''; for (let i = 0; i < d.length; i++) s += String.fromCharCode(d[i]);
            return [c.width, c.height, btoa(s)];""")
        return Image.frombytes("RGBA", (data[0], data[1]), base64.b64decode(data[2]))


def check_loads(page, url):
    page.driver.get(url)
    page.wait("window.dtvr && dtvr.connected && dtvr.info && dtvr.frames.length > 0", "the first frame drawn")
    page.settle(0)
    canvas = page.canvas_image()
    assert canvas.size == (SIZE, SIZE), f"the canvas is {canvas.size}, not {SIZE}x{SIZE}"
    assert vh.distinct_colours(canvas) > 1, "the canvas is one flat colour"
    assert page.js("return dtvr.shownError") is None, f"the page shows an error: {page.js('return dtvr.shownError')}"


def check_drag_orbits(page):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    camera = get_json(page.server, "/api/scene")["camera"]
    before_pixels = page.canvas_image().tobytes()
    before_frame = page.last_frame()["frame"]
    view = page.driver.find_element(By.ID, "view")
    (ActionChains(page.driver).move_to_element(view).click_and_hold()
     .move_by_offset(30, 0).pause(0.2).move_by_offset(30, 10).pause(0.2).release().perform())
    frame = page.settle(before_frame)
    qualities = page.js(f"return dtvr.frames.filter(f => f.frame > {before_frame}).map(f => f.quality)")
    after = get_json(page.server, "/api/scene")["camera"]
    assert after["eye"] != camera["eye"], "a drag on the view did not move the server's camera"
    assert after["target"] == camera["target"], "an orbit moved the target"
    assert page.canvas_image().tobytes() != before_pixels, "the canvas did not change after the drag"
    print(f"     drag: frames {before_frame}..{frame['frame']}, qualities {qualities}")


def check_tf_edit(page):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    points = get_json(page.server, "/api/scene")["transfer_function"]["points"]
    before_pixels = page.canvas_image().tobytes()
    before_frame = page.last_frame()["frame"]
    before_png = vh.decode_image(vh.request(page.server, "GET", "/api/frame.png").body)
    tf = page.driver.find_element(By.ID, "tf")
    # Right of the centre and high: a point of high opacity away from the curve.
    ActionChains(page.driver).move_to_element_with_offset(tf, 40, -50).click().perform()
    page.settle(before_frame)
    after = get_json(page.server, "/api/scene")["transfer_function"]["points"]
    assert len(after) == len(points) + 1, f"a click on #tf made {len(after)} points from {len(points)}"
    assert all(a[0] <= b[0] for a, b in zip(after, after[1:])), f"TF x not sorted: {after}"
    after_png = vh.decode_image(vh.request(page.server, "GET", "/api/frame.png").body)
    assert vh.max_channel_difference(before_png, after_png) > 0, "the frame did not change after a TF edit"
    assert page.canvas_image().tobytes() != before_pixels, "the canvas did not change after the TF edit"


def check_settled_render(page, dtvr, directory):
    page.settle(page.last_frame()["frame"] - 1)
    page_scene = page.js("return dtvr.serverScene")
    assert page_scene == get_json(page.server, "/api/scene"), "the page's server scene is not /api/scene"
    frame = vh.assert_frame_matches_render(page.server, dtvr, directory, "browser")
    assert page.last_frame()["frame"] == frame, f"the page shows frame {page.last_frame()['frame']}, not {frame}"
    served = vh.decode_image(vh.request(page.server, "GET", "/api/frame.png").body)
    difference = vh.max_channel_difference(page.canvas_image(), served)
    assert difference <= 1, f"the canvas differs from /api/frame.png by {difference} (8-bit) in a channel"


def check_console(page):
    severe = [e for e in page.driver.get_log("browser") if e["level"] == "SEVERE"]
    assert not severe, f"console errors: {severe}"


def main():
    args = vh.test_arguments(__doc__)
    require_browser()
    checks = vh.Checks()
    server = vh.ViewServer(args.dtvr, ["--size", f"{SIZE}x{SIZE}"], args.np, args.mpiexec)
    with tempfile.TemporaryDirectory(prefix="dtvr_view_browser_") as directory, server:
        driver = start_browser()
        try:
            page = Page(driver, server)
            url = f"http://{server.host}:{server.port}/?token={vh.TOKEN}"
            checks.run("the page loads and draws a frame", check_loads, page, url)
            checks.run("a drag orbits the camera", check_drag_orbits, page)
            checks.run("a TF click adds a point and changes the frame", check_tf_edit, page)
            checks.run("settled: dtvr render of /api/scene = /api/frame.png = the canvas", check_settled_render, page,
                       args.dtvr, directory)
            checks.run("no console errors", check_console, page)
        finally:
            driver.quit()
    checks.exit()


if __name__ == "__main__":
    main()
