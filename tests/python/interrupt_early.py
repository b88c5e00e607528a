"""An interrupt early in a run loses nothing.

Usage: /usr/bin/python3 interrupt_early.py GRANFLOW_BINARY

- `granflow run` given SIGINT as soon as it has a handler for it (while it reads the scene and
  places the fill, before any step) and 0.2 s after that: exit 130, "interrupted by signal 2",
  a checkpoint.bin, and `--resume` from it gives the logs of the uninterrupted run, bit for bit;
- `granflow sweep` given SIGINT to its process group (as Ctrl-C in a terminal) just after its
  second run started, with its first run complete: sweep.csv holds the complete run, the second
  run's run.log names signal 2 and it has a checkpoint, so the same command continues it; the
  continued sweep's runs are the uninterrupted sweep's bits.
"""
import os
import signal
import subprocess
import sys
import tempfile
import time

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL", what)


SCENE = """
[geometry]
shape = "hopper"
width = { reduced = 20 }
opening = { reduced = 6 }
angle = 60
vertical = { reduced = 10 }
gate = 0.05
[fill]
kind = "lattice"
count = 150
[window]
width = { reduced = 4 }
height = { reduced = 4 }
y_bottom = { reduced = 1 }
[time]
dt = { reduced = 1e-4 }
until = 0.3
[checkpoint]
interval = 0
"""
# A larger fill for the interrupt during the setup: placing it takes a while.
SILO = """
[geometry]
shape = "silo"
width = { reduced = 40 }
height = { reduced = 60 }
opening = { reduced = 8 }
gate = 0.005
[fill]
kind = "lattice"
height = { reduced = 50 }
[time]
dt = { reduced = 1e-4 }
until = 0.01
[checkpoint]
interval = 0
"""
LOGS = ["timeseries.csv", "exits.csv", "state.csv", "clogs.csv", "avalanches.csv"]


def catches_sigint(pid):
    """Whether process pid has a handler for SIGINT (bit 1 of SigCgt in /proc/PID/status)."""
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("SigCgt:"):
                    return (int(line.split()[1], 16) >> (signal.SIGINT - 1)) & 1
    except FileNotFoundError:
        pass
    return False


def same_files(a, b, names, what):
    for n in names:
        with open(os.path.join(a, n), "rb") as fa, open(os.path.join(b, n), "rb") as fb:
            check(fa.read() == fb.read(), "%s: %s differs from the uninterrupted run's" % (what, n))


def main():
    binary = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="granflow_interrupt_")
    scene = os.path.join(tmp, "hopper.toml")
    with open(scene, "w") as f:
        f.write(SCENE)
    ref = os.path.join(tmp, "ref")
    r = subprocess.run([binary, "run", scene, "--out", ref], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("interrupt_early: the reference run failed: " + r.stderr)
    silo = os.path.join(tmp, "silo.toml")
    with open(silo, "w") as f:
        f.write(SILO)
    silo_ref = os.path.join(tmp, "silo_ref")
    r = subprocess.run([binary, "run", silo, "--out", silo_ref], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("interrupt_early: the silo's reference run failed: " + r.stderr)
    for label, delay in [("during its setup", None), ("0.2 s in", 0.2)]:
        # A signal before main() has installed the handler kills any program; from then on it stops
        # the run cleanly. During the setup: while the scene is read and the fill placed, before
        # the output folder is made (tried again when the folder was there already).
        for attempt in range(10):
            out = os.path.join(tmp, "int_%s_%d" % ("setup" if delay is None else "later", attempt))
            p = subprocess.Popen([binary, "run", silo if delay is None else scene, "--out", out],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            while not catches_sigint(p.pid) and p.poll() is None:
                pass
            if delay is not None:
                time.sleep(delay)
            early = not os.path.exists(out)
            p.send_signal(signal.SIGINT)
            _, err = p.communicate()
            if delay is not None or early:
                break
        check(delay is not None or early,
              "SIGINT %s: the run had made its folder before it had a SIGINT handler" % label)
        check(p.returncode == 130, "SIGINT %s: exit %s, want 130: %s" % (label, p.returncode, err))
        check("interrupted by signal 2" in err, "SIGINT %s: does not say signal 2: %s" % (label, err))
        ck = os.path.join(out, "checkpoint.bin")
        check(os.path.exists(ck), "SIGINT %s: no checkpoint.bin" % label)
        if not os.path.exists(ck):
            continue
        cont = out + "_resumed"
        r = subprocess.run([binary, "run", "--resume", ck, "--out", cont], capture_output=True, text=True)
        check(r.returncode == 0, "SIGINT %s: the resume failed: %s" % (label, r.stderr))
        if r.returncode == 0:
            same_files(ref if delay is not None else silo_ref, cont, LOGS, "SIGINT %s, resumed" % label)

    # A sweep: SIGINT to its process group while its second run starts.
    sweep = os.path.join(tmp, "s.toml")
    with open(sweep, "w") as f:
        f.write('scene = "hopper.toml"\nseeds = [1, 2]\n[[vary]]\nkey = "geometry.angle"\nvalues = [60]\n')
    runs = ["000_angle-60_seed1", "001_angle-60_seed2"]
    full = os.path.join(tmp, "sweep_ref")
    r = subprocess.run([binary, "sweep", sweep, "--out", full, "--jobs", "1"], capture_output=True, text=True)
    check(r.returncode == 0, "reference sweep: exit %d: %s" % (r.returncode, r.stderr))
    out = os.path.join(tmp, "sweep_int")
    p = subprocess.Popen([binary, "sweep", sweep, "--out", out, "--jobs", "1"], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    second = os.path.join(out, runs[1], "run.log")
    def child_ready():  # the second run's process, once it has its SIGINT handler
        if not os.path.exists(second):
            return False
        try:
            kids = open("/proc/%d/task/%d/children" % (p.pid, p.pid)).read().split()
        except FileNotFoundError:
            return False
        return any(catches_sigint(int(k)) for k in kids)
    while not child_ready() and p.poll() is None:
        pass
    os.killpg(p.pid, signal.SIGINT)  # the sweep and its run, as Ctrl-C does
    _, err = p.communicate()
    check(p.returncode == 130, "interrupted sweep: exit %s, want 130: %s" % (p.returncode, err))
    csv_path = os.path.join(out, "sweep.csv")
    rows = open(csv_path).read().splitlines() if os.path.exists(csv_path) else []
    check(len(rows) == 2 and runs[0] in rows[1], "interrupted sweep: sweep.csv %s, want the complete run's row" % rows)
    log = open(second).read() if os.path.exists(second) else ""
    check("interrupted by signal 2" in log, "interrupted sweep: run 001's log does not name signal 2: %s" % log)
    check("before its first checkpoint" not in err and "interrupted at t = " in err,
          "interrupted sweep: run 001 left no checkpoint: %s" % err)
    r = subprocess.run([binary, "sweep", sweep, "--out", out, "--jobs", "1"], capture_output=True, text=True)
    check(r.returncode == 0 and "1 to continue from their checkpoint" in r.stderr,
          "continued sweep: exit %d: %s" % (r.returncode, r.stderr))
    for run in runs:
        same_files(os.path.join(full, run), os.path.join(out, run), LOGS, "continued sweep, " + run)
    same_files(full, out, ["sweep.csv"], "continued sweep")
    if failures:
        sys.exit("interrupt_early: %d failures (outputs in %s)" % (len(failures), tmp))
    print("interrupt_early: all checks passed")


main()
