"""Shared pieces of the `dtvr view` tests (SPEC §7): start and stop the server, talk to
it over HTTP and WebSocket, decode its images and compare them with `dtvr render`.

Only the standard library and PIL (Debian's python3-pil), so that the API tests need
nothing beyond what cmake/install_deps.sh installs.
"""
import argparse
import atexit
import base64
import ctypes
import http.client
import io
import json
import os
import re
import selectors
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

from PIL import Image, ImageChops

# 16-256 URL-safe characters (dtvr's --token rule); fixed so that a failing test's
# requests can be replayed by hand.
TOKEN = "dtvr-view-test-token-0123456789"
WRONG_TOKEN = "dtvr-view-test-token-9876543210"
START_TIMEOUT_S = 60
URL_LINE = re.compile(r"^dtvr view: http://([^/:]+):(\d+)/\?token=(\S+)$")


def test_arguments(description, extra=None):
    """The command line every view test takes from CTest (tests/view/CMakeLists.txt)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--dtvr", required=True, help="the dtvr binary")
    parser.add_argument("--mpiexec", default="", help="mpiexec, for --np")
    parser.add_argument("--np", type=int, default=0, help="run the server under mpiexec on N ranks")
    if extra:
        extra(parser)
    return parser.parse_args()


# ---------------------------------------------------------------------------- checks

class Checks:
    """Runs named checks one after the other, prints each verdict, and keeps going after
    a failure so that one run shows every broken thing; exit() fails if any failed."""

    def __init__(self):
        self.failed = []
        self.started = time.monotonic()

    def run(self, name, function, *args):
        t0 = time.monotonic()
        try:
            function(*args)
            print(f"ok   {name} ({time.monotonic() - t0:.1f} s)", flush=True)
        except Exception as e:  # an assertion, or the server not answering at all
            self.failed.append(name)
            print(f"FAIL {name}: {type(e).__name__}: {e}", flush=True)

    def exit(self):
        total = time.monotonic() - self.started
        if self.failed:
            print(f"{len(self.failed)} check(s) failed in {total:.1f} s: {', '.join(self.failed)}")
            sys.exit(1)
        print(f"all checks passed in {total:.1f} s")
        sys.exit(0)


def wait_until(condition, timeout_s, what, interval_s=0.05):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(interval_s)
    raise AssertionError(f"timeout after {timeout_s} s: {what}")


# ---------------------------------------------------------------------------- server

def session_pids(sid):
    """Every live process of the session `sid` (the server, mpiexec's ranks and daemons),
    so that nothing it started outlives the test even if a rank left its process group."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        # After the command: state, ppid, pgrp, session.
        if fields[0] != "Z" and int(fields[3]) == sid:
            pids.append(int(entry))
    return pids


def process_environment(pid):
    try:
        with open(f"/proc/{pid}/environ", "rb") as f:
            pairs = f.read().split(b"\0")
    except OSError:
        return {}
    return dict(p.decode(errors="replace").split("=", 1) for p in pairs if b"=" in p)


def _die_with_parent():
    """In the child before exec: SIGKILL it when the test dies, even by a SIGKILL (a CTest
    timeout) that leaves no time for atexit; mpiexec's ranks then lose their launcher."""
    PR_SET_PDEATHSIG = 1
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


class ViewServer:
    """`dtvr view --port 0 --token TOKEN ARGS`, alone or under mpiexec; start() waits
    for the URL line, stop() ends it and everything it started."""

    _running = []

    def __init__(self, dtvr, args, np=0, mpiexec="", env=None):
        self.dtvr = dtvr
        view = [dtvr, "view", "--port", "0", "--token", TOKEN] + list(args)
        if np:
            if not mpiexec:
                raise AssertionError("--np needs --mpiexec")
            # Local ranks inherit the environment anyway; -x says which ones matter.
            forwarded = []
            for name in ("POCL_MAX_PTHREAD_COUNT", "DTVR_COMM_TIMEOUT"):
                if name in os.environ or name in (env or {}):
                    forwarded += ["-x", name]
            view = [mpiexec, "-np", str(np), "--oversubscribe"] + forwarded + view
        self.command = view
        self.env = dict(os.environ, **(env or {}))
        self.process = None
        self.stderr_file = tempfile.TemporaryFile()
        self.host = self.port = None

    def start(self):
        # A session of its own: stop() can then find every process it started.
        self.process = subprocess.Popen(self.command, stdout=subprocess.PIPE, stderr=self.stderr_file,
                                        env=self.env, start_new_session=True, preexec_fn=_die_with_parent)
        ViewServer._running.append(self)
        line = self._read_url_line()
        match = URL_LINE.match(line)
        if not match or match.group(3) != TOKEN:
            raise AssertionError(f"unexpected first line {line!r}; stderr:\n{self.stderr()}")
        self.host, self.port = match.group(1), int(match.group(2))
        return self

    def _read_url_line(self):
        selector = selectors.DefaultSelector()
        selector.register(self.process.stdout, selectors.EVENT_READ)
        end = time.monotonic() + START_TIMEOUT_S
        line = b""
        while not line.endswith(b"\n"):
            left = end - time.monotonic()
            if left <= 0 or not selector.select(left):
                raise AssertionError(f"no URL line within {START_TIMEOUT_S} s; stderr:\n{self.stderr()}")
            byte = os.read(self.process.stdout.fileno(), 1)
            if not byte:
                self.process.wait()
                raise AssertionError(f"dtvr view ended (status {self.process.returncode}) before its URL "
                                     f"line; stderr:\n{self.stderr()}")
            line += byte
        return line.decode().strip()

    def stderr(self):
        self.stderr_file.seek(0)
        return self.stderr_file.read().decode(errors="replace")

    def alive(self):
        return self.process is not None and self.process.poll() is None

    def rank_pids(self):
        """{rank: pid} of the dtvr processes (Open MPI tells each its rank in the environment)."""
        ranks = {}
        for pid in session_pids(self.process.pid):
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as f:
                    argv = f.read().split(b"\0")
            except OSError:
                continue
            if argv[:2] == [self.dtvr.encode(), b"view"]:
                rank = process_environment(pid).get("OMPI_COMM_WORLD_RANK")
                if rank is not None:
                    ranks[int(rank)] = pid
        return ranks

    def stop(self, grace_s=15):
        """SIGTERM to the serving process (the view ends cleanly: under mpiexec rank 0
        tells the other ranks; mpiexec itself would abort the job on a SIGTERM), then
        SIGKILL whatever of it is left."""
        if self.process is None:
            return None
        if self.process.poll() is None:
            try:
                os.kill(self.rank_pids().get(0, self.process.pid), signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                self.process.wait(grace_s)
            except subprocess.TimeoutExpired:
                pass
        for pid in session_pids(self.process.pid):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.process.wait()
        if self in ViewServer._running:
            ViewServer._running.remove(self)
        return self.process.returncode

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.stop()


@atexit.register
def _stop_every_server():  # also when a test dies of an exception outside a `with`
    for server in list(ViewServer._running):
        server.stop(grace_s=2)


# A SIGTERM to the test goes through sys.exit, so that atexit stops the servers.
signal.signal(signal.SIGTERM, lambda *_: sys.exit("view test: terminated by SIGTERM"))


# ---------------------------------------------------------------------------- HTTP

class Response:
    def __init__(self, status, headers, body):
        self.status, self.headers, self.body = status, headers, body

    def json(self):
        return json.loads(self.body)

    def __repr__(self):
        return f"HTTP {self.status} {self.body[:200]!r}"


def with_token(path, token=TOKEN):
    if token is None:
        return path
    return path + ("&" if "?" in path else "?") + "token=" + token


def request(server, method, path, body=None, token=TOKEN, headers=None, timeout_s=120):
    connection = http.client.HTTPConnection(server.host, server.port, timeout=timeout_s)
    try:
        if isinstance(body, (dict, list)):
            body = json.dumps(body)
        connection.request(method, with_token(path, token), body=body, headers=headers or {})
        r = connection.getresponse()
        return Response(r.status, {k.lower(): v for k, v in r.getheaders()}, r.read())
    finally:
        connection.close()


def get_json(server, path):
    r = request(server, "GET", path)
    assert r.status == 200, f"GET {path}: {r}"
    return r.json()


def post_patch(server, patch):
    return request(server, "POST", "/api/scene", body=patch, headers={"Content-Type": "application/json"})


def raw_exchange(server, data, timeout_s=30):
    """Sends bytes as they are and returns what comes back until the server closes
    (b"" if it closed at once or reset the connection)."""
    with socket.create_connection((server.host, server.port), timeout=timeout_s) as s:
        try:
            s.sendall(data)
            s.shutdown(socket.SHUT_WR)
            chunks = []
            while True:
                chunk = s.recv(65536)
                if not chunk:
                    break
                chunks.append(chunk)
            return b"".join(chunks)
        except TimeoutError:
            raise AssertionError(f"the server neither answered nor closed within {timeout_s} s")
        except OSError:  # reset, or already closed when we shut our side
            return b""


def status_of(raw_response):
    match = re.match(rb"HTTP/1\.[01] (\d{3})", raw_response)
    return int(match.group(1)) if match else None


# ---------------------------------------------------------------------------- WebSocket

def masked_bytes(payload, mask):
    """RFC 6455 masking (XOR with the 4-byte key repeated), as one big-integer XOR:
    a byte loop would take seconds for the 1 MiB message of the tests."""
    n = len(payload)
    key = (mask * (n // 4 + 1))[:n]
    return (int.from_bytes(payload, "big") ^ int.from_bytes(key, "big")).to_bytes(n, "big")


class WebSocketClosed(Exception):
    pass


class WebSocket:
    """A minimal RFC 6455 client for these tests only (no extensions, no TLS): the
    handshake, masked text frames out, text/binary frames in. It can also send bytes
    that break the protocol, which a full client library would not."""

    def __init__(self, server, token=TOKEN, timeout_s=60):
        self.sock = socket.create_connection((server.host, server.port), timeout=timeout_s)
        self.buffer = b""
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET {with_token('/api/ws', token)} HTTP/1.1\r\nHost: {server.host}:{server.port}\r\n"
                           f"Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
                           "Sec-WebSocket-Version: 13\r\n\r\n").encode())
        head = self._read_until(b"\r\n\r\n")
        self.status = status_of(head)

    def close(self):
        self.sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _read_until(self, marker):
        while marker not in self.buffer:
            self._fill()
        head, self.buffer = self.buffer.split(marker, 1)
        return head + marker

    def _fill(self):
        chunk = self.sock.recv(65536)
        if not chunk:
            raise WebSocketClosed("the server closed the connection")
        self.buffer += chunk

    def _take(self, n):
        while len(self.buffer) < n:
            self._fill()
        data, self.buffer = self.buffer[:n], self.buffer[n:]
        return data

    def send_raw(self, data):
        self.sock.sendall(data)

    def send_frame(self, opcode, payload):
        mask = os.urandom(4)
        n = len(payload)
        if n < 126:
            head = struct.pack("!BB", 0x80 | opcode, 0x80 | n)
        elif n < 1 << 16:
            head = struct.pack("!BBH", 0x80 | opcode, 0x80 | 126, n)
        else:
            head = struct.pack("!BBQ", 0x80 | opcode, 0x80 | 127, n)
        self.send_raw(head + mask + masked_bytes(payload, mask))

    def send_json(self, message):
        self.send_frame(0x1, json.dumps(message).encode())

    def _read_frame(self):
        b0, b1 = self._take(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack("!H", self._take(2))[0]
        elif n == 127:
            n = struct.unpack("!Q", self._take(8))[0]
        mask = self._take(4) if b1 & 0x80 else None
        payload = self._take(n)
        if mask:
            payload = masked_bytes(payload, mask)
        return bool(b0 & 0x80), b0 & 0x0F, payload

    def receive(self):
        """The next message: ("text", str) or ("binary", bytes); raises WebSocketClosed
        on a close frame or a dropped connection."""
        kind, parts = None, []
        while True:
            fin, opcode, payload = self._read_frame()
            if opcode == 0x8:
                code = struct.unpack("!H", payload[:2])[0] if len(payload) >= 2 else None
                raise WebSocketClosed(f"close frame, code {code}")
            if opcode == 0x9:
                self.send_frame(0xA, payload)
                continue
            if opcode == 0xA:
                continue
            if opcode in (0x1, 0x2):
                kind = "text" if opcode == 0x1 else "binary"
            parts.append(payload)
            if fin:
                data = b"".join(parts)
                return (kind, data.decode()) if kind == "text" else (kind, data)

    def receive_json(self):
        kind, data = self.receive()
        assert kind == "text", f"expected a text message, got {kind} ({len(data)} bytes)"
        return json.loads(data)

    def next_of_type(self, type_, seen=None):
        """Reads messages until one of `type_`; the ones skipped go to `seen`. A frame
        message comes back with its image: (meta, bytes)."""
        while True:
            message = self.receive_json()
            if message.get("type") == "frame":
                kind, image = self.receive()
                assert kind == "binary", f"frame {message.get('frame')}: the next message is {kind}, not the image"
                if type_ == "frame":
                    return message, image
                message = dict(message, image=image)
            elif message.get("type") == type_:
                return message
            if seen is not None:
                seen.append(message)


# ---------------------------------------------------------------------------- images

def decode_image(data):
    image = Image.open(io.BytesIO(data))
    image.load()
    return image.convert("RGBA")


def max_channel_difference(a, b):
    assert a.size == b.size, f"image sizes differ: {a.size} vs {b.size}"
    return max(high for _, high in ImageChops.difference(a, b).getextrema())


def distinct_colours(image):
    return len(image.getcolors(maxcolors=1 << 24) or [])


def render_scene(dtvr, scene, directory, name="rendered"):
    """`dtvr render --scene` of a scene file (as served by /api/scene), decoded."""
    scene_path = os.path.join(directory, name + ".json")
    out_path = os.path.join(directory, name + ".png")
    with open(scene_path, "w") as f:
        json.dump(scene, f)
    result = subprocess.run([dtvr, "render", "--scene", scene_path, "--out", out_path],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"dtvr render --scene failed ({result.returncode}): {result.stderr.strip()}"
    with open(out_path, "rb") as f:
        return decode_image(f.read())


def assert_frame_matches_render(server, dtvr, directory, name):
    """SPEC §7: /api/scene rendered by `dtvr render` equals /api/frame.png within 8-bit
    rounding. Returns the frame's number."""
    frame = request(server, "GET", "/api/frame.png")
    assert frame.status == 200, f"/api/frame.png: {frame}"
    scene = get_json(server, "/api/scene")
    served = decode_image(frame.body)
    rendered = render_scene(dtvr, scene, directory, name)
    difference = max_channel_difference(served, rendered)
    assert difference <= 1, f"/api/frame.png and dtvr render --scene differ by {difference} (8-bit) in a channel"
    assert distinct_colours(served) > 1, "the frame is one flat colour: nothing was rendered"
    return int(frame.headers["x-dtvr-frame"])


def write_test_volume(directory):
    """A small .raw volume (a soft ball with a brighter core) and a scene that names it
    by a relative path, so that the server has to make the path absolute."""
    nx, ny, nz = 40, 36, 32
    data = bytearray()
    for z in range(nz):
        for y in range(ny):
            for x in range(nx):
                r = ((x - nx / 2) ** 2 + (y - ny / 2) ** 2 + (z - nz / 2) ** 2) ** 0.5
                data.append(max(0, min(255, int(255 - 16 * r))))
    with open(os.path.join(directory, "ball.raw"), "wb") as f:
        f.write(bytes(data))
    scene = {
        "volume": {"file": "ball.raw", "dims": [nx, ny, nz], "type": "uint8"},
        "transfer_function": {"points": [[0, 0, 0, 0, 0], [0.3, 0.2, 0.5, 1, 0.05], [0.7, 1, 0.6, 0.2, 0.4],
                                         [1, 1, 1, 1, 0.8]]},
        "camera": {"projection": "perspective", "eye": [30, -90, 40], "target": [0, 0, 0], "up": [0, 0, 1],
                   "fov_y_deg": 35},
        "light": {"direction": [0.3, -0.5, 0.8], "ambient": 0.1},
        "image": {"width": 128, "height": 128, "background": [0.1, 0.1, 0.15, 1]},
    }
    scene_path = os.path.join(directory, "ball.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f)
    return scene_path, os.path.join(directory, "ball.raw"), nx * ny * nz
