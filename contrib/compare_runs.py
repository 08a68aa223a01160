#!/usr/bin/env python3
"""Compares two runs of one scene byte for byte (contrib/check_bitwise.sh).

Every *_series.csv and load_*.csv of the base run (in any sub-folder, such
as a refined box's level1/) must exist in the candidate's run with the same
bytes; every key of the base's summary.json must have the same value in the
candidate's, except timing keys (names with "seconds" or "per_second"); keys
that only the candidate writes are left out. A run that stopped with an
error has no summary: then its log's error line must be the same.
Usage: compare_runs.py <base run dir> <candidate run dir> <label>
Prints one line; exits 1 when the runs differ.
"""
import json
import os
import re
import sys


def outputs(root):
    """The compared files under root, by path relative to root."""
    found = {}
    for folder, _, files in os.walk(root):
        for name in files:
            if name.endswith("_series.csv") or (name.startswith("load_") and name.endswith(".csv")) \
                    or name == "summary.json":
                path = os.path.join(folder, name)
                found[os.path.relpath(path, root)] = path
    return found


def timing(key):
    return "seconds" in key or "per_second" in key


def error_line(run_dir):
    try:
        with open(os.path.join(run_dir, "run.log"), errors="replace") as f:
            return [line for line in f if re.search(r"\berror\b", line)][:1]
    except OSError:
        return []


def compare(base_dir, candidate_dir):
    base, candidate = outputs(base_dir), outputs(candidate_dir)
    if not base:
        return [] if error_line(base_dir) == error_line(candidate_dir) else ["the error messages differ"]
    problems = []
    for rel, path in sorted(base.items()):
        if rel not in candidate:
            problems.append(rel + " is missing")
            continue
        if rel.endswith("summary.json"):
            with open(path) as f:
                a = json.load(f)
            with open(candidate[rel]) as f:
                b = json.load(f)
            for key, value in a.items():
                if not timing(key) and b.get(key) != value:
                    problems.append("%s: %s = %r against %r" % (rel, key, b.get(key), value))
        else:
            with open(path, "rb") as f, open(candidate[rel], "rb") as g:
                if f.read() != g.read():
                    problems.append(rel + " differs")
    return problems


def main():
    base_dir, candidate_dir, label = sys.argv[1:4]
    problems = compare(base_dir, candidate_dir)
    files = len(outputs(base_dir))
    if problems:
        print("DIFFERS %s: %s" % (label, "; ".join(problems[:5])))
        sys.exit(1)
    print("same    %s (%d files)" % (label, files))


if __name__ == "__main__":
    main()
