#!/usr/bin/env python3
"""test_signals.py UMBRA -- signals during the write of an output (issue 26,
item 8): every signal that would end umbra removes its temporary file
first and then ends it as it would have; a signal umbra was started with
ignored (nohup, a shell's background job) stays ignored; a temporary file
left by a umbra killed with SIGKILL is removed by the next umbra that
writes the same output, and nothing else is."""
import glob
import os
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

UMBRA = os.path.abspath(sys.argv[1])
CAUGHT = [signal.SIGHUP, signal.SIGINT, signal.SIGQUIT, signal.SIGTERM, signal.SIGUSR1, signal.SIGUSR2,
          signal.SIGALRM, signal.SIGPIPE, signal.SIGVTALRM, signal.SIGPROF, signal.SIGXCPU, signal.SIGXFSZ]
fails = checks = 0


def ok(cond, what):
    global fails, checks
    checks += 1
    if not cond:
        fails += 1
        print("FAILED: " + what, file=sys.stderr)


def start(args, ignore=(), fsize=None):
    """umbra with every signal at its default action (a shell's background
    job ignores SIGINT and SIGQUIT) except those in ignore; no core files."""
    def setup():
        for s in CAUGHT:
            signal.signal(s, signal.SIG_IGN if s in ignore else signal.SIG_DFL)
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
    return subprocess.Popen([UMBRA] + args, preexec_fn=setup, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)


def wait_for_tmp(proc, pattern, timeout=120):
    """The temporary file's name once it exists (the write has begun)."""
    end = time.time() + timeout
    while time.time() < end and proc.poll() is None:
        found = glob.glob(pattern)
        if found:
            return found[0]
        time.sleep(0.0005)
    return None


def tmps(d):
    return sorted(n for n in os.listdir(d) if ".tmp" in n)


def clear_tmps(d):
    for n in tmps(d):
        os.remove(os.path.join(d, n))


def main():
    d = tempfile.mkdtemp()
    try:
        run(d)
    finally:
        shutil.rmtree(d)
    print("test_signals: %d checks, %d failed" % (checks, fails))
    return 1 if fails else 0


def run(d):
    vol = os.path.join(d, "v.raw")
    with open(vol, "wb") as f:
        f.write(bytes(range(12)))
    raw = [vol, "--raw", "3,2,2,uint8", "--quiet"]
    keep = os.path.join(d, "keep.png")
    subprocess.run([UMBRA, "render"] + raw + ["-o", keep, "--size", "24x20"], check=True)
    out = os.path.join(d, "out.png")
    # A big image of a tiny volume: the render is quick, the PNG's
    # encoding takes long enough to be interrupted.
    big = ["render"] + raw + ["-o", out, "--size", "3072x3072", "--shadows", "none"]

    # Each signal during the write: the temporary file removed, the process
    # ended by that signal, the existing output untouched.
    for sig in CAUGHT:
        name = signal.Signals(sig).name
        shutil.copy(keep, out)
        p = start(big)
        t = wait_for_tmp(p, out + ".tmp*")
        if t:
            p.send_signal(sig)
        p.wait(timeout=300)
        err = p.stderr.read().decode(errors="replace").strip()
        ok(t is not None, "%s: the write began (status %s, %s)" % (name, p.returncode, err))
        ok(p.returncode == -sig, "%s ends umbra by that signal (status %s, %s)" % (name, p.returncode, err))
        ok(not tmps(d), "%s: no temporary file left (%s)" % (name, tmps(d)))
        ok(open(out, "rb").read() == open(keep, "rb").read(), "%s: the existing output is untouched" % name)
        clear_tmps(d)     # judge each signal on its own

    # A file size limit (ulimit -f) hit by the write itself: SIGXFSZ.
    pfm = os.path.join(d, "out.pfm")
    subprocess.run([UMBRA, "render"] + raw + ["-o", pfm, "--size", "24x20"], check=True)
    before = open(pfm, "rb").read()
    p = start(["render"] + raw + ["-o", pfm, "--size", "1024x1024"], fsize=1 << 20)
    p.wait(timeout=300)
    ok(p.returncode == -signal.SIGXFSZ, "ulimit -f: ended by SIGXFSZ (status %s)" % p.returncode)
    ok(not tmps(d), "ulimit -f: no temporary file left (%s)" % tmps(d))
    ok(open(pfm, "rb").read() == before, "ulimit -f: the existing output is untouched")
    clear_tmps(d)

    # Inherited SIG_IGN stays ignored (nohup umbra render ... &).
    slow = ["render"] + raw + ["-o", out, "--size", "3000x3000", "--shadows", "raymarch", "--step", "0.01"]
    for sig in (signal.SIGHUP, signal.SIGINT):
        name = signal.Signals(sig).name
        p = start(slow, ignore=(sig,))
        time.sleep(0.5)
        p.send_signal(sig)
        time.sleep(1.0)
        alive = p.poll() is None
        p.terminate()
        p.wait(timeout=300)
        ok(alive, "%s ignored by the caller stays ignored (status %s)" % (name, p.returncode))
        ok(p.returncode == -signal.SIGTERM, "%s ignored: SIGTERM still ends umbra (status %s)" % (name, p.returncode))

    # SIGKILL cannot be caught: the next write of the same output removes
    # what it left, and only that.
    shutil.copy(keep, out)
    p = start(big)
    t = wait_for_tmp(p, out + ".tmp*")
    if t:
        p.kill()
    p.wait(timeout=300)
    left = tmps(d)
    ok(t is not None and os.path.basename(t) in left and ("-%d-" % p.pid) in t,
       "SIGKILL leaves a temporary file named with the writer's pid (%s)" % left)
    dead = subprocess.Popen(["true"])
    dead.wait()
    decoys = {
        "out.png.tmp-%d-aB3dE9" % os.getpid(): "a live writer's",
        "other.png.tmp-%d-qwerty" % dead.pid: "another output's",
        "out.png.tmp-%d-abc" % dead.pid: "not of the pattern",
        "out.png.tmp-%d-abcdefg" % dead.pid: "not of the pattern",
        "out.png.tmp-x%d-abcdef" % dead.pid: "not of the pattern",
        "out.png.tmpl-%d-abcdef" % dead.pid: "not of the pattern",
    }
    for n in decoys:
        open(os.path.join(d, n), "w").write("x")
    os.mkdir(os.path.join(d, "out.png.tmp-%d-zzzzzz" % dead.pid))
    stale = os.path.join(d, "out.png.tmp-%d-Qw3rty" % dead.pid)
    open(stale, "w").write("left by a crash")
    r = subprocess.run([UMBRA, "render"] + raw + ["-o", out, "--size", "24x20"], stderr=subprocess.PIPE)
    ok(r.returncode == 0, "the next render succeeds (%s)" % r.stderr.decode(errors="replace"))
    ok(not (t and os.path.exists(t)), "the next write removes the file SIGKILL left (%s)" % tmps(d))
    ok(not os.path.exists(stale), "the next write removes a dead writer's temporary file")
    for n, why in decoys.items():
        ok(os.path.exists(os.path.join(d, n)), "%s is kept (%s)" % (n, why))
    ok(os.path.isdir(os.path.join(d, "out.png.tmp-%d-zzzzzz" % dead.pid)), "a folder of the pattern is kept")


if __name__ == "__main__":
    sys.exit(main())
