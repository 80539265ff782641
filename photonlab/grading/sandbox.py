"""The sandbox a student's code runs in: an unprivileged, jailed, limited child process.

Every graded test runs the student's code in a fresh process tree started by
:func:`start`. On Linux it is built from what the kernel and the standard library give:

- **identity**: run as root (Gradescope), the grader gives each concurrent test a uid of its
  own (``PHOTONLAB_SANDBOX_UID``, default 61000, plus the slot number) that owns nothing on
  the machine; run as a normal user, a user namespace maps the user to an unprivileged uid
  in the jail, whose capabilities are gone once the worker starts;
- **namespaces**: its own mount, PID, network, IPC and UTS namespaces. The network
  namespace has only a loopback that is down; the PID namespace shows the student's own
  processes only, and when its first process (the worker) dies the kernel kills every
  other one. So nothing the student starts, with ``setsid``, double forks or anything
  else, outlives the test;
- **files**: a new root on a small tmpfs holding read-only binds of the system and of
  Python (``/usr``, the interpreter, its site-packages, the photonlab package), the
  student's files at ``/submission`` (a copy), ``/dev/null`` and friends, a private
  ``/proc`` and a writable ``/tmp`` with a total size cap. The grader's results, the
  hidden tests, the reference data and everything else on the machine are not there;
- **limits**: hard ``setrlimit`` limits (address space, CPU time, file size, processes, open
  files, no core files) that the child cannot raise, ``PR_SET_NO_NEW_PRIVS``, a scrubbed
  environment and no terminal.

Where the kernel refuses namespaces (a locked-down container, or not Linux), the sandbox
falls back to what is left -- the uid (as root), a session of its own and the hard limits --
and :func:`describe` says so.

The launcher (``python -m photonlab.grading.sandbox``, run by :func:`start`) sets this
up, starts the worker as the jail's first process, and waits for it. The grader stops a
test by sending the launcher SIGTERM: it kills the jail's first process and returns only
after the kernel has reaped every process of the jail.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import os
import signal
import subprocess
import sys
from pathlib import Path

#: Linux clone flags (sched.h).
CLONE_NEWNS, CLONE_NEWUTS, CLONE_NEWIPC = 0x00020000, 0x04000000, 0x08000000
CLONE_NEWUSER, CLONE_NEWPID, CLONE_NEWNET = 0x10000000, 0x20000000, 0x40000000
#: mount(2) flags.
MS_RDONLY, MS_NOSUID, MS_NODEV, MS_NOEXEC = 1, 2, 4, 8
MS_REMOUNT, MS_BIND, MS_REC, MS_PRIVATE = 32, 4096, 16384, 1 << 18
MS_NOATIME, MS_NODIRATIME, MS_RELATIME = 1024, 2048, 1 << 21
#: prctl(2) options.
PR_SET_PDEATHSIG, PR_SET_NO_NEW_PRIVS = 1, 38

#: Base uid of the sandbox when the grader runs as root.
BASE_UID = 61000
#: The jail's first uid when the grader runs as a normal user (inside its user namespace).
JAIL_UID = 1000
#: Device nodes visible in the jail.
DEVICES = ("null", "zero", "random", "urandom")

_libc = None


def _c():
    global _libc
    if _libc is None:
        _libc = ctypes.CDLL(ctypes.util.find_library("c") or None, use_errno=True)
    return _libc


def _check(result, what):
    if result != 0:
        err = ctypes.get_errno()
        raise OSError(err, f"{what}: {os.strerror(err)}")


def unshare(flags):
    """unshare(2), from the standard library where it has it (Python 3.12+)."""
    if hasattr(os, "unshare"):
        os.unshare(flags)
    else:
        _check(_c().unshare(ctypes.c_int(flags)), "unshare")


def mount(source, target, fstype, flags, data=None):
    """mount(2)."""
    enc = (lambda s: None if s is None else os.fsencode(s))
    _check(_c().mount(enc(source), enc(target), enc(fstype), ctypes.c_ulong(flags), enc(data)),
           f"mount {target}")


def prctl(option, value):
    _check(_c().prctl(ctypes.c_int(option), ctypes.c_ulong(value), ctypes.c_ulong(0), ctypes.c_ulong(0),
                      ctypes.c_ulong(0)), "prctl")


def sandbox_uid(slot):
    """The uid of concurrent slot ``slot`` when the grader runs as root."""
    base = int(os.environ.get("PHOTONLAB_SANDBOX_UID", BASE_UID))
    return base + int(slot)


class claim_uid:
    """Context manager: an unused sandbox uid, held (by a lock file) for one test.

    Only as root; elsewhere it yields None. Two graders on one machine (or a class graded
    in parallel) never share a uid, so killing by uid never touches another's test.
    """

    def __init__(self, count=1024):
        self.count, self.fd, self.uid = count, None, None

    def __enter__(self):
        if os.geteuid() != 0:
            return None
        import fcntl

        folder = Path(os.environ.get("PHOTONLAB_SANDBOX_LOCKS", "/tmp/photonlab-sandbox-locks"))
        folder.mkdir(mode=0o700, exist_ok=True)
        st = folder.lstat()
        if not folder.is_dir() or folder.is_symlink() or st.st_uid != 0 or st.st_mode & 0o022:
            raise RuntimeError(f"{folder} must be a folder owned by root and writable by root only")
        base = sandbox_uid(0)
        for uid in range(base, base + self.count):
            fd = os.open(folder / f"{uid}.lock", os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o600)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(fd)
                continue
            self.fd, self.uid = fd, uid
            return uid
        raise RuntimeError(f"all {self.count} sandbox uids from {base} are in use")

    def __exit__(self, *exc):
        if self.fd is not None:
            _kill_uid(self.uid)
            os.close(self.fd)
        return False


# --------------------------------------------------------------------------- capabilities

_mode = None


def mode():
    """How this machine isolates a child: ``"root"``, ``"userns"`` or ``"basic"``.

    ``root``: the grader is root; children run as a sandbox uid inside namespaces.
    ``userns``: a normal user with unprivileged user namespaces; children run in
    namespaces as an unprivileged uid of their own namespace. ``basic``: no namespaces
    (not Linux, or the kernel refuses them): a session and hard limits only, plus the
    sandbox uid when run as root. ``PHOTONLAB_SANDBOX=basic`` forces the last, and
    ``PHOTONLAB_SANDBOX=userns`` makes root use a user namespace as a normal user does.
    """
    global _mode
    if _mode is None:
        _mode = _probe_mode()
    return _mode


def _probe_mode():
    forced = os.environ.get("PHOTONLAB_SANDBOX", "")
    if forced == "basic" or not sys.platform.startswith("linux"):
        return "basic"
    # PHOTONLAB_SANDBOX=userns makes root grade as a normal user would (for the tests).
    want = "root" if os.geteuid() == 0 and forced != "userns" else "userns"
    # Try the real thing once, in a throwaway launcher.
    import tempfile

    jail_root = tempfile.mkdtemp(prefix="photonlab_probe_")
    try:
        # A uid of its own, held like a test's: the launcher kills its uid's processes when it
        # ends, so two graders probing at once (a class on Dask workers) must not share one.
        with claim_uid() as uid:
            proc = subprocess.run([sys.executable, "-I", "-c", _BOOT, _package_root(), "probe", want, jail_root,
                                   str(sandbox_uid(0) if uid is None else uid)],
                                  stdin=subprocess.DEVNULL, capture_output=True, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return "basic"
    finally:
        os.rmdir(jail_root)
    return want if proc.returncode == 0 and proc.stdout.strip() == b"jail ok" else "basic"


def describe():
    """One line saying what the sandbox guarantees on this machine (printed by ``grade``)."""
    m = mode()
    if m == "root":
        return (f"sandbox: uid {sandbox_uid(0)}+ (no privileges), own mount/PID/network namespaces, read-only "
                "system, private /tmp, hard limits")
    if m == "userns":
        return ("sandbox: user namespace (unprivileged uid, no capabilities), own mount/PID/network "
                "namespaces, read-only system, private /tmp, hard limits")
    return ("sandbox: BASIC ONLY (no namespaces on this machine): hard limits and a session of its own"
            + (", sandbox uid" if os.geteuid() == 0 else "; the child runs as your own user and can "
                                                          "see your files and the network"))


def _package_root():
    """The folder that holds the ``photonlab`` package."""
    return str(Path(__file__).resolve().parents[2])


# ------------------------------------------------------------------------------ the launch

def jail_paths(extra=()):
    """The host paths bound read-only into the jail: the system, Python and photonlab.

    Returns
    -------
    list of str
        Real paths, none inside another.
    """
    candidates = ["/usr", "/bin", "/sbin", "/lib", "/lib32", "/lib64", "/libx32",
                  "/etc/ld.so.cache", "/etc/localtime",
                  sys.prefix, sys.base_prefix, sys.exec_prefix, os.path.dirname(os.path.realpath(sys.executable)),
                  _package_root(), *extra]
    # Where imports come from: the standard library and site-packages (also those a .pth
    # adds). Not the grader's current folder, which ``python -m`` puts first on sys.path.
    cwd = os.path.realpath(os.getcwd())
    for p in sys.path:
        if not p or not os.path.exists(p):
            continue
        real = os.path.realpath(p)
        if real == cwd and real != os.path.realpath(_package_root()):
            continue
        if real.endswith(("site-packages", "dist-packages")) or any(
                real.startswith(os.path.realpath(x)) for x in (sys.prefix, sys.base_prefix, sys.exec_prefix)):
            candidates.append(real)
    found = []
    for p in candidates:
        if os.path.islink(p) and os.path.dirname(p) == "/":
            found.append(p)            # /bin -> usr/bin on merged-/usr systems: a symlink in the jail
            continue
        p = os.path.realpath(p)
        if os.path.exists(p):
            found.append(p)
    found = sorted(set(found), key=lambda s: (s.count("/"), s))
    kept = []
    for p in found:
        if not any(p == k or p.startswith(k.rstrip("/") + "/") for k in kept if not os.path.islink(k)):
            kept.append(p)
    return kept


def check_reachable(uid, whole_path=False):
    """Raise PermissionError unless ``uid`` can read and enter every folder bound into the jail.

    In the jail only the bound folders themselves matter (their parents are the jail's);
    without one (``whole_path``), every folder on the way to them must be enterable too.
    """
    for path in jail_paths():
        if os.path.islink(path) and os.path.dirname(path) == "/":
            continue
        chain = [path]
        if whole_path:
            chain = [str(p) for p in reversed(Path(path).parents)][1:] + [path]
        for p in chain:
            st = os.stat(p)
            mode = st.st_mode
            ok = mode & 0o005 == 0o005 if os.path.isdir(p) else mode & 0o004
            if not ok and st.st_uid != uid:
                raise PermissionError(f"the sandbox uid {uid} cannot enter {p} (mode {mode & 0o777:o}), where "
                                      f"photonlab's Python lives; make it readable by all (chmod o+rx {p}) or "
                                      "install Python and photonlab elsewhere")


_preflight = None


def preflight():
    """Check once that children can start here; raise PhotonlabError (for the instructor) if not."""
    global _preflight
    if _preflight is None:
        from ..errors import PhotonlabError

        if os.geteuid() == 0 and mode() in ("root", "basic"):
            try:
                check_reachable(sandbox_uid(0), whole_path=mode() == "basic")
            except PermissionError as exc:
                raise PhotonlabError(str(exc)) from None
        _preflight = True


def start(worker_argv, request, *, uid, limits, jail_root, submission, masks=(), result_fd, output_fd):
    """Start the launcher of one sandboxed child; return its :class:`subprocess.Popen`.

    Parameters
    ----------
    worker_argv : list of str
        The worker's command line, run inside the jail.
    request : bytes
        What the worker reads on its standard input.
    uid : int or None
        The sandbox uid (as root; see :func:`claim_uid`), or None.
    jail_root : str
        An empty folder of the grader's, where the jail's root is mounted (in the jail's
        own mount namespace only); the grader removes it afterwards.
    limits : dict
        ``memory_mb``, ``cpu_seconds``, ``file_mb``, ``tmp_mb``, ``processes``, ``open_files``.
    submission : str
        Folder bound read-only at ``/submission``.
    masks : sequence of str
        Host paths hidden (an empty read-only folder) if they fall inside a bound path.
    result_fd, output_fd : int
        Write ends of the grader's pipes: the worker's fd 3, and its stdout and stderr.
    """
    m = mode()
    config = {"mode": m, "argv": list(worker_argv), "uid": uid if m != "userns" else None, "limits": dict(limits),
              "ro": jail_paths(), "jail_root": str(jail_root), "submission": str(submission),
              "masks": [os.path.realpath(x) for x in masks], "env": worker_env(),
              "request": request.decode("latin-1"), "grader": os.getpid(), "result_fd": int(result_fd)}
    proc = subprocess.Popen([sys.executable, "-I", "-c", _BOOT, _package_root(), "launch"],
                            stdin=subprocess.PIPE, stdout=output_fd, stderr=output_fd,
                            pass_fds=(result_fd,), close_fds=True, env={"PATH": os.defpath},
                            cwd="/")
    # The launcher reads its whole configuration before it forks the worker.
    proc.stdin.write(json.dumps(config).encode() + b"\n")
    proc.stdin.close()
    return proc


def worker_env():
    """The scrubbed environment of the worker: nothing of the grader's."""
    return {"PATH": "/usr/local/bin:/usr/bin:/bin", "HOME": "/tmp", "TMPDIR": "/tmp", "LANG": "C.UTF-8",
            "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
            "MPLBACKEND": "Agg", "MPLCONFIGDIR": "/tmp", "PYTHONDONTWRITEBYTECODE": "1"}


# Run as ``python -I -c _BOOT ROOT launch|probe``: photonlab from ROOT, nothing from the
# environment, the current folder or the user's site-packages.
_BOOT = ("import sys; sys.path.insert(0, sys.argv[1]); "
         "from photonlab.grading.sandbox import _launcher_main; _launcher_main(sys.argv[2:])")


def _launcher_main(argv):
    if argv[0] == "probe":
        return _probe_main(*argv[1:4])
    config = json.loads(sys.stdin.buffer.readline())
    sys.exit(launch(config))


def _probe_main(want, jail_root, uid=None):
    """Build a jail around a Python that prints one line, and report whether it worked."""
    config = {"mode": want, "argv": [sys.executable, "-I", "-c", "print('jail ok')"],
              "uid": (sandbox_uid(0) if uid is None else int(uid)) if want == "root" else None, "jail_root": jail_root, "result_fd": None,
              "limits": {"memory_mb": 2048, "cpu_seconds": 10, "file_mb": 1, "tmp_mb": 1, "processes": 16,
                         "open_files": 64},
              "ro": jail_paths(), "submission": None, "masks": [], "env": worker_env(), "request": "",
              "grader": os.getppid()}
    sys.stdout.flush()
    sys.exit(launch(config))


def launch(config):
    """The launcher: build the jail, run the worker as its first process, wait, return its status.

    Runs in its own fresh process (single-threaded, as ``unshare`` wants).
    """
    try:
        prctl(PR_SET_PDEATHSIG, signal.SIGKILL)     # the grader died: so do we, and the jail
    except OSError:
        pass
    if os.getppid() != config["grader"]:
        return 125
    m = config["mode"]
    flags = CLONE_NEWNS | CLONE_NEWPID | CLONE_NEWNET | CLONE_NEWIPC | CLONE_NEWUTS
    outer_uid, outer_gid = os.getuid(), os.getgid()
    if m == "userns":
        flags |= CLONE_NEWUSER
    if m != "basic":
        unshare(flags)
        if m == "userns":
            # One uid and one gid in the jail, both unprivileged, both mapped to the user.
            Path("/proc/self/setgroups").write_text("deny")
            Path("/proc/self/uid_map").write_text(f"{JAIL_UID} {outer_uid} 1")
            Path("/proc/self/gid_map").write_text(f"{JAIL_UID} {outer_gid} 1")
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        try:
            os.close(write_end)
            _enter_jail(config, read_end)
        except BaseException as exc:  # noqa: BLE001 - report and die; never return into the launcher
            try:
                os.write(2, f"photonlab sandbox: cannot start the child: {exc}\n".encode())
            finally:
                os._exit(126)
    os.close(read_end)

    def stop(signum, frame):
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    for sig in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
        signal.signal(sig, stop)
    try:
        data = config["request"].encode("latin-1")
        view = memoryview(data)
        while view:
            view = view[os.write(write_end, view):]
    except OSError:
        pass
    finally:
        os.close(write_end)
    while True:
        try:
            _, status = os.waitpid(pid, 0)
            break
        except ChildProcessError:
            status = 0
            break
        except InterruptedError:
            continue
    if m == "basic":
        _kill_leftovers(pid)
    if config.get("uid") is not None:
        _kill_uid(config["uid"])
    return os.waitstatus_to_exitcode(status) if status else 0


def _enter_jail(config, request_fd):
    """In the child: namespaces' first process. Build the jail, drop everything, exec."""
    m, limits = config["mode"], config["limits"]
    # Die with the launcher while the jail is built, too (a Ctrl-C that reaches the launcher
    # before its handlers are set kills it at once); the uid change below clears this, so it
    # is set again after it.
    try:
        prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:
        pass
    os.setsid()
    if m != "basic":
        _build_root(config)
    else:
        if config.get("uid") is not None:
            os.chown(config["jail_root"], config["uid"], config["uid"])
        os.chdir(config["jail_root"])
    _set_limits(limits)
    if config.get("uid") is not None:
        os.setgroups([])
        os.setresgid(config["uid"], config["uid"], config["uid"])
        os.setresuid(config["uid"], config["uid"], config["uid"])
    try:
        prctl(PR_SET_NO_NEW_PRIVS, 1)
        prctl(PR_SET_PDEATHSIG, signal.SIGKILL)   # after the uid change, which clears it
    except OSError:
        if m != "basic":
            raise
    # The request on 0, the output on 1 and 2, the result pipe on 3, nothing else.
    os.dup2(request_fd, 0)
    if config.get("result_fd") is not None:
        os.dup2(config["result_fd"], 3)
        os.closerange(4, 65536)
    else:
        os.closerange(3, 65536)
    os.execve(config["argv"][0], config["argv"], config["env"])


def _set_limits(limits):
    import resource

    mb = 1 << 20
    table = [("RLIMIT_AS", limits["memory_mb"] * mb), ("RLIMIT_CPU", int(limits["cpu_seconds"])),
             ("RLIMIT_FSIZE", limits["file_mb"] * mb), ("RLIMIT_NOFILE", limits["open_files"]),
             ("RLIMIT_CORE", 0), ("RLIMIT_NPROC", limits["processes"]), ("RLIMIT_MEMLOCK", 0),
             ("RLIMIT_MSGQUEUE", 0)]
    for name, value in table:
        which = getattr(resource, name, None)
        if which is None:
            continue
        _, hard = resource.getrlimit(which)
        if hard != resource.RLIM_INFINITY:
            value = min(value, hard)
        # soft == hard: the child cannot raise either.
        resource.setrlimit(which, (value, value))


def _locked_flags(path):
    """The mount flags of ``path`` that a bind remount must keep (the kernel locks them)."""
    f = os.statvfs(path).f_flag
    flags = 0
    for st, ms in ((os.ST_NOSUID, MS_NOSUID), (os.ST_NODEV, MS_NODEV), (os.ST_NOEXEC, MS_NOEXEC),
                   (os.ST_NOATIME, MS_NOATIME), (os.ST_NODIRATIME, MS_NODIRATIME),
                   (getattr(os, "ST_RELATIME", 4096), MS_RELATIME)):
        if f & st:
            flags |= ms
    return flags


def _bind_ro(source, target):
    if os.path.isdir(source):
        os.makedirs(target, exist_ok=True)
    else:
        os.makedirs(os.path.dirname(target), exist_ok=True)
        open(target, "a").close()
    mount(source, target, None, MS_BIND | MS_REC)
    mount(None, target, None, MS_REMOUNT | MS_BIND | MS_RDONLY | MS_NOSUID | _locked_flags(source))


def _build_root(config):
    """Make a new root of read-only binds, a private /proc and a size-capped /tmp; enter it."""
    mount(None, "/", None, MS_REC | MS_PRIVATE)
    root = config["jail_root"]
    mount("tmpfs", root, "tmpfs", MS_NOSUID | MS_NODEV, "size=4m,mode=0755")
    # /tmp first: binds of host paths that live under /tmp (a venv, say) go on top of it.
    os.makedirs(root + "/tmp", exist_ok=True)
    mount("tmpfs", root + "/tmp", "tmpfs", MS_NOSUID | MS_NODEV,
          f"size={int(config['limits']['tmp_mb'])}m,mode=1777,nr_inodes=4096")
    for path in config["ro"]:
        target = root + path
        if os.path.islink(path):
            os.makedirs(os.path.dirname(target), exist_ok=True)
            os.symlink(os.readlink(path), target)
        else:
            _bind_ro(path, target)
    for path in config["masks"]:
        if any(path == p or path.startswith(p.rstrip("/") + "/") for p in config["ro"]) and os.path.isdir(path):
            mount("tmpfs", root + path, "tmpfs", MS_NOSUID | MS_NODEV | MS_NOEXEC | MS_RDONLY,
                  "size=4k,mode=0555")
    for dev in DEVICES:
        if os.path.exists(f"/dev/{dev}"):
            os.makedirs(root + "/dev", exist_ok=True)
            open(f"{root}/dev/{dev}", "a").close()
            mount(f"/dev/{dev}", f"{root}/dev/{dev}", None, MS_BIND)
    os.makedirs(root + "/proc", exist_ok=True)
    mount("proc", root + "/proc", "proc", MS_NOSUID | MS_NODEV | MS_NOEXEC)
    if config.get("submission"):
        _bind_ro(config["submission"], root + "/submission")
    mount(None, root, None, MS_REMOUNT | MS_RDONLY | MS_NOSUID | MS_NODEV, "size=4m,mode=0755")
    os.chdir(root)
    os.chroot(".")
    os.chdir("/tmp")


def _kill_uid(uid):
    """SIGKILL every process of ``uid`` until none is left (the sandbox uid owns nothing else)."""
    import time

    if uid is None:
        return
    for _ in range(200):
        pids = processes_of(uid)
        if not pids:
            return
        for pid in pids:
            try:
                os.kill(pid, signal.SIGKILL)
            except (OSError, ProcessLookupError):
                continue
        time.sleep(0.01)


def _kill_leftovers(pid):
    """Basic mode: kill the child's session (all that can be found without namespaces)."""
    try:
        os.killpg(pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def processes_of(uid):
    """The pids of the processes of ``uid`` (for tests and the grader's last check)."""
    pids = []
    for entry in os.scandir("/proc"):
        if entry.name.isdigit():
            try:
                if entry.stat().st_uid == uid:
                    pids.append(int(entry.name))
            except OSError:
                continue
    return pids


if __name__ == "__main__":
    _launcher_main(sys.argv[1:])
