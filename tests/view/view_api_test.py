"""`dtvr view` over plain HTTP and WebSocket, no browser (SPEC §7, /work/view_protocol.md):
the token, the scene and frame API, `dtvr render --scene` of /api/scene against
/api/frame.png, bad and hostile requests, and the WebSocket's patch/frame exchange.
Run by CTest on one process (view_api) and under mpiexec on 3 ranks (view_api_np3).
"""
import http.client
import math
import os
import socket
import struct
import tempfile
import time

import view_harness as vh
from view_harness import TOKEN, WRONG_TOKEN, request, get_json, post_patch

SIZE = 128
FOV_ERROR = "camera.fov_y_deg: expected a number in (0, 180)"
SCENE_WORDS = (b"transfer_function", b"camera", b"volume", b"eye")


# ---------------------------------------------------------------------------- token

def check_token_required(server):
    for path in ("/api/scene", "/", "/viewer.js", "/api/info", "/api/histogram", "/api/frame.png"):
        r = request(server, "GET", path, token=None)
        assert r.status == 401, f"GET {path} without a token: {r}"
        leaked = [w for w in SCENE_WORDS if w in r.body]
        assert not leaked, f"GET {path} without a token: the 401 body holds {leaked}"
    r = request(server, "POST", "/api/scene", body={"camera": {"fov_y_deg": 20}}, token=None)
    assert r.status == 401, f"POST /api/scene without a token: {r}"
    assert get_json(server, "/api/scene")["camera"]["fov_y_deg"] != 20, "a POST without a token changed the scene"


def check_wrong_token(server):
    for path in ("/api/scene", "/", "/api/frame.png"):
        r = request(server, "GET", path, token=WRONG_TOKEN)
        assert r.status == 401, f"GET {path} with a wrong token: {r}"
    r = request(server, "GET", "/api/scene", token=None, headers={"Authorization": "Bearer " + WRONG_TOKEN})
    assert r.status == 401, f"a wrong bearer token: {r}"
    r = request(server, "GET", "/api/scene", token=TOKEN[:-1])
    assert r.status == 401, f"a prefix of the token: {r}"


def check_token_among_parameters(server):
    r = request(server, "GET", f"/api/scene?a=1&token={TOKEN}&b=2", token=None)
    assert r.status == 200, f"the token between other parameters: {r}"
    r = request(server, "GET", f"/api/scene?xtoken={TOKEN}", token=None)
    assert r.status == 401, f"a parameter that only ends in 'token': {r}"


def check_bearer_token(server):
    r = request(server, "GET", "/api/scene", token=None, headers={"Authorization": "Bearer " + TOKEN})
    assert r.status == 200, f"Authorization: Bearer T: {r}"
    assert "camera" in r.json(), "the bearer-token answer is not the scene"


# ---------------------------------------------------------------------------- scene and frames

def assert_complete_scene(scene):
    missing = {"volume", "transfer_function", "camera", "light", "image", "quality"} - set(scene)
    assert not missing, f"/api/scene lacks {sorted(missing)}"
    assert scene["image"]["width"] == SIZE and scene["image"]["height"] == SIZE, \
        f"/api/scene's image is {scene['image']}, not the --size {SIZE}x{SIZE}"
    volume = scene["volume"]
    if "file" in volume:
        assert os.path.isabs(volume["file"]), f"volume.file {volume['file']!r} is not absolute"
        assert os.path.exists(volume["file"]), f"volume.file {volume['file']!r} does not exist"
    else:
        assert "procedural" in volume and "dims" in volume, f"volume is neither a file nor procedural: {volume}"


def check_default_scene(server):
    assert_complete_scene(get_json(server, "/api/scene"))


def check_frame_png(server):
    r = request(server, "GET", "/api/frame.png")
    assert r.status == 200, f"/api/frame.png: {r}"
    assert r.headers.get("content-type") == "image/png", f"content type {r.headers.get('content-type')}"
    frame = int(r.headers["x-dtvr-frame"])  # KeyError if the header is missing
    assert frame >= 1, f"X-Dtvr-Frame {frame}"
    image = vh.decode_image(r.body)
    assert image.size == (SIZE, SIZE), f"the frame is {image.size}, not {SIZE}x{SIZE}"
    jpeg = request(server, "GET", "/api/frame.jpg")
    assert jpeg.status == 200 and jpeg.body[:2] == b"\xff\xd8", f"/api/frame.jpg: {jpeg}"
    assert vh.decode_image(jpeg.body).size == (SIZE, SIZE), "the JPEG has another size"


