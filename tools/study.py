#!/usr/bin/python3
"""The paper's three studies (issue 16): run a sweep of decks, resume it, draw its figures.

    /usr/bin/python3 tools/study.py run STUDY|all [--jobs N] [--threads T] [--steps S] [--set k=v ...]
                                     [--out DIR] [--hemoscale PATH] [--no-resid] [--state-hash] [--only CASE ...]
    /usr/bin/python3 tools/study.py status [STUDY|all] [--out DIR]
    /usr/bin/python3 tools/study.py figures STUDY|all [--out DIR] [--fig-dir DIR]
    /usr/bin/python3 tools/study.py list

Studies (docs/reproduction.md): confinement, hematocrit, size (the size study pairs each case with
a RESID run, `<case>_resid`: brownian_ld's `noise: false`, S_p = 0, giving <D_rr^RBC>). Decks:
inputs/paper/ (tools/paper_decks.py). `--table FILE.json` replaces the built-in table (tests).

Each case runs as `hemoscale run DECK --out DIR/<case>` in its own folder (default DIR: out/paper),
its output in DIR/<case>/run.log. Resuming: a case is done when DIR/<case>/study_done.json exists
(written only after a zero exit) for the same target step count; a partial case restarts from its
newest complete checkpoint_<step>.h5 (`--restart`), a case without one starts over. A folder made
from another deck (or other --set values) is refused. A RESID twin of a case with packed cells
starts from that case's packed file (`--set modules.<m>.cells.file=...`) instead of packing again,
and waits for the packing when both are in the sweep. Exit status: 0 when every case is done, 1
when a case failed (named, with its log), 2 on a bad command line, 130 when interrupted.
"""
import argparse
import datetime
import glob
import hashlib
import json
import math
import os
import re
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CASE_FILE, DONE_FILE, LOG_FILE = "study_case.json", "study_done.json", "run.log"
RESID_SET = "modules.particles.noise=false"


def _case(name, x, label, resid_of=None):
    deck = "inputs/paper/%s.yaml" % (resid_of or name)
    return {"name": name, "deck": deck, "x": x, "label": label,
            "set": [RESID_SET] if resid_of else [], "resid_of": resid_of}


def builtin_table():
    size = []
    for dp in (10, 50, 100, 200, 500, 1000, 1500, 2500):
        name = "dv20_hct20_dp%d" % dp
        size.append(_case(name, dp, "d_p = %g nm" % dp))
        size.append(_case(name + "_resid", dp, "d_p = %g nm, RESID" % dp, resid_of=name))
    return {
        "confinement": {"x_name": "d_v", "x_unit": "um", "log_x": False, "cases": [
            _case("dv%02d_hct20_dp100" % d, d, "d_v = %d um" % d) for d in (10, 20, 40)]},
        "hematocrit": {"x_name": "phi", "x_unit": "", "log_x": False, "cases": [
            _case("dv20_hct%02d_dp100" % round(100 * p), p, "phi = %g" % p) for p in (0, 0.05, 0.1, 0.15, 0.2, 0.3)]},
        "size": {"x_name": "d_p", "x_unit": "nm", "log_x": True, "cases": size},
    }


def fail(msg, code=2):
    sys.stderr.write("study.py: error: %s\n" % msg)
    sys.exit(code)


def load_table(path):
    if not path:
        return builtin_table(), ROOT
    try:
        with open(path) as f:
            t = json.load(f)
    except (OSError, ValueError) as e:
        fail("cannot read the study table '%s': %s" % (path, e))
    studies = t.get("studies") if isinstance(t, dict) else None
    if not isinstance(studies, dict) or not studies:
        fail("study table '%s' has no \"studies\" object (see tools/study.py builtin_table)" % path)
    for s, st in studies.items():
        if not isinstance(st, dict) or not st.get("cases"):
            fail("study '%s' of '%s' has no cases" % (s, path))
        for c in st["cases"]:
            for k in ("name", "deck"):
                if k not in c:
                    fail("a case of study '%s' in '%s' has no '%s'" % (s, path, k))
            c.setdefault("x", None)
            c.setdefault("label", c["name"])
            c.setdefault("set", [])
            c.setdefault("resid_of", None)
        st.setdefault("x_name", "case")
        st.setdefault("x_unit", "")
        st.setdefault("log_x", False)
    return studies, os.path.dirname(os.path.abspath(path))


def select(studies, which, resid=True, only=None):
    if which == "all":
        names = list(studies)
    elif which in studies:
        names = [which]
    else:
        fail("unknown study '%s' (known: %s, all)" % (which, ", ".join(studies)))
    seen, cases = set(), []
    for s in names:
        for c in studies[s]["cases"]:
            if c["name"] in seen or (c["resid_of"] and not resid):
                continue
            seen.add(c["name"])
            cases.append(c)
    if only:
        known = {c["name"] for c in cases}
        bad = [o for o in only if o not in known]
        if bad:
            fail("--only: no case %s in study '%s' (cases: %s)" % (", ".join(bad), which, ", ".join(sorted(known))))
        cases = [c for c in cases if c["name"] in only]
    return cases


# ---------------------------------------------------------------------------------------------
# Case folders

def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        h.update(f.read())
    return h.hexdigest()


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def write_json(path, obj):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=1, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def identity(case, deck_path, extra_sets):
    return {"case": case["name"], "deck": os.path.abspath(deck_path), "deck_sha256": sha256(deck_path),
            "set": list(case["set"]) + list(extra_sets)}


