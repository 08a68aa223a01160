#!/usr/bin/env python3
"""SIGTERM during a run: a clean stop with a checkpoint, and a resume that ends
bit for bit where the uninterrupted run ends.

The immersed disk in the lid-driven cavity (parameters/disk_cavity_2d.prm,
coarse: 32 x 32 cells, the disk once refined, 800 steps of dt = 2^-9,
elemental coupling with consistent mass solves, a series row every step, no
VTU) runs uninterrupted; then the same scene with Checkpoint/Interval steps
= 5 runs until its first checkpoint (<Output directory>/checkpoint/
checkpoint.info) is complete, and gets SIGTERM: ifed itself on 1 rank; on 2
ranks each ifed process under mpirun, as a batch system signals every task
(Open MPI 4.1's mpirun does not forward SIGTERM cleanly: see the end of
main). The stopped run must exit with status 0, leave summary.json with
status "stopped", log "Stopped by a signal after step N with a checkpoint;
continue with: ifed --resume <dir>", and its checkpoint must be of that step
N. `ifed --resume <dir>` must log that it resumed from step N and end with
status 0 and "ok"; then every *_state_checksum of summary.json (fluid:
velocity and pressure; structure: displacement and velocity) must equal the
uninterrupted run's, and every CSV series the uninterrupted run wrote must
be byte-identical. Wherever the signal lands (any step from the first
checkpoint to the last) the comparison holds; a signal that arrives after
the last step is not honoured (the run has ended): the test then says that
the scene is too short for the machine.
(A SIGTERM to Open MPI 4.1's mpirun reaches the ranks only after its
odls_base_sigkill_timeout of 1 s, and mpirun then exits with status 1:
doc/verification.md, Restart. That is mpirun's behaviour, timed by it, so it
is not tested here.)
Usage: sigterm_resume.py <ifed> <ranks> <source dir> <work dir>
"""
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from ifed_command import fail, ifed_command  # noqa: E402

STEPS = 800
INTERVAL = 5
SCENE = """include %(src)s/parameters/disk_cavity_2d.prm
set Output directory = %(out)s
subsection Structure
  set Write VTU = false
  subsection Mesh
    set Global refinements = 1
  end
end
subsection Fluid
  set Cells = 32, 32
  subsection Time
    set Time step = 0.001953125
    set End time  = %(end)s
  end
  subsection Output
    set Series interval = 1
    set Write VTU       = false
  end
end
subsection Coupling
  set Interaction     = elemental
  set Mass matrix     = consistent
  set Series interval = 1
end
subsection Verification
  set Checks =
end
%(extra)s
"""


def write_scene(work, src, name, extra):
    out = os.path.join(work, name)
    prm = os.path.join(work, name + ".prm")
    with open(prm, "w") as f:
        f.write(SCENE % {"src": src, "out": out, "end": repr(STEPS * 0.001953125), "extra": extra})
    return out, prm


def run(cmd, log, what):
    with open(log, "w") as f:
        rc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, timeout=120).returncode
    text = open(log).read()
    if rc != 0:
        fail("%s: exit status %d, expected 0; its output ends:\n%s" % (what, rc, text[-2000:]))
    return text


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def ifed_ranks(parent, ifed):
    """The pids of the ifed processes mpirun (pid parent) started."""
    exe, found = os.path.realpath(ifed), []
    for pid in os.listdir("/proc"):
        try:
            with open("/proc/%s/stat" % pid) as f:
                ppid = int(f.read().rsplit(")", 1)[1].split()[1])
            if ppid == parent and os.path.realpath("/proc/%s/exe" % pid) == exe:
                found.append(int(pid))
        except (OSError, ValueError, IndexError):
            pass
    return found


def stop_by_sigterm(ifed, ranks, prm, out, log_path, to_mpirun):
    """Run prm, SIGTERM it once its first checkpoint is complete; the exit status,
    the output and the seconds from the start to the signal."""
    info = os.path.join(out, "checkpoint", "checkpoint.info")
    with open(log_path, "w") as log:
        started = time.time()
        p = subprocess.Popen(ifed_command(ifed, ranks, prm), stdout=log, stderr=subprocess.STDOUT)
        while not os.path.exists(info) and p.poll() is None and time.time() - started < 300:
            time.sleep(0.01)
        if p.poll() is not None:
            fail("%s: the run ended (exit status %d) before its first checkpoint was seen" % (out, p.returncode))
        if not os.path.exists(info):
            p.kill()
            fail("%s: no checkpoint within 300 s" % out)
        signalled = time.time() - started
        if ranks == 1 or to_mpirun:
            targets = [p.pid]  # ifed itself, or mpirun
        else:
            targets = ifed_ranks(p.pid, ifed)
            if len(targets) != ranks:
                p.kill()
                fail("%s: found %d ifed processes under mpirun (pid %d), expected %d" % (
                    out, len(targets), p.pid, ranks))
        for pid in targets:
            os.kill(pid, signal.SIGTERM)
        try:
            rc = p.wait(timeout=120)
        except subprocess.TimeoutExpired:
            p.kill()
            fail("%s: the run did not end within 120 s of SIGTERM" % out)
    return rc, open(log_path).read(), signalled


