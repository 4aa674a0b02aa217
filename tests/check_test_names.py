#!/usr/bin/env python3
"""Refuses Catch2 test names that CTest cannot run: catch_discover_tests splits a name
at ';' (a CMake list separator) into entries that match no test case, which used to
pass as "No tests ran" (it escapes ',' '[' ']' itself). Prints each bad name with its
file and line; exits 1 if there is one."""
import pathlib
import re
import sys

NAME = re.compile(r'TEST_CASE\(\s*"((?:[^"\\]|\\.)*)"')


def bad_reason(name):
    if ";" in name:
        return "holds ';' (CTest splits it)"
    return None


def main(folder):
    bad = 0
    for path in sorted(pathlib.Path(folder).rglob("*.cpp")):
        for number, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for name in NAME.findall(line):
                reason = bad_reason(name)
                if reason:
                    print(f"{path}:{number}: test name {name!r} {reason}")
                    bad += 1
    print(f"{bad} test names CTest cannot run")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "tests"))