def check_folder(folder, ident):
    """None when the folder is new or made by this case, deck and overrides; else the reason."""
    if not os.path.exists(folder):
        return None
    if not os.path.isdir(folder):
        return "'%s' exists and is not a folder" % folder
    old = read_json(os.path.join(folder, CASE_FILE))
    if old is None:
        if os.listdir(folder):
            return ("'%s' is not empty and holds no %s: not a case folder of this driver; move it away or use "
                    "another --out" % (folder, CASE_FILE))
        return None
    if old.get("refused") and not old.get("attempts"):
        return None   # only a refused deck so far, nothing ran: the folder is free
    for k, what in (("case", "case"), ("deck_sha256", "deck (its content)"), ("set", "--set overrides")):
        if old.get(k) != ident[k]:
            return ("case folder '%s' was made with another %s (%s: %r, now %r); move it away, use another --out, "
                    "or run with the same deck and --set values" % (folder, what, k, old.get(k), ident[k]))
    return None


def running_pid(folder):
    """The pid of a hemoscale run still working in this folder (recorded at its start), else None."""
    ident = read_json(os.path.join(folder, CASE_FILE)) or {}
    pid = ident.get("pid")
    if not pid or ident.get("last_rc") is not None:
        return None
    try:
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            cmd = f.read().split(b"\0")
    except OSError:
        return None
    return pid if any(b"hemoscale" in x for x in cmd) and folder.encode() in b" ".join(cmd) else None


def checkpoint_step(path):
    m = re.match(r"checkpoint_(\d+)\.h5$", os.path.basename(path))
    return int(m.group(1)) if m else None


def checkpoint_complete(path):
    """True when the HDF5 file opens and says `complete` (core/checkpoint: written then renamed)."""
    try:
        import h5py
    except ImportError:
        return os.path.getsize(path) > 0
    try:
        with h5py.File(path, "r") as f:
            c = f.attrs.get("complete")
            return bool(c) if c is not None else False
    except Exception:
        return False


def newest_checkpoint(folder):
    found = []
    for p in glob.glob(os.path.join(folder, "checkpoint_*.h5")):
        s = checkpoint_step(p)
        if s is not None:
            found.append((s, p))
    for s, p in sorted(found, reverse=True):
        if checkpoint_complete(p):
            return s, p
    return None, None


def case_state(folder, target=None):
    """('done'|'partial'|'failed'|'not started', detail dict)."""
    ident = read_json(os.path.join(folder, CASE_FILE))
    if ident is None:
        return "not started", {}
    done = read_json(os.path.join(folder, DONE_FILE))
    want = target if target is not None else ident.get("target_steps")
    if done and (want is None or done.get("steps", -1) >= want):
        return "done", done
    step, ck = newest_checkpoint(folder)
    d = {"checkpoint": ck, "step": step, "target_steps": want, "last_rc": ident.get("last_rc"),
         "refused": ident.get("refused")}
    if ident.get("last_rc") not in (None, 0) and ident.get("last_rc") < 128:
        return "failed", d
    return "partial", d


# ---------------------------------------------------------------------------------------------
# Logs

PROGRESS = re.compile(r"step (\d+)/(\d+) \(\s*(\d+)%\).*?([\d.]+) steps/s\s+([\d.]+) MLUPS\s+ETA (\S+)")
DONE = re.compile(r"done: (\d+) steps in ([\d.eE+-]+) s \(([\d.eE+-]+) MLUPS\)")
NUM = r"([0-9.eE+-]+)"


def parse_log(path):
    """Per attempt: steps, stepping seconds, MLUPS; and the scene's vertex count (from the info block)."""
    out = {"attempts": [], "vertices": None, "fluid_nodes": None, "equilibrium": None, "hash": {}, "pack_s": 0.0}
    try:
        with open(path, errors="replace") as f:
            text = f.read()
    except OSError:
        return out
    # "running N steps ... -> DIR" opens each stepping loop; the pack stage's (DIR .../pack_<membrane>,
    # docs/scenes.md) is the packing, not the run.
    out["pack_s"] = 0.0
    target = None
    for m in re.finditer(r"^running \d+ steps of dt = .* -> (\S+)$|" + DONE.pattern, text, re.M):
        if m.group(1) is not None:
            target = m.group(1)
            continue
        steps, secs, mlups = int(m.group(2)), float(m.group(3)), float(m.group(4))
        if target and os.path.basename(target.rstrip("/")).startswith("pack_"):
            out["pack_s"] += secs
        else:
            out["attempts"].append({"steps": steps, "seconds": secs, "mlups": mlups})
        target = None
    cells = re.findall(r"^\s*\S+\s+cells\s+(\d+)\s*$", text, re.M)
    vpc = re.findall(r"vertices_per_cell\s+(\d+)", text)
    if cells and vpc:
        out["vertices"] = int(cells[-1]) * int(vpc[-1])
    fn = re.findall(r"fluid_nodes\s+(\d+)", text)
    if fn:
        out["fluid_nodes"] = int(fn[-1])
    # radial_analysis's verdict (modules/radial_analysis/equilibrium.cpp): "equilibrium from t = X s"
    # or "no equilibrium (latest start tried ...)"; the last one of the log is the final run's.
    eq = re.findall(r"(equilibrium from t = [0-9.eE+-]+|no equilibrium)", text)
    if eq:
        out["equilibrium"] = eq[-1]
    for m in re.finditer(r"^state hash (\S+): ([0-9a-f]+)$", text, re.M):
        out["hash"][m.group(1)] = m.group(2)
    return out


