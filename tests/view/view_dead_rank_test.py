"""A render rank of `mpirun -np 3 dtvr view` killed (SIGKILL) after the first frame: the
next render must end the whole job within 60 s with a non-zero status and a line that
says so (dtvr's `dtvr: error:` or mpirun's report naming the rank), and the open
WebSocket must get {"type": "fatal"} or be closed, not hang.
"""
import os
import signal
import subprocess
import threading
import time

import view_harness as vh
from view_harness import get_json, post_patch

END_WITHIN_S = 60
RANK_LINE = ("dtvr: error:", "rank 1")


def watch_websocket(ws, outcome):
    """Records how the WebSocket ends: its fatal message, or that it was closed."""
    try:
        outcome["fatal"] = ws.next_of_type("fatal").get("message", "")
    except TimeoutError:
        pass  # neither: the check below fails
    except (vh.WebSocketClosed, OSError) as e:
        outcome["closed"] = str(e)


def kill_rank(server, rank):
    pids = vh.wait_until(lambda: server.rank_pids() if len(server.rank_pids()) == 3 else None, 30,
                         "three dtvr view ranks")
    os.kill(pids[rank], signal.SIGKILL)
    return pids[rank]


def main():
    args = vh.test_arguments(__doc__)
    assert args.np == 3, "run with --np 3"
    checks = vh.Checks()
    server = vh.ViewServer(args.dtvr, ["--size", "96x96", "--bricks", "3,1,1"], args.np, args.mpiexec, env={"DTVR_COMM_TIMEOUT": "10"})
    with server:
        assert vh.request(server, "GET", "/api/frame.png").status == 200, "no first frame"
        ws = vh.WebSocket(server)
        ws.next_of_type("scene")
        outcome = {}
        watcher = threading.Thread(target=watch_websocket, args=(ws, outcome), daemon=True)
        watcher.start()
        victim = kill_rank(server, 1)
        killed_at = time.monotonic()
        print(f"     killed rank 1 (pid {victim})")
        scene = get_json(server, "/api/scene")
        eye = [x * 1.1 for x in scene["camera"]["eye"]]
        try:
            ws.send_json({"type": "patch", "patch": {"camera": {"eye": eye}}, "interactive": False, "t": 1.0})
            post_patch(server, {"camera": {"fov_y_deg": scene["camera"]["fov_y_deg"] * 0.9}})
        except OSError as e:  # mpirun may already have ended the job
            print(f"     the patch did not get through: {e}")
        try:
            server.process.wait(END_WITHIN_S)
        except subprocess.TimeoutExpired:
            pass  # the first check below says so
        elapsed = time.monotonic() - killed_at
        status = server.process.poll()
        watcher.join(10)
        stderr = server.stderr()

        def ended_in_time():
            assert status is not None, f"the job still runs {END_WITHIN_S} s after rank 1 died"
            print(f"     the job ended {elapsed:.1f} s after the kill, status {status}")

        def non_zero():
            assert status not in (None, 0), f"the job ended with status {status}"

        def says_why():
            lines = [l for l in stderr.splitlines() if any(k in l for k in RANK_LINE)]
            assert lines, f"stderr names neither a dtvr error nor rank 1:\n{stderr}"
            print(f"     stderr: {lines[0].strip()}")

        def websocket_told():
            assert outcome, "the WebSocket neither got a fatal message nor was closed"
            print(f"     WebSocket: {'fatal: ' + outcome['fatal'] if 'fatal' in outcome else 'closed (' + outcome['closed'] + ')'}")

        checks.run("the job ends within 60 s", ended_in_time)
        checks.run("with a non-zero status", non_zero)
        checks.run("stderr says why", says_why)
        checks.run("the WebSocket got fatal or was closed", websocket_told)
        ws.close()
    checks.exit()


if __name__ == "__main__":
    main()