def check_stopped(out, text, signalled, full_seconds):
    """The stopped run's summary, message and checkpoint agree; the step it stopped after."""
    s = summary(out)
    if s.get("status") == "ok":
        fail("%s: the run ended before it honoured SIGTERM (sent %.2f s after its start; the uninterrupted "
             "run took %.2f s): the scene is too short for this machine" % (out, signalled, full_seconds))
    if s.get("status") != "stopped":
        fail("%s after SIGTERM: summary.json status %s, expected stopped" % (out, s.get("status")))
    m = re.search(r"Stopped by a signal after step (\d+) with a checkpoint; continue with: ifed --resume (\S+)",
                  text)
    if not m:
        fail("%s after SIGTERM: no 'Stopped by a signal' message in the output:\n%s" % (out, text[-2000:]))
    step = int(m.group(1))
    if m.group(2) != out:
        fail("the message says to resume %s, the run wrote to %s" % (m.group(2), out))
    with open(os.path.join(out, "checkpoint", "checkpoint.info")) as f:
        checkpoint_step = re.search(r"(?m)^step (\d+)$", f.read())
    if not checkpoint_step or int(checkpoint_step.group(1)) != step:
        fail("%s: the checkpoint is of step %s, the message says %d" % (
            out, checkpoint_step.group(1) if checkpoint_step else "?", step))
    if not INTERVAL <= step <= STEPS:
        fail("%s: stopped after step %d, outside %d...%d" % (out, step, INTERVAL, STEPS))
    return step


def main():
    ifed, ranks, src, work = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    checkpoints = "subsection Checkpoint\n  set Interval steps = %d\nend" % INTERVAL
    full, full_prm = write_scene(work, src, "full", "")
    stopped, stopped_prm = write_scene(work, src, "stopped", checkpoints)

    started = time.time()
    run(ifed_command(ifed, ranks, full_prm), os.path.join(work, "full.log"), "the uninterrupted run")
    full_seconds = time.time() - started
    if summary(full).get("status") != "ok":
        fail("the uninterrupted run: summary.json status %s" % summary(full).get("status"))
    print("uninterrupted run: %d steps in %.1f s" % (STEPS, full_seconds))

    # SIGTERM to ifed (1 rank) or to every rank under mpirun (2 ranks)
    rc, text, signalled = stop_by_sigterm(ifed, ranks, stopped_prm, stopped, os.path.join(work, "stopped.log"),
                                          to_mpirun=False)
    if rc != 0:
        fail("after SIGTERM: exit status %d, expected 0; the output ends:\n%s" % (rc, text[-2000:]))
    step = check_stopped(stopped, text, signalled, full_seconds)
    print("SIGTERM %.2f s after the start to %s: stopped after step %d of %d with a checkpoint, exit status 0, "
          "status stopped" % (signalled, "ifed" if ranks == 1 else "both ranks", step, STEPS))

    resume = ifed_command(ifed, ranks, "--resume") + [stopped]
    text = run(resume, os.path.join(work, "resumed.log"), "the resumed run")
    if ("Resumed from the checkpoint of step %d " % step) not in text:
        fail("the resumed run does not say it resumed from step %d" % step)
    if summary(stopped).get("status") != "ok":
        fail("the resumed run: summary.json status %s" % summary(stopped).get("status"))

    a, b = summary(full), summary(stopped)
    keys = sorted(k for k in a if k.endswith("_state_checksum"))
    if not keys:
        fail("the uninterrupted run's summary.json has no *_state_checksum")
    for k in sorted(set(keys) | set(k for k in b if k.endswith("_state_checksum"))):
        if a.get(k) != b.get(k):
            fail("%s: uninterrupted %s, resumed %s" % (k, a.get(k), b.get(k)))
        print("%s equal: %s" % (k, a[k]))
    series = sorted(os.path.relpath(f, full) for f in glob.glob(os.path.join(full, "**", "*.csv"), recursive=True))
    if not series:
        fail("the uninterrupted run wrote no CSV series")
    for name in series:
        x, y = os.path.join(full, name), os.path.join(stopped, name)
        if not os.path.exists(y):
            fail("the resumed run has no %s" % name)
        with open(x, "rb") as f, open(y, "rb") as g:
            if f.read() != g.read():
                fail("%s differs between the uninterrupted and the resumed run" % name)
        print("%s identical (%d lines)" % (name, sum(1 for _ in open(x))))

    print("PASS")


main()