def last_progress(path):
    try:
        with open(path, "rb") as f:
            f.seek(max(0, os.path.getsize(path) - 8192))
            tail = f.read().decode(errors="replace")
    except OSError:
        return None
    tail = tail.split("=== study.py")[-1]   # this attempt's lines only
    ms = list(PROGRESS.finditer(tail))
    if not ms:
        return None
    m = ms[-1]
    return {"step": int(m.group(1)), "total": int(m.group(2)), "pct": int(m.group(3)),
            "rate": float(m.group(4)), "eta": m.group(6)}


def tail_lines(path, n=6):
    try:
        with open(path, errors="replace") as f:
            return [l.rstrip() for l in f.readlines()[-n:]]
    except OSError:
        return []


def fmt_time(s):
    if s is None or not math.isfinite(s):
        return "?"
    if s >= 60:
        s = int(round(s))
    if s >= 86400:
        return "%dd%02dh" % (s // 86400, s % 86400 // 3600)
    if s >= 3600:
        return "%dh%02dm" % (s // 3600, s % 3600 // 60)
    if s >= 60:
        return "%dm%02ds" % (s // 60, s % 60)
    return "%.1fs" % s


# ---------------------------------------------------------------------------------------------
# run

def deck_steps(exe, deck, sets):
    """The deck's step count from `hemoscale info --json --no-setup` (validates the deck too)."""
    cmd = [exe, "info", deck, "--json", "--no-setup"]
    for s in sets:
        cmd += ["--set", s]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, (p.stderr.strip() or p.stdout.strip() or "exit %d" % p.returncode)
    try:
        return int(round(json.loads(p.stdout)["derived"]["scene.steps"]["value"])), None
    except (ValueError, KeyError, TypeError) as e:
        return None, "cannot read scene.steps from `hemoscale info --json` (%s)" % e


class Job:
    def __init__(self, case, folder, cmd, log, target, restart_step, packs=False):
        self.case, self.folder, self.cmd, self.log = case, folder, cmd, log
        self.target, self.restart_step = target, restart_step
        self.packs = packs      # the deck packs cells (cells.placement: random) before it runs
        self.proc, self.start = None, None


def deck_packs(deck):
    """Whether a deck has a membrane placed at random (the tube scene builder packs it first)."""
    try:
        return re.search(r"placement:\s*random", open(deck).read()) is not None
    except OSError:
        return False


def packed_files(folder):
    """{membrane: file} of a case folder's complete packed cells: `<membrane>_packed.h5` once the
    run logged the pack's end ("packed '<m>' -> FILE") or its reuse on a restart."""
    try:
        text = open(os.path.join(folder, LOG_FILE)).read()
    except OSError:
        return {}
    # Only the newest attempt's lines: an attempt that packs afresh rewrites the file in place, so
    # an earlier attempt's "packed" line does not vouch for it.
    starts = [m.start() for m in re.finditer(r"^=== study\.py \S+: (?!exit )", text, re.M)]  # an attempt's command
    if starts:
        text = text[starts[-1]:]
    out = {}
    for m in re.finditer(r"^packed '([^']+)' -> (\S+_packed\.h5):", text, re.M):
        out[m.group(1)] = m.group(2)
    for m in re.finditer(r"^pack: restarting; reusing (\S+_packed\.h5)$", text, re.M):
        out[os.path.basename(m.group(1))[:-len("_packed.h5")]] = m.group(1)
    return {k: v for k, v in out.items() if os.path.isfile(v)}


def twin_sets(job, folder_of):
    """A RESID twin runs from its thermal case's packed cells (the same deck and seed would pack the
    same cells again): --set values that start it from that file, unless the twin packed its own."""
    base = job.case.get("resid_of")
    if not base or not job.packs:
        return [], {}
    own = glob.glob(os.path.join(job.folder, "*_packed.h5"))
    if own:
        return [], {}
    # The same deck as the thermal case (its study_case.json), else the cells would not be its.
    base_ident = read_json(os.path.join(folder_of(base), CASE_FILE)) or {}
    if base_ident.get("deck_sha256") != sha256(job.cmd[2]):
        return [], {}
    files = packed_files(folder_of(base))
    sets = []
    for m, f in sorted(files.items()):
        sets += ["--set", "modules.%s.cells.placement=file" % m, "--set", "modules.%s.cells.file=%s" % (m, os.path.abspath(f))]
    return sets, files


def cmd_run(a, studies, base):
    exe = os.path.abspath(a.hemoscale)
    if not (os.path.isfile(exe) and os.access(exe, os.X_OK)):
        fail("hemoscale binary '%s' not found or not executable; build it (cmake --build build -j2) or give "
             "--hemoscale PATH" % a.hemoscale)
    cores = os.cpu_count() or 1
    if a.jobs < 1 or a.threads < 1:
        fail("--jobs and --threads must be at least 1")
    if a.jobs * a.threads > cores and not a.oversubscribe:
        fail("--jobs %d x --threads %d = %d exceeds the %d cores; lower them (jobs x threads <= cores) or pass "
             "--oversubscribe" % (a.jobs, a.threads, a.jobs * a.threads, cores))
    if a.steps is not None and a.steps < 1:
        fail("--steps must be a positive number of steps (got %d)" % a.steps)
    for s in a.set:
        if "=" not in s or s.startswith("="):
            fail("--set '%s': expected key.path=value, e.g. --set time.strain=20" % s)
    if os.path.exists(a.out) and not os.path.isdir(a.out):
        fail("--out '%s' is a file, not a folder" % a.out)
    cases = select(studies, a.study, resid=not a.no_resid, only=a.only)
    os.makedirs(a.out, exist_ok=True)

    # Plan every case before starting any, so that a bad folder or deck stops the sweep up front.
    jobs, failed, skipped = [], [], []
    for c in cases:
        deck = c["deck"] if os.path.isabs(c["deck"]) else os.path.join(base, c["deck"])
        folder = os.path.join(a.out, c["name"])
        log = os.path.join(folder, LOG_FILE)
        if not os.path.isfile(deck):
            fail("case '%s': deck '%s' not found" % (c["name"], deck))
        ident = identity(c, deck, a.set)
        why = check_folder(folder, ident)
        if why:
            fail("case '%s': %s" % (c["name"], why))
        pid = running_pid(folder)
        if pid:
            fail("case '%s' is still running in '%s' (hemoscale pid %d, from an earlier driver); wait for it or "
                 "stop it (kill -TERM %d writes a checkpoint) and run again" % (c["name"], folder, pid, pid))
        sets = ident["set"]
        if a.steps is not None:
            target, err = a.steps, None
            _, err = deck_steps(exe, deck, sets)
        else:
            target, err = deck_steps(exe, deck, sets)
        if err:
            os.makedirs(folder, exist_ok=True)
            with open(log, "a") as f:
                f.write("=== study.py %s: hemoscale info refused the deck\n%s\n" % (now(), err))
            if not os.path.exists(os.path.join(folder, CASE_FILE)):
                ident.update({"last_rc": 1, "refused": err.splitlines()[-1] if err else "refused"})
                write_json(os.path.join(folder, CASE_FILE), ident)
            failed.append((c["name"], "hemoscale info %s: %s" % (deck, err.splitlines()[-1] if err else ""), log))
            continue
        state, d = case_state(folder, target)
        if state == "done":
            skipped.append(c["name"])
            print("%-26s done (%d steps), skipped" % (c["name"], d.get("steps", 0)))
            continue
        cmd = [exe, "run", deck, "--out", folder, "--threads", str(a.threads)]
        for s in sets:
            cmd += ["--set", s]
        restart_step = None
        step, ck = newest_checkpoint(folder) if os.path.isdir(folder) else (None, None)
        if step is not None and step >= target:
            # The run reached the target (an earlier longer run, or a lost marker): done.
            os.makedirs(folder, exist_ok=True)
            write_done(folder, c, target, step, log)
            skipped.append(c["name"])
            print("%-26s done (checkpoint at step %d >= %d), skipped" % (c["name"], step, target))
            continue
        if step is not None:
            cmd += ["--restart", ck]
            restart_step = step
        if a.steps is not None or restart_step is not None:
            cmd += ["--steps", str(target)]
        if a.state_hash:
            cmd.append("--state-hash")
        ident["target_steps"] = target
        jobs.append((Job(c, folder, cmd, log, target, restart_step, deck_packs(deck)), ident))

    if not jobs:
        return report(failed, skipped, [], a)
    print("%d case(s) to run, %d done, %d refused; %d at a time on %d thread(s) each" %
          (len(jobs), len(skipped), len(failed), a.jobs, a.threads))
    env = dict(os.environ)
    if a.jobs > 1:
        env["OMP_PROC_BIND"] = "false"   # side-by-side runs must not pin themselves to the same cores
    pending, running, finished = list(jobs), [], []
    stop = {"sig": 0}

    def on_signal(sig, _frame):
        stop["sig"] = sig
    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    t0, last_report = time.time(), 0.0
    rates = []
    try:
        while pending or running:
            if stop["sig"]:
                for j in running:
                    if j.proc.poll() is None:
                        j.proc.send_signal(signal.SIGTERM)   # hemoscale writes a checkpoint and stops
                for j in running:
                    j.proc.wait()
                    record_exit(j, finished, failed, interrupted=True)
                print("interrupted (signal %d): the running cases wrote checkpoints; resume with the same "
                      "command (%d case(s) not started)" % (stop["sig"], len(pending)))
                if failed:
                    report(failed, skipped, finished, a)
                return 130
            while pending and len(running) < a.jobs:
                # A RESID twin whose thermal case packs cells waits for that packing (then reuses it),
                # while the thermal case is still to run or running; every other case starts in order.
                active = {x.case["name"] for x, _ in pending} | {x.case["name"] for x in running}

                def ready(x):
                    b = x.case.get("resid_of")
                    return not (b and x.packs and b in active and not packed_files(os.path.join(a.out, b)))
                k = next((i for i, (x, _) in enumerate(pending) if ready(x)), None)
                if k is None:
                    break
                j, ident = pending.pop(k)
                sets, files = twin_sets(j, lambda b: os.path.join(a.out, b))
                if sets:
                    j.cmd = j.cmd + sets
                    ident["packed_from"] = files
                os.makedirs(j.folder, exist_ok=True)
                ident["attempts"] = (read_json(os.path.join(j.folder, CASE_FILE)) or {}).get("attempts", [])
                ident["started"] = now()
                ident["last_rc"] = None
                write_json(os.path.join(j.folder, CASE_FILE), ident)
                with open(j.log, "a") as f:
                    f.write("=== study.py %s: %s\n" % (now(), " ".join(j.cmd)))
                logf = open(j.log, "a")
                j.start = time.time()
                j.proc = subprocess.Popen(j.cmd, stdout=logf, stderr=subprocess.STDOUT, env=env,
                                          start_new_session=True)
                logf.close()
                ident["pid"] = j.proc.pid
                write_json(os.path.join(j.folder, CASE_FILE), ident)
                what = "restart from step %d" % j.restart_step if j.restart_step is not None else "start"
                print("%-26s %s -> %s (log %s)" % (j.case["name"], what, j.target, j.log))
                running.append(j)
            time.sleep(0.2)
            for j in list(running):
                if j.proc.poll() is not None:
                    running.remove(j)
                    record_exit(j, finished, failed)
                    if finished and finished[-1]["case"] == j.case["name"] and finished[-1]["wall_s"] > 0:
                        rates.append(finished[-1]["steps_run"] / finished[-1]["wall_s"])
            if time.time() - last_report >= a.progress_every and (running or pending):
                last_report = time.time()
                progress(running, pending, rates, a.jobs, t0, len(finished), len(jobs))
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    return report(failed, skipped, finished, a)


def now():
    return datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ")


def write_done(folder, case, target, steps, log, wall=None, restart_step=None):
    p = parse_log(log)
    ident = read_json(os.path.join(folder, CASE_FILE)) or {}
    step_s = sum(x["seconds"] for x in p["attempts"])
    steps_run = sum(x["steps"] for x in p["attempts"])
    write_json(os.path.join(folder, DONE_FILE), {
        "case": case["name"], "steps": steps, "target_steps": target, "finished": now(),
        "pack_s": p["pack_s"], "wall_s_last_attempt": wall, "wall_s": sum(x["wall_s"] for x in ident.get("attempts", [])) or wall,
        # the step of the last restart (radial_analysis continues from the samples in the
        # checkpoint: docs/analysis.md, Files).
        "analysis_from_step": restart_step or 0, "stepping_s": step_s, "steps_run": steps_run, "attempts": len(p["attempts"]),
        "node_updates_per_s": (sum(x["mlups"] * x["seconds"] for x in p["attempts"]) * 1e6 / step_s) if step_s else None,
        "vertices": p["vertices"],
        "vertex_updates_per_s": (p["vertices"] * steps_run / step_s) if (p["vertices"] and step_s) else None,
    })


def record_exit(j, finished, failed, interrupted=False):
    rc = j.proc.returncode
    wall = time.time() - j.start
    ident = read_json(os.path.join(j.folder, CASE_FILE)) or {}
    ident["last_rc"] = rc
    ident["finished"] = now()
    ident.setdefault("attempts", []).append({"rc": rc, "wall_s": wall, "restart_step": j.restart_step,
                                             "target_steps": j.target, "finished": now()})
    write_json(os.path.join(j.folder, CASE_FILE), ident)
    with open(j.log, "a") as f:
        f.write("=== study.py %s: exit %s after %.1f s\n" % (now(), rc, wall))
    name = j.case["name"]
    if rc == 0:
        step, _ = newest_checkpoint(j.folder)
        write_done(j.folder, j.case, j.target, max(step or 0, j.target), j.log, wall, j.restart_step)
        finished.append({"case": name, "wall_s": wall, "steps_run": j.target - (j.restart_step or 0)})
        print("%-26s done in %s" % (name, fmt_time(wall)))
    elif interrupted or rc in (130, 143):
        step, _ = newest_checkpoint(j.folder)
        print("%-26s stopped at its checkpoint (step %s); it resumes from there" % (name, step))
    else:
        failed.append((name, "hemoscale exited with %s" % rc, j.log))
        print("%-26s FAILED (exit %s); log %s" % (name, rc, j.log))


def progress(running, pending, rates, jobs, t0, ndone, ntotal):
    parts, remaining = [], 0.0
    mean_rate = (sum(rates) / len(rates)) if rates else None
    for j in running:
        p = last_progress(j.log)
        if p and p["rate"] > 0:
            left = (p["total"] - p["step"]) / p["rate"]
            remaining += left
            parts.append("%s %d/%d (%d%%, ETA %s)" % (j.case["name"], p["step"], p["total"], p["pct"], fmt_time(left)))
            mean_rate = mean_rate or p["rate"]
        else:
            parts.append("%s setting up" % j.case["name"])
    for j, _ in pending:
        if mean_rate:
            remaining += (j.target - (j.restart_step or 0)) / mean_rate
    eta = remaining / max(1, jobs) if mean_rate else None
    print("[%s] %d/%d finished, %d running, %d waiting; ETA %s%s | %s" %
          (fmt_time(time.time() - t0), ndone, ntotal, len(running), len(pending), fmt_time(eta),
           " (waiting cases at the mean step rate so far)" if pending else "", "; ".join(parts)), flush=True)


def report(failed, skipped, finished, a):
    if failed:
        for name, why, log in failed:
            sys.stderr.write("study.py: case '%s' failed: %s\n  log: %s\n" % (name, why, log))
            for l in tail_lines(log, 4):
                sys.stderr.write("    | %s\n" % l)
        sys.stderr.write("study.py: %d case(s) failed: %s\n" % (len(failed), ", ".join(f[0] for f in failed)))
        return 1
    print("all cases done (%d run now, %d done before)" % (len(finished), len(skipped)))
    return 0


# ---------------------------------------------------------------------------------------------
# status

def cmd_status(a, studies, base):
    cases = select(studies, a.study or "all")
    print("%-26s %-12s %s" % ("case", "state", "detail"))
    for c in cases:
        folder = os.path.join(a.out, c["name"])
        state, d = case_state(folder)
        if state == "done":
            detail = "%d steps, stepping %s over %d attempt(s)" % (d.get("steps", 0), fmt_time(d.get("stepping_s")),
                                                                    d.get("attempts", 0))
        elif state in ("partial", "failed"):
            if d.get("refused"):
                detail = "deck refused by hemoscale info: %s" % d["refused"]
            elif d.get("step") is None:
                detail = "started, no checkpoint yet (starts over), target %s steps" % d.get("target_steps")
            else:
                detail = "checkpoint at step %s of %s (resumes from it)" % (d.get("step"), d.get("target_steps"))
            if state == "failed":
                detail += ", last exit %s, log %s" % (d.get("last_rc"), os.path.join(folder, LOG_FILE))
        else:
            detail = ""
        print("%-26s %-12s %s" % (c["name"], state, detail))
    return 0


# ---------------------------------------------------------------------------------------------
# figures

def find_results(folder):
    """The radial_analysis result file of a case folder (`<module>_analysis.h5` with the averages)."""
    import h5py
    for p in sorted(glob.glob(os.path.join(folder, "*_analysis.h5"))):
        try:
            with h5py.File(p, "r") as f:
                if "concentration_average" in f and "r_mid" in f:
                    return p
        except Exception:
            continue
    return None


def read_results(path):
    import h5py
    import numpy as np
    r = {"path": path, "sets": {}, "attrs": {}}
    with h5py.File(path, "r") as f:
        for k in ("r_mid", "r_in", "r_out", "concentration_average", "concentration_average_error", "drr", "drr_error",
                  "phi_average", "phi_average_error", "shear_rate_average", "shear_rate_average_error"):
            if k in f:
                r["sets"][k] = np.array(f[k][()], dtype=float)
        for k, v in f.attrs.items():
            if isinstance(v, bytes):
                v = v.decode(errors="replace")
            elif hasattr(v, "item") and getattr(v, "size", 1) == 1:
                v = v.item()
            r["attrs"][k] = v
    return r


def attr(r, k):
    v = r["attrs"].get(k)
    try:
        v = float(v)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def cmd_figures(a, studies, base):
    try:
        import h5py
        import numpy as np
        del h5py   # imported here only to fail early with the reason
        import matplotlib
        matplotlib.use("Agg")
        import warnings
        warnings.filterwarnings("ignore", message=".*converting a masked element to nan.*")
        import matplotlib.pyplot as plt
    except ImportError as e:
        fail("figures need numpy, h5py and matplotlib (/usr/bin/python3 has them): %s" % e)
    names = list(studies) if a.study == "all" else [a.study]
    for n in names:
        if n not in studies:
            fail("unknown study '%s' (known: %s, all)" % (n, ", ".join(studies)))
    figdir = a.fig_dir or os.path.join(a.out, "figures")
    os.makedirs(figdir, exist_ok=True)
    status = 0
    for sname in names:
        st = studies[sname]
        rows, res = [], {}
        for c in st["cases"]:
            folder = os.path.join(a.out, c["name"])
            state, d = case_state(folder)
            path = find_results(folder) if os.path.isdir(folder) else None
            p = parse_log(os.path.join(folder, LOG_FILE))
            row = {"case": c["name"], "x": c["x"], "state": state, "results": path}
            done = read_json(os.path.join(folder, DONE_FILE)) or {}
            step_s = sum(x["seconds"] for x in p["attempts"])
            steps_run = sum(x["steps"] for x in p["attempts"])
            row["steps"] = done.get("steps") if state == "done" else d.get("step")
            row["wall_s"] = done.get("wall_s")
            row["analysis_from_step"] = done.get("analysis_from_step")
            row["stepping_s"] = step_s or None
            row["pack_s"] = p["pack_s"] or None
            row["equilibrium"] = p["equilibrium"]
            row["node_updates_per_s"] = (sum(x["mlups"] * x["seconds"] for x in p["attempts"]) * 1e6 / step_s) if step_s else None
            row["vertex_updates_per_s"] = (p["vertices"] * steps_run / step_s) if (p["vertices"] and step_s) else None
            if path:
                r = read_results(path)
                res[c["name"]] = (c, r)
                db = attr(r, "diffusivity_brownian")
                for k in ("bulk_drr", "bulk_drr_error", "margination_ratio", "margination_ratio_error",
                          "apparent_viscosity", "apparent_viscosity_error", "hematocrit_discharge_average",
                          "hematocrit_tube_average", "hematocrit_ratio", "cfl_thickness_average",
                          "cfl_thickness_average_error", "drr_core", "drr_cfl"):
                    row[k] = attr(r, k)
                # The paper's "D_rr in the RBC-laden region ~10x the CFL's" (size study, microscale).
                if row["drr_core"] is not None and row["drr_cfl"]:
                    row["drr_core_over_cfl"] = row["drr_core"] / row["drr_cfl"]
                row["bulk_drr_over_DB"] = row["bulk_drr"] / db if (row["bulk_drr"] is not None and db) else None
                row["bulk_drr_over_DB_error"] = row["bulk_drr_error"] / db if (row["bulk_drr_error"] is not None and db) else None
            rows.append(row)
        by_name = {r["case"]: r for r in rows}
        for c in st["cases"]:
            twin = by_name.get(c["name"])
            base_row = by_name.get(c["resid_of"]) if c["resid_of"] else None
            if twin is None or base_row is None or twin.get("bulk_drr_over_DB") is None:
                continue
            base_row["resid_drr_over_DB"] = twin["bulk_drr_over_DB"]
            if base_row.get("bulk_drr_over_DB") is not None:
                base_row["thermal_part_over_DB"] = base_row["bulk_drr_over_DB"] - twin["bulk_drr_over_DB"]
        if not res:
            sys.stderr.write("study.py: study '%s': no case in '%s' has radial-analysis results yet (run it first: "
                             "study.py run %s)\n" % (sname, a.out, sname))
            status = 1
            continue
        made = draw_study(plt, np, sname, st, res, figdir)
        tab = write_table(sname, st, rows, figdir)
        print("study %s: %d of %d cases with results; %s" % (sname, len(res), len(st["cases"]), ", ".join(made + tab)))
    return status


def _profiles(ax, np, res, key, err, scale):
    drawn = 0
    for name, (c, r) in res.items():
        s = r["sets"]
        if key not in s or "r_mid" not in s:
            continue
        R = attr(r, "tube_radius") or float(np.max(s.get("r_out", s["r_mid"])))
        k = scale(r)
        if k is None:
            continue
        y = s[key] * k
        e = s[err] * k if err in s else None
        ax.errorbar(2 * s["r_mid"] / (2 * R), y, yerr=e, marker="o", ms=3, capsize=2, label=c["label"])
        drawn += 1
    return drawn


def draw_study(plt, np, sname, st, res, figdir):
    made = []
    thermal = {n: v for n, v in res.items() if not v[0]["resid_of"]}
    panels = [
        ("concentration", "concentration_average", "concentration_average_error", lambda r: 1.0,
         r"$C_n(r)/\langle C_n\rangle$"),
        ("drr", "drr", "drr_error", lambda r: (1.0 / attr(r, "diffusivity_brownian")) if attr(r, "diffusivity_brownian") else None,
         r"$D_{rr}(r)/D_B$"),
        ("hematocrit", "phi_average", "phi_average_error", lambda r: 1.0, r"local hematocrit $\phi(r)$"),
        ("shear_rate", "shear_rate_average", "shear_rate_average_error", lambda r: 1.0, r"$\dot\gamma(r)$ (1/s)"),
    ]
    for tag, key, err, scale, ylabel in panels:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        n = _profiles(ax, np, thermal, key, err, scale)
        if n == 0:
            plt.close(fig)
            continue
        ax.set_xlabel(r"$2r/d_v$")
        ax.set_ylabel(ylabel)
        ax.set_title("%s study: %s" % (sname, tag.replace("_", " ")))
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        path = os.path.join(figdir, "%s_%s.png" % (sname, tag))
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        made.append(path)
    # Scalars against the study's parameter (the size study's Fig. size2 b and d).
    xs = [(c["x"], c, r) for c, r in thermal.values() if isinstance(c["x"], (int, float))]
    xs.sort(key=lambda t: t[0])
    resid = {v[0]["resid_of"]: v for v in res.values() if v[0]["resid_of"]}
    xl = "%s (%s)" % (st["x_name"], st["x_unit"]) if st["x_unit"] else st["x_name"]
    mr = [(x, attr(r, "margination_ratio"), attr(r, "margination_ratio_error")) for x, c, r in xs]
    mr = [t for t in mr if t[1] is not None]
    if mr:
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.errorbar([t[0] for t in mr], [t[1] for t in mr], yerr=[t[2] or 0 for t in mr], marker="o", capsize=2)
        if st["log_x"]:
            ax.set_xscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(r"$C_n^{CFL}/\langle C_n\rangle^{non-CFL}$")
        ax.set_title("%s study: margination ratio" % sname)
        ax.grid(alpha=0.3)
        path = os.path.join(figdir, "%s_margination.png" % sname)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        made.append(path)
    bd = []
    for x, c, r in xs:
        db = attr(r, "diffusivity_brownian")
        b, e = attr(r, "bulk_drr"), attr(r, "bulk_drr_error")
        if db and b is not None:
            rr = resid.get(c["name"])
            rb = attr(rr[1], "bulk_drr") if rr else None
            re_ = attr(rr[1], "bulk_drr_error") if rr else None
            bd.append((x, db, b, e or 0.0, rb, re_ or 0.0))
    if len(bd) >= 1 and (st["log_x"] or resid):
        fig, ax = plt.subplots(figsize=(5.5, 4))
        X = [t[0] for t in bd]
        ax.errorbar(X, [t[2] for t in bd], yerr=[t[3] for t in bd], marker="o", capsize=2, label=r"$\langle D_{rr}\rangle$")
        ax.plot(X, [t[1] for t in bd], "k--", label=r"$D_B$ (Stokes-Einstein)")
        rs = [t for t in bd if t[4] is not None]
        if rs:
            ax.errorbar([t[0] for t in rs], [t[4] for t in rs], yerr=[t[5] for t in rs], marker="s", capsize=2,
                        label=r"$\langle D_{rr}^{RBC}\rangle$ (RESID, $S_p = 0$)")
            ax.errorbar([t[0] for t in rs], [t[2] - t[4] for t in rs], yerr=[math.hypot(t[3], t[5]) for t in rs],
                        marker="^", capsize=2, label=r"$\langle D_{rr}\rangle - \langle D_{rr}^{RBC}\rangle$")
        if st["log_x"]:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(r"bulk radial diffusivity (m$^2$/s)")
        ax.set_title("%s study: bulk radial diffusivity" % sname)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        path = os.path.join(figdir, "%s_bulk_drr.png" % sname)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        made.append(path)
        # The paper's Fig. size2 d normalised: <D_rr>/D_B, <D_rr^RBC>/D_B (its right axis) and
        # (<D_rr> - <D_rr^RBC>)/D_B, which the paper finds at 1 (RESID adds linearly to Brownian motion).
        fig, ax = plt.subplots(figsize=(5.5, 4))
        ax.errorbar(X, [t[2] / t[1] for t in bd], yerr=[t[3] / t[1] for t in bd], marker="o", capsize=2,
                    label=r"$\langle D_{rr}\rangle/D_B$")
        if rs:
            ax.errorbar([t[0] for t in rs], [t[4] / t[1] for t in rs], yerr=[t[5] / t[1] for t in rs], marker="s",
                        capsize=2, label=r"$\langle D_{rr}^{RBC}\rangle/D_B$ (RESID)")
            ax.errorbar([t[0] for t in rs], [(t[2] - t[4]) / t[1] for t in rs],
                        yerr=[math.hypot(t[3], t[5]) / t[1] for t in rs], marker="^", capsize=2,
                        label=r"$(\langle D_{rr}\rangle - \langle D_{rr}^{RBC}\rangle)/D_B$")
        ax.axhline(1.0, color="k", ls="--", lw=0.8)
        if st["log_x"]:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xl)
        ax.set_ylabel(r"bulk radial diffusivity / $D_B$")
        ax.set_title("%s study: bulk radial diffusivity over D_B" % sname)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        path = os.path.join(figdir, "%s_drr_over_DB.png" % sname)
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)
        made.append(path)
    return made


COLUMNS = [("case", "case"), ("x", "x"), ("state", "state"), ("steps", "steps"), ("analysis_from_step", "analysis from step"),
           ("wall_s", "wall time (s)"), ("pack_s", "packing (s)"), ("stepping_s", "stepping time (s)"),
           ("node_updates_per_s", "node updates/s"), ("vertex_updates_per_s", "vertex updates/s"),
           ("equilibrium", "equilibrium (radial_analysis)"), ("bulk_drr_over_DB", "<D_rr>/D_B"), ("bulk_drr_over_DB_error", "error"),
           ("resid_drr_over_DB", "<D_rr^RBC>/D_B (RESID twin)"), ("thermal_part_over_DB", "(<D_rr> - <D_rr^RBC>)/D_B"),
           ("margination_ratio", "C_n^CFL/<C_n>^non-CFL"), ("margination_ratio_error", "error"),
           ("drr_core_over_cfl", "D_rr RBC-laden / CFL"),
           ("cfl_thickness_average", "delta_CFL (m)"), ("cfl_thickness_average_error", "error"),
           ("apparent_viscosity", "apparent viscosity / plasma"), ("apparent_viscosity_error", "error"),
           ("hematocrit_tube_average", "tube hematocrit"), ("hematocrit_discharge_average", "discharge hematocrit"),
           ("hematocrit_ratio", "H_t/H_d")]


def _fmt(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "%.4g" % v
    return str(v)


def write_table(sname, st, rows, figdir):
    csv_path = os.path.join(figdir, "%s_summary.csv" % sname)
    md_path = os.path.join(figdir, "%s_summary.md" % sname)
    with open(csv_path, "w") as f:
        f.write(",".join(k for k, _ in COLUMNS) + "\n")
        for r in rows:
            f.write(",".join(_fmt(r.get(k)) for k, _ in COLUMNS) + "\n")
    with open(md_path, "w") as f:
        f.write("| %s |\n" % " | ".join(h.replace("x", st["x_name"], 1) if k == "x" else h for k, h in COLUMNS))
        f.write("|%s\n" % ("---|" * len(COLUMNS)))
        for r in rows:
            f.write("| %s |\n" % " | ".join(_fmt(r.get(k)) for k, _ in COLUMNS))
    return [csv_path, md_path]


# ---------------------------------------------------------------------------------------------

def main():
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)   # `study.py status | head` ends quietly
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--table", help="study table (JSON) instead of the built-in one")
    sub = ap.add_subparsers(dest="cmd")
    r = sub.add_parser("run", help="run (or resume) a study's cases")
    r.add_argument("study")
    r.add_argument("--jobs", type=int, default=1, help="cases side by side (jobs x threads <= cores)")
    r.add_argument("--threads", type=int, default=None, help="threads per case (default: cores / jobs)")
    r.add_argument("--steps", type=int, help="run each case to this step count instead of the deck's duration")
    r.add_argument("--set", action="append", default=[], help="deck override for every case (repeatable)")
    r.add_argument("--out", default=os.path.join("out", "paper"))
    r.add_argument("--hemoscale", default=os.path.join(ROOT, "build", "drivers", "hemoscale"))
    r.add_argument("--no-resid", action="store_true", help="skip the RESID (noise-off) cases of the size study")
    r.add_argument("--only", nargs="+", help="run only these cases of the study")
    r.add_argument("--state-hash", action="store_true", help="pass --state-hash (the hashes end up in each log)")
    r.add_argument("--oversubscribe", action="store_true", help="allow jobs x threads > cores")
    r.add_argument("--progress-every", type=float, default=30.0, help="seconds between progress lines")
    s = sub.add_parser("status", help="cases done / partial / not started")
    s.add_argument("study", nargs="?", default="all")
    s.add_argument("--out", default=os.path.join("out", "paper"))
    f = sub.add_parser("figures", help="the paper's figures and a summary table from the cases' results")
    f.add_argument("study")
    f.add_argument("--out", default=os.path.join("out", "paper"), help="the sweep's folder")
    f.add_argument("--fig-dir", help="where the figures go (default OUT/figures)")
    sub.add_parser("list", help="the studies and their cases")
    a = ap.parse_args()
    if not a.cmd:
        ap.print_help()
        return 2
    studies, base = load_table(a.table)
    if a.cmd == "list":
        for n, st in studies.items():
            print("%s (x = %s): %s" % (n, st["x_name"], ", ".join(c["name"] for c in st["cases"])))
        return 0
    if a.cmd == "run":
        if a.threads is None:
            a.threads = max(1, (os.cpu_count() or 1) // max(1, a.jobs))
        return cmd_run(a, studies, base)
    if a.cmd == "status":
        return cmd_status(a, studies, base)
    return cmd_figures(a, studies, base)


if __name__ == "__main__":
    sys.exit(main())
