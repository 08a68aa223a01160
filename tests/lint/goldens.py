#!/usr/bin/env python3
"""No golden file can hold a failure, and no stray variant can widen one.

deal.II's harness compares a test's output with <name>.output and with any
file <name>.output.<anything> (a variant). A golden regenerated from a run
that failed a check or a verdict would hold FAIL, FAILED or NO and pass from
then on; a stray backup such as x.output.orig would be accepted as a second
golden. This test refuses both, and a scene golden (tests/scenes) holding an
error message: a scene test that stops with an error is broken, not blessed
(the expected errors live in tests/errors).
Usage: goldens.py <tests source dir>
"""
import os
import re
import sys

FAILURE = re.compile(r"\bFAIL\b|\bFAILED\b|\bNO\b")


def main():
    root = sys.argv[1]
    problems = []
    goldens = 0
    for folder, _, files in os.walk(root):
        for name in sorted(files):
            path = os.path.join(folder, name)
            shown = os.path.relpath(path, root)
            if re.search(r"\.output\.", name):
                problems.append(shown + ": a variant golden (the harness would accept it too)")
                continue
            if not name.endswith(".output"):
                continue
            goldens += 1
            with open(path, errors="replace") as f:
                for number, line in enumerate(f, 1):
                    scene = os.path.basename(folder) == "scenes"
                    if FAILURE.search(line) or (scene and line.startswith("error:")):
                        problems.append("%s:%d: %s" % (shown, number, line.strip()))
    for p in problems:
        print(p)
    if goldens == 0:
        print("FAIL: no golden files under " + root)
        sys.exit(1)
    if problems:
        print("FAIL: %d golden line(s) or file(s) hold a failure" % len(problems))
        sys.exit(1)
    print("%d goldens, none holds FAIL, FAILED or NO, no variants" % goldens)
    print("PASS")


if __name__ == "__main__":
    main()
