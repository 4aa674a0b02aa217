#!/usr/bin/env python3
"""Mutation check: plants known bugs, one at a time, and asks that some test fail.

Each mutation is (name, file, original text, replacement, tests). The script keeps a
scratch copy of the repository (tracked and untracked files, no build folder) with a
build folder of its own, so the worktree and its build are never touched; for each
mutation it writes the planted file into the copy, rebuilds only dtvr and dtvr_tests
(incremental: the first run builds everything once), runs the named tests, and puts the
file back. A mutation that no test catches "survives"; the script prints a table and
exits 1 if any did. Not in CI: a full run takes far longer than CI's time (see
docs/testing.md). Usage:

    python3 bench/mutation_check.py [--scratch DIR] [--only NAME,...] [--jobs N]
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# tests: Catch2 filters for dtvr_tests ("[tag]" or a test's name), or "ctest:REGEX" for
# CTest entries that are not Catch2 cases (MPI scripts, two devices).
MUTATIONS = [
    ("slice opacity 1 - exp instead of -expm1", "kernels/slice.cl",
     "-expm1(-sigma * P->slice_spacing / adn)", "(1.0f - exp(-sigma * P->slice_spacing / adn))",
     ["stability: near-transparent transfer function with very fine slicing"]),
    ("light carried through its last half slab by the sample's own extinction", "kernels/slice.cl",
     "return select(sigma, carried, need);", "return sigma;",
     ["default quality: a thick-slice CT head*"]),
    ("light volume opacity 1 - exp instead of -expm1", "kernels/lightvolume.cl",
     "-expm1(-sigma * h)", "(1.0f - exp(-sigma * h))",
     ["stability: the light-volume ray caster*"]),
    ("--device-memory-mb ignored (every brick resident)", "host/slicing/distributed_renderer.cpp",
     "std::move(memory),\n                                    options_.device_memory_cap);",
     "std::move(memory),\n                                    0);",
     ["bricks stream through a device memory cap smaller than the volume"]),
    ("ghost layer one voxel short on the high side", "host/slicing/brick.cpp",
     "std::min(b.voxel_hi[a] + ghost, volume.dims[a])", "std::min(b.voxel_hi[a] + ghost - 1, volume.dims[a])",
     ["[distribution]"]),
    ("pass 2 skips the shadow-map multiply", "host/slicing/brick_renderer.cpp",
     "else multiply_incoming(incoming, lrect, *light.values, stats);", "else (void)lrect;",
     ["[distribution]"]),
    ("bricks composited back to front", "host/slicing/frame_plan.cpp",
     "return visibility_key(bricks[a], eye) < visibility_key(bricks[b], eye);",
     "return visibility_key(bricks[a], eye) > visibility_key(bricks[b], eye);",
     ["[plan]", "[distribution]"]),
    ("over operator with the operands swapped", "comm/compose_backend.cpp",
     "    if (incoming_in_front) {\n      const float t = 1.0f - in[3];",
     "    if (!incoming_in_front) {\n      const float t = 1.0f - in[3];",
     ["[comm]"]),
    # Caught whenever the two measured speeds differ at all. (Ignoring the speeds outright
    # gives the same placement when device 0 is the faster by under ~12%: LPT's ties go
    # to the lower index.)
    ("placement gets the speeds in reverse order", "host/slicing/distributed_renderer.cpp",
     "for (const Worker& w : workers_) worker_speed.push_back(w.speed);",
     "for (const Worker& w : workers_) worker_speed.insert(worker_speed.begin(), w.speed);",
     ["ctest:^two_devices_in_one_process$"]),
    ("gzip's CRC-32 check ignored", "host/io/gzip.cpp",
     "    if (ret != Z_OK) {\n      error = std::string(\"corrupt gzip data (\")",
     "    if (ret == Z_DATA_ERROR && produced_ == expected) return !(ended_ = true);\n"
     "    if (ret != Z_OK) {\n      error = std::string(\"corrupt gzip data (\")",
     ["damaged NRRD*"]),
    ("a failing rank's error line does not name it", "host/cli/main.cpp",
     '("rank " + std::to_string(session.rank) + ": ").c_str()', '""',
     ["ctest:^mpi_render_dead_rank_render_fail$"]),
    ("SIGTERM during a write leaves the temporary", "host/io/atomic_file.cpp",
     "if (in_flight) ::unlink(in_flight_path);", "(void)in_flight;",
     ["SIGINT or SIGTERM during a write removes the temporary and ends the process"]),
    ("translucency with spread split: each brick's light from its own box only", "host/slicing/frame_setup.cpp",
     "const double limit = f.slices.position(last);", "const double limit = f.slices.position(first);",
     ["[plan]", "slicer with scattering and spread: every split renders the single-brick image"]),
]


def run(cmd, cwd, log, timeout=None):
    """Runs cmd, appending its output to the log; returns the exit status (124: timeout)."""
    with open(log, "a") as out:
        out.write("\n$ " + " ".join(cmd) + "\n")
        out.flush()
        try:
            return subprocess.run(cmd, cwd=cwd, stdout=out, stderr=subprocess.STDOUT, timeout=timeout).returncode
        except subprocess.TimeoutExpired:
            return 124


def sync_copy(scratch):
    """Copies the repository's files into the scratch copy, only those that differ (so
    that the incremental build recompiles only what changed)."""
    listed = subprocess.run(["git", "ls-files", "-z", "-co", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, check=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        src, dst = os.path.join(ROOT, rel), os.path.join(scratch, rel)
        if not os.path.isfile(src):
            continue
        with open(src, "rb") as f:
            content = f.read()
        if os.path.isfile(dst):
            with open(dst, "rb") as f:
                if f.read() == content:
                    continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        shutil.copy2(src, dst)


def build(scratch, jobs, log):
    build_dir = os.path.join(scratch, "build")
    if not os.path.isfile(os.path.join(build_dir, "CMakeCache.txt")):
        if run(["cmake", "-S", scratch, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release"], scratch, log):
            return False
    return run(["cmake", "--build", build_dir, "-j", str(jobs), "--target", "dtvr", "dtvr_tests",
                "mpi_render"], scratch, log) == 0


def test(scratch, spec, log):
    """True when the tests of `spec` pass."""
    build_dir = os.path.join(scratch, "build")
    env_cmd = ["env", "POCL_MAX_PTHREAD_COUNT=2"]
    if spec.startswith("ctest:"):
        cmd = ["ctest", "--output-on-failure", "-R", spec[len("ctest:"):]]
        return run(cmd, build_dir, log, timeout=1200) == 0
    cmd = env_cmd + [os.path.join(build_dir, "tests", "dtvr_tests"), spec]
    return run(cmd, build_dir, log, timeout=1200) == 0


def check(scratch, mutation, jobs, log):
    """Returns (verdict, the test that caught it or '', seconds)."""
    name, rel, original, replacement, specs = mutation
    start = time.time()
    path = os.path.join(scratch, rel)
    with open(path) as f:
        text = f.read()
    if text.count(original) != 1:
        return "STALE (text not found once)", "", 0.0
    try:
        with open(path, "w") as f:
            f.write(text.replace(original, replacement))
        if not build(scratch, jobs, log):
            return "caught (build fails)", "", time.time() - start
        for spec in specs:
            if not test(scratch, spec, log):
                return "caught", spec, time.time() - start
        return "SURVIVED", "", time.time() - start
    finally:
        with open(path, "w") as f:
            f.write(text)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scratch", default=os.path.join(ROOT, "build-mutation"),
                        help="the scratch copy, kept between runs (default: build-mutation/)")
    parser.add_argument("--only", default="", help="comma-separated mutation numbers (1-based)")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    os.makedirs(args.scratch, exist_ok=True)
    log = os.path.join(args.scratch, "mutation_check.log")
    open(log, "w").close()
    sync_copy(args.scratch)
    chosen = [int(n) for n in args.only.split(",") if n] or range(1, len(MUTATIONS) + 1)
    print("baseline: building the unmutated copy (log: %s)" % log, flush=True)
    if not build(args.scratch, args.jobs, log):
        sys.exit("the unmutated copy does not build; see " + log)
    survived = 0
    print("%-3s %-52s %-10s %6s  %s" % ("#", "mutation", "verdict", "s", "caught by"))
    for n in chosen:
        verdict, by, seconds = check(args.scratch, MUTATIONS[n - 1], args.jobs, log)
        survived += verdict != "caught" and not verdict.startswith("caught")
        print("%-3d %-52s %-10s %6.0f  %s" % (n, MUTATIONS[n - 1][0], verdict, seconds, by), flush=True)
    build(args.scratch, args.jobs, log)  # leave the copy built as it is
    sys.exit(1 if survived else 0)


if __name__ == "__main__":
    main()
