#!/usr/bin/env python3
"""Compares two runs of one scene byte for byte (contrib/check_bitwise.sh).

Every *_series.csv and load_*.csv of the base run (in any sub-folder, such
as a refined box's level1/) must exist in the candidate's run with the same
bytes in every column but timing columns; every key of the base's
summary.json must have the same value in the candidate's, except timing
keys; keys that only the candidate writes are left out. Timing: a name
with "seconds" or "per_second". A run that stopped with an error must stop
with the same message (its run folder replaced by a placeholder). A base
run with neither a summary nor an error message fails: it tested nothing.
Usage: compare_runs.py <base run dir> <candidate run dir> <label> <base tree> <candidate tree>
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


def error_line(run_dir, tree):
    """The run's error message, with its tree's folder as a placeholder."""
    try:
        with open(os.path.join(run_dir, "run.log"), errors="replace") as f:
            lines = [line for line in f if line.startswith("ifed: error:")][:1]
    except OSError:
        return []
    return [line.replace(tree, "<tree>") for line in lines]


def without_timing(text):
    """A CSV's text without its timing columns."""
    rows = [line.split(",") for line in text.splitlines()]
    if not rows:
        return rows
    keep = [i for i, name in enumerate(rows[0]) if not timing(name)]
    return [[row[i] for i in keep if i < len(row)] for row in rows]


def compare(base_dir, candidate_dir, base_tree, candidate_tree):
    base, candidate = outputs(base_dir), outputs(candidate_dir)
    errors = error_line(base_dir, base_tree), error_line(candidate_dir, candidate_tree)
    if not base and not errors[0]:
        return ["the base run wrote no summary and no error message (see its run.log)"]
    if errors[0] != errors[1]:
        return ["the error messages differ: %r against %r" % (errors[1], errors[0])]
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
                if key == "error":
                    value = str(value).replace(base_tree, "<tree>")
                    b[key] = str(b.get(key)).replace(candidate_tree, "<tree>")
                if not timing(key) and b.get(key) != value:
                    problems.append("%s: %s = %r against %r" % (rel, key, b.get(key), value))
        else:
            with open(path) as f, open(candidate[rel]) as g:
                if without_timing(f.read()) != without_timing(g.read()):
                    problems.append(rel + " differs")
    return problems


def main():
    base_dir, candidate_dir, label, base_tree, candidate_tree = sys.argv[1:6]
    problems = compare(base_dir, candidate_dir, base_tree, candidate_tree)
    files = len(outputs(base_dir))
    if problems:
        print("DIFFERS %s: %s" % (label, "; ".join(problems[:5])))
        sys.exit(1)
    print("same    %s (%d files)" % (label, files))


if __name__ == "__main__":
    main()