def check_frame_matches_render(server, dtvr, directory):
    vh.assert_frame_matches_render(server, dtvr, directory, "initial")


def changed_view(scene, degrees=40):
    """A merge patch that turns the camera about the target's vertical axis and replaces
    the transfer function."""
    camera = scene["camera"]
    eye, target = camera["eye"], camera["target"]
    dx, dy = eye[0] - target[0], eye[1] - target[1]
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    new_eye = [target[0] + c * dx - s * dy, target[1] + s * dx + c * dy, eye[2]]
    points = [[0, 0, 0, 0, 0], [0.25, 1, 0.3, 0.1, 0.1], [0.6, 0.2, 1, 0.4, 0.5], [1, 1, 1, 1, 0.9]]
    return {"camera": {"eye": new_eye}, "transfer_function": {"points": points}}


def check_patch_then_render(server, dtvr, directory):
    before = get_json(server, "/api/scene")
    first = int(request(server, "GET", "/api/frame.png").headers["x-dtvr-frame"])
    patch = changed_view(before)
    r = post_patch(server, patch)
    assert r.status == 200, f"POST a good patch: {r}"
    answered = r.json()
    assert max(abs(a - b) for a, b in zip(answered["camera"]["eye"], patch["camera"]["eye"])) < 1e-9, \
        f"the answer's eye {answered['camera']['eye']} is not the patch's {patch['camera']['eye']}"
    assert answered["transfer_function"]["points"] == patch["transfer_function"]["points"], \
        "the transfer function was not replaced"
    assert answered["light"] == before["light"], "a camera/TF patch changed the light"
    assert get_json(server, "/api/scene") == answered, "GET /api/scene differs from the POST's answer"
    frame = vh.assert_frame_matches_render(server, dtvr, directory, "patched")
    assert frame > first, f"the frame number did not grow after a patch ({first} -> {frame})"


def check_bad_patch(server):
    before = get_json(server, "/api/scene")
    r = post_patch(server, {"camera": {"fov_y_deg": 500}})
    assert r.status == 400, f"fov_y_deg 500: {r}"
    assert r.json() == {"error": FOV_ERROR}, f"fov_y_deg 500: body {r.body!r}"
    r = post_patch(server, {"camera": {"eye": [1, 2, 3]}, "no_such_key": 1})
    assert r.status == 400 and "no_such_key" in r.json()["error"], f"an unknown key: {r}"
    assert get_json(server, "/api/scene") == before, "a rejected patch changed the scene"


def check_non_json(server):
    before = get_json(server, "/api/scene")
    for body in ("not json {", '{"camera": ', "[1, 2]", '"text"'):
        r = request(server, "POST", "/api/scene", body=body)
        assert r.status == 400, f"POST {body!r}: {r}"
        assert "error" in r.json(), f"POST {body!r}: no error field in {r.body!r}"
    assert get_json(server, "/api/scene") == before, "a rejected body changed the scene"


def check_routes(server):
    for method, path, status in (("GET", "/no-such-page", 404), ("GET", "/api/nope", 404),
                                 ("GET", "/../../../../etc/passwd", 404), ("PUT", "/api/scene", 405),
                                 ("DELETE", "/api/scene", 405), ("GET", "/", 200), ("GET", "/viewer.js", 200)):
        r = request(server, method, path)
        assert r.status == status, f"{method} {path}: {r.status}, not {status}"
    assert b"root:" not in request(server, "GET", "/../../../../etc/passwd").body, "a path left the page folder"


def check_keep_alive(server):
    connection = http.client.HTTPConnection(server.host, server.port, timeout=60)
    try:
        for path in ("/api/scene", "/api/info", "/api/frame.png", "/api/scene"):
            connection.request("GET", vh.with_token(path))
            r = connection.getresponse()
            r.read()
            assert r.status == 200, f"request {path} on a kept-alive connection: {r.status}"
    finally:
        connection.close()


# ---------------------------------------------------------------------------- hostile clients

def assert_still_serving(server, what):
    r = request(server, "GET", "/api/info", timeout_s=30)
    assert r.status == 200, f"after {what} the server answers {r}"


