"""Run ifed scenes with parameter overrides and collect summary.json.

Used by the study and benchmark scripts in this folder. A run is a base
scene plus overrides written as a small .prm that includes the base and sets
entries afterwards (later 'set' lines win). With IFED_STUDY_REUSE=1 a run
whose .prm is unchanged and whose summary.json says ok is not repeated: its
summary is read back (wall time: the run's own wall_seconds), so that a study
can be completed after one of its cases was changed.
"""
import json
import os
import subprocess
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BUILD = os.environ.get("IFED_BUILD", os.path.join(ROOT, "build"))
IFED = os.path.join(BUILD, "ifed")
WORK = os.environ.get("IFED_STUDY_DIR", os.path.join(BUILD, "studies"))


def _prm_text(base, overrides, outdir):
    """overrides: {"Structure/Mesh/Mesh size": "1.5", ...}"""
    lines = ["include %s" % os.path.join(ROOT, "parameters", base),
             "set Output directory = %s" % outdir,
             "set Overwrite output = true"]
    for key, value in overrides.items():
        parts = key.split("/")
        for p in parts[:-1]:
            lines.append("subsection %s" % p)
        lines.append("set %s = %s" % (parts[-1], value))
        lines.extend(["end"] * (len(parts) - 1))
    return "\n".join(lines) + "\n"


def _max_rss_mb(name):
    """The largest resident set of a run's process (GNU time's record of it), MB, or None."""
    try:
        with open(os.path.join(WORK, name + ".rss")) as f:
            return int(f.read().split()[-1]) / 1024.0
    except (OSError, ValueError, IndexError):
        return None


def run(base, overrides, name, ranks=1, timeout=3600):
    """Run one case; returns (summary dict, wall seconds, log text)."""
    os.makedirs(WORK, exist_ok=True)
    outdir = os.path.join(WORK, name)
    prm = os.path.join(WORK, name + ".prm")
    text = _prm_text(base, overrides, outdir)
    path = os.path.join(outdir, "summary.json")
    if os.environ.get("IFED_STUDY_REUSE") == "1" and os.path.exists(prm) and os.path.exists(path):
        with open(prm) as f:
            same = f.read() == text
        with open(path) as f:
            summary = json.load(f)
        if same and summary.get("status") == "ok":
            summary["_returncode"], summary["_max_rss_mb"], summary["_stderr"] = 0, _max_rss_mb(name), ""
            return summary, summary.get("wall_seconds", 0.0), ""
    with open(prm, "w") as f:
        f.write(text)
    cmd = [IFED, prm]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks), "--allow-run-as-root",
               "--oversubscribe"] + cmd
    # GNU time: the largest resident set of the run's processes (one rank)
    rss_file = os.path.join(WORK, name + ".rss")
    if os.path.exists("/usr/bin/time"):
        cmd = ["/usr/bin/time", "-f", "%M", "-o", rss_file] + cmd
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    wall = time.time() - t0
    summary = {}
    path = os.path.join(outdir, "summary.json")
    if os.path.exists(path):
        with open(path) as f:
            summary = json.load(f)
    summary["_returncode"] = p.returncode
    summary["_max_rss_mb"] = _max_rss_mb(name)
    summary["_stderr"] = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    return summary, wall, p.stdout


def write_table(script, study, name, header, rows, notes=""):
    """Print a Markdown table and write it to doc/tables/<name>.md, headed
    by the command that produced it (python3 contrib/benchmarks/<script> <study>)."""
    tables = os.path.join(ROOT, "doc", "tables")
    os.makedirs(tables, exist_ok=True)
    text = "<!-- produced by: python3 contrib/benchmarks/%s %s -->\n" % (script, study)
    text += notes + "\n\n" if notes else ""
    text += "| " + " | ".join(header) + " |\n"
    text += "|" + "---|" * len(header) + "\n"
    for r in rows:
        # a '|' inside a cell (a message's |u|) would split it: escaped
        text += "| " + " | ".join(str(x).replace("|", "\\|") for x in r) + " |\n"
    print(text)
    with open(os.path.join(tables, name + ".md"), "w") as f:
        f.write(text)