def check_oversized_body(server):
    size = (1 << 20) + 4096
    head = (f"POST {vh.with_token('/api/scene')} HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            f"Content-Length: {size}\r\n\r\n").encode()
    answer = vh.raw_exchange(server, head + b"{" + b" " * (size - 2) + b"}")
    status = vh.status_of(answer)
    assert answer == b"" or status == 413, f"a body over 1 MiB: {answer[:200]!r}"
    print(f"     body over 1 MiB: {'status 413' if status else 'connection closed'}")
    assert_still_serving(server, "a body over 1 MiB")


def check_malformed_request(server):
    for garbage in (b"\x00\x01\x02\xff garbage \r\n\r\n", b"GET /api/scene HTTP/9.9 nonsense\r\n\r\n",
                    b"GET " + b"/x" * 20000 + b" HTTP/1.1\r\n\r\n"):
        answer = vh.raw_exchange(server, garbage)
        status = vh.status_of(answer)
        assert answer == b"" or status in (400, 413, 431), f"{garbage[:30]!r}...: {answer[:200]!r}"
        assert_still_serving(server, f"the request {garbage[:30]!r}")


def check_dropped_connections(server):
    partial_head = f"GET {vh.with_token('/api/scene')} HTTP/1.1\r\nHost: x\r\n".encode()
    partial_body = (f"POST {vh.with_token('/api/scene')} HTTP/1.1\r\nHost: x\r\nContent-Length: 1000\r\n\r\n"
                    '{"camera": {"fov_y_deg": 2').encode()
    for data in (partial_head, partial_body):
        with socket.create_connection((server.host, server.port), timeout=10) as s:
            s.sendall(data)
        assert_still_serving(server, f"a connection dropped after {data[:20]!r}...")
    # One that leaves while it waits for a frame (a patch makes it wait for a render).
    post_patch(server, {"light": {"ambient": 0.05}})
    with socket.create_connection((server.host, server.port), timeout=10) as s:
        s.sendall(f"GET {vh.with_token('/api/frame.png')} HTTP/1.1\r\nHost: x\r\n\r\n".encode())
    assert request(server, "GET", "/api/frame.png").status == 200, "no frame after a waiting client left"
    # One that stays open and silent must not hold the others up.
    with socket.create_connection((server.host, server.port), timeout=10) as idle:
        idle.sendall(partial_head)
        assert_still_serving(server, "a connection left half-sent")
    assert get_json(server, "/api/scene")["camera"]["fov_y_deg"] != 2, "a dropped POST changed the scene"


# ---------------------------------------------------------------------------- WebSocket

def check_ws_token(server):
    for token in (None, WRONG_TOKEN):
        ws = vh.WebSocket(server, token=token)
        ws.close()
        assert ws.status == 401, f"WebSocket with token {token}: handshake status {ws.status}"
    with vh.WebSocket(server) as ws:
        assert ws.status == 101, f"WebSocket with the token: handshake status {ws.status}"


def assert_frame_message(meta, image):
    assert meta["format"] in ("jpeg", "png"), f"frame format {meta['format']}"
    assert meta["quality"] in ("interactive", "full"), f"frame quality {meta['quality']}"
    decoded = vh.decode_image(image)
    assert decoded.size == (meta["width"], meta["height"]), \
        f"frame {meta['frame']}: image {decoded.size}, meta says {meta['width']}x{meta['height']}"
    assert (meta["full_width"], meta["full_height"]) == (SIZE, SIZE), f"full size {meta['full_width']}"
    return decoded


def check_ws_connect(server):
    with vh.WebSocket(server) as ws:
        first = ws.receive_json()
        assert first.get("type") == "scene", f"the first message is {str(first)[:200]}"
        assert first["scene"] == get_json(server, "/api/scene"), "the scene message is not /api/scene"
        meta, image = ws.next_of_type("frame")
        assert_frame_message(meta, image)


def next_frame(ws, frames, scenes=None):
    meta, image = ws.next_of_type("frame", scenes)
    assert_frame_message(meta, image)
    frames.append(meta)
    return meta, image


def check_ws_interactive_then_full(server):
    frames, scenes = [], []
    with vh.WebSocket(server) as ws:
        scene = ws.next_of_type("scene")["scene"]
        _, initial_image = next_frame(ws, frames)
        patch = changed_view(scene)
        ws.send_json({"type": "patch", "patch": patch, "interactive": True, "t": 1000.5})
        assert ws.next_of_type("scene", scenes)["scene"]["camera"]["eye"] == patch["camera"]["eye"], \
            "the scene message after a patch lacks the new eye"
        meta, _ = next_frame(ws, frames, scenes)
        while meta["t"] != 1000.5:  # a frame already under way may come first
            meta, _ = next_frame(ws, frames, scenes)
        assert meta["quality"] == "interactive", f"a frame of an interactive patch has quality {meta['quality']}"
        assert meta["width"] < meta["full_width"], f"an interactive frame is {meta['width']} wide, not smaller"
        # The release: the server may already have refined the pause, so the end of the
        # drag moves the camera a little further to ask for a frame of its own.
        patch = changed_view(scene, degrees=45)
        ws.send_json({"type": "patch", "patch": patch, "interactive": False, "t": 2000.5})
        meta, image = next_frame(ws, frames, scenes)
        while meta["t"] != 2000.5:
            meta, image = next_frame(ws, frames, scenes)
        assert meta["quality"] == "full", f"the frame of a non-interactive patch has quality {meta['quality']}"
        assert meta["width"] == meta["full_width"], "the full frame is not full size"
        assert vh.max_channel_difference(vh.decode_image(image), vh.decode_image(initial_image)) > 8, \
            "the full frame after the patch looks like the one before it"
    assert get_json(server, "/api/scene")["camera"]["eye"] == patch["camera"]["eye"], "/api/scene lacks the new eye"
    numbers = [f["frame"] for f in frames]
    assert all(a < b for a, b in zip(numbers, numbers[1:])), f"frame numbers do not increase: {numbers}"
    print(f"     frames {numbers}, qualities {[f['quality'][0] for f in frames]}, "
          f"widths {[f['width'] for f in frames]}")


def check_ws_bad_patch(server):
    before = get_json(server, "/api/scene")
    with vh.WebSocket(server) as ws:
        ws.next_of_type("scene")
        ws.send_json({"type": "patch", "patch": {"camera": {"fov_y_deg": 500}}, "interactive": False})
        error = ws.next_of_type("error")
        assert error["message"] == FOV_ERROR, f"the error message is {error['message']!r}"
        ws.send_frame(0x1, b"not json")
        assert "JSON" in ws.next_of_type("error")["message"], "non-JSON text got no JSON error"
        ws.send_json({"type": "nonsense"})
        ws.next_of_type("error")
        # The socket still works after the errors.
        ws.send_json({"type": "patch", "patch": {"light": {"ambient": 0.2}}, "interactive": False})
        assert ws.next_of_type("scene")["scene"]["light"]["ambient"] == 0.2, "a good patch after errors failed"
    after = get_json(server, "/api/scene")
    assert after["camera"] == before["camera"], "a rejected WebSocket patch changed the camera"


def assert_ws_closes_after(server, data, what):
    with vh.WebSocket(server) as ws:
        ws.next_of_type("scene")
        closed = False
        try:
            ws.send_raw(data)
        except OSError:  # closed before it had all of it (the message over 1 MiB)
            closed = True
        end = time.monotonic() + 30
        while not closed and time.monotonic() < end:
            try:
                ws.receive()
            except (vh.WebSocketClosed, ConnectionResetError):
                closed = True
            except socket.timeout:
                break
        assert closed, f"the server kept a WebSocket open after {what}"
    assert_still_serving(server, what)
    with vh.WebSocket(server) as ws:
        assert ws.next_of_type("scene")["type"] == "scene", f"no new WebSocket after {what}"


def check_ws_garbage(server):
    assert_ws_closes_after(server, b"\x81\x05hello", "an unmasked client frame")
    assert_ws_closes_after(server, b"\x83\x80" + os.urandom(4), "a frame with a reserved opcode")
    assert_ws_closes_after(server, b"\xff" * 64, "64 bytes of 0xff")
    ws_oversized = os.urandom(4)
    big = vh.masked_bytes(b"{" + b" " * (1 << 20) + b"}", ws_oversized)
    assert_ws_closes_after(server, b"\x81\xff" + struct.pack("!Q", len(big)) + ws_oversized + big,
                           "a message over 1 MiB")


# ---------------------------------------------------------------------------- info, histogram

def check_info(server, ranks):
    info = get_json(server, "/api/info")
    assert info["ranks"] == ranks, f"/api/info says {info['ranks']} ranks, not {ranks}"
    assert info["bricks"] == [ranks, 1, 1], f"/api/info bricks {info['bricks']}, not [{ranks}, 1, 1]"
    assert len(info["volume"]["dims"]) == 3 and len(info["devices"]) == ranks, f"/api/info: {info}"


def check_histogram(server, voxels=None):
    dims = get_json(server, "/api/info")["volume"]["dims"]
    expected = dims[0] * dims[1] * dims[2]
    if voxels is not None:
        assert expected == voxels, f"/api/info dims {dims} do not make {voxels} voxels"
    histogram = get_json(server, "/api/histogram")
    bins = histogram["bins"]
    assert len(bins) == 256, f"{len(bins)} histogram bins"
    assert all(isinstance(b, int) and b >= 0 for b in bins), "a bin is not a count"
    assert sum(bins) == expected, f"the bins sum to {sum(bins)}, not {expected} voxels"
    assert sum(1 for b in bins if b) > 1, "every voxel in one bin"
    lo, hi = histogram["range"]
    assert lo <= hi, f"range {histogram['range']}"


def check_histogram_counts(server, raw_path):
    """Every voxel of the uint8 file counted in its bin, exactly: under --np the ranks
    count their own slabs and the counts are summed (issue #13), which must give the
    single-process histogram."""
    with open(raw_path, "rb") as f:
        data = f.read()
    lo, hi = get_json(server, "/api/histogram")["range"]
    assert (lo, hi) == (0, 255), f"range [{lo}, {hi}] of a uint8 volume"
    expected = [0] * 256
    for v in data:
        expected[min(int((v - lo) / (hi - lo) * 256), 255)] += 1
    bins = get_json(server, "/api/histogram")["bins"]
    wrong = [(i, b, e) for i, (b, e) in enumerate(zip(bins, expected)) if b != e]
    assert not wrong, f"bins differ from the file's counts (bin, got, expected): {wrong[:5]}"


def check_file_scene(server, dtvr, directory, raw_path):
    scene = get_json(server, "/api/scene")
    assert_complete_scene(scene)
    assert os.path.realpath(scene["volume"]["file"]) == os.path.realpath(raw_path), \
        f"volume.file {scene['volume']['file']!r} is not {raw_path!r}"
    vh.assert_frame_matches_render(server, dtvr, directory, "file_scene")


def main():
    args = vh.test_arguments(__doc__)
    with tempfile.TemporaryDirectory(prefix="dtvr_view_api_") as directory:
        run_checks(args, directory)


def run_checks(args, directory):
    checks = vh.Checks()
    size = ["--size", f"{SIZE}x{SIZE}"]
    if args.np:  # a brick on every rank: the frames are composited across ranks
        size += ["--bricks", f"{args.np},1,1"]
    # --fps 500: a budget no frame meets, so interactive frames take the ladder's smallest level.
    with vh.ViewServer(args.dtvr, size + ["--fps", "500"], args.np, args.mpiexec) as server:
        for name, function, *extra in [
                ("no token: 401, no scene", check_token_required),
                ("wrong token: 401", check_wrong_token),
                ("Authorization: Bearer", check_bearer_token),
                ("the token among other parameters", check_token_among_parameters),
                ("pages, 404 and 405", check_routes),
                ("keep-alive: four requests on one connection", check_keep_alive),
                ("/api/info", check_info, args.np or 1),
                ("/api/scene is a complete scene file", check_default_scene),
                ("/api/frame.png", check_frame_png),
                ("dtvr render of /api/scene = /api/frame.png", check_frame_matches_render, args.dtvr, directory),
                ("... after a camera and TF patch", check_patch_then_render, args.dtvr, directory),
                ("bad patch: 400, scene unchanged", check_bad_patch),
                ("non-JSON body: 400", check_non_json),
                ("body over 1 MiB", check_oversized_body),
                ("malformed requests", check_malformed_request),
                ("dropped connections", check_dropped_connections),
                ("WebSocket token", check_ws_token),
                ("WebSocket connect: scene, then a frame", check_ws_connect),
                ("WebSocket interactive then full", check_ws_interactive_then_full),
                ("WebSocket bad patch: error message", check_ws_bad_patch),
                ("WebSocket protocol violations", check_ws_garbage),
                ("/api/histogram (procedural)", check_histogram),
        ]:
            checks.run(name, function, server, *extra)
        checks.run("the server is still up", _assert_alive, server)
        status = server.stop()
        checks.run("SIGTERM ends the view with status 0", _assert_zero, status, server)
    scene_path, raw_path, voxels = vh.write_test_volume(directory)
    with vh.ViewServer(args.dtvr, ["--scene", scene_path] + size, args.np, args.mpiexec) as server:
        checks.run("a file volume: absolute path, render = frame", check_file_scene, server, args.dtvr, directory,
                   raw_path)
        checks.run("/api/histogram (file)", check_histogram, server, voxels)
        checks.run("/api/histogram (file) counts every voxel in its bin", check_histogram_counts, server, raw_path)
    checks.exit()


def _assert_alive(server):
    assert server.alive(), f"dtvr view ended; stderr:\n{server.stderr()}"


def _assert_zero(status, server):
    assert status == 0, f"dtvr view ended with status {status}; stderr:\n{server.stderr()}"


if __name__ == "__main__":
    main()
