"""How the `samrvis` command runs a command so that no Python traceback, crash or Ctrl-C
mess reaches the user.

run() executes the command in a forked child process while the parent only waits:

- Ctrl-C (SIGINT) or SIGTERM: the parent kills the child at once, removes the output files
  the command created or changed, and exits 130 (143 for SIGTERM) within a fraction of a
  second, however long the C++ call the child is in.
- A child killed by a signal (a VTK reader's SIGSEGV or abort on a file the pre-checks let
  through) becomes one line naming the file being read, and exit 2; elsewhere exit 70.
- A read that runs longer than $SAMRVIS_READ_TIMEOUT seconds (default 1800; 0: no limit)
  is stopped (a reader looping on a corrupted file).
- In the child (and without supervision), any exception the command does not turn into its
  own error is one line, exit 1; KeyboardInterrupt is exit 130 with the outputs removed.

The child tells the parent what it is doing through a pipe: phase("read", path). For the
fault suite, SAMRVIS_TEST_CRASH=read / SAMRVIS_TEST_HANG=read make the child crash or hang
when it enters that phase.
"""

import contextlib
import os
import select
import signal
import sys
import time

_PHASE_FD = None  # the child's end of the phase pipe


def _say(message, fresh_line=False):
    """One line of the command's own on stderr; `fresh_line` starts it on a new line, for when
    the child was killed or crashed in the middle of a line of its own (a library's
    diagnostics, the progress bar)."""
    try:
        sys.stderr.write(("\n" if fresh_line else "") + f"samrvis: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):
        pass


@contextlib.contextmanager
def phase(what, path=""):
    """Marks a phase of the command (e.g. ("read", path)) for the supervising parent."""
    _tell(f"{what}\t{path}")
    # Fault injection for the fault suite (tests/faults): a crash or a hang in this phase.
    if os.environ.get("SAMRVIS_TEST_CRASH") == what:
        os.kill(os.getpid(), signal.SIGSEGV)
    if os.environ.get("SAMRVIS_TEST_HANG") == what:
        while True:
            time.sleep(1)
    try:
        yield
    finally:
        _tell("run\t")


def _tell(line):
    if _PHASE_FD is not None:
        try:
            os.write(_PHASE_FD, (line.replace("\n", " ") + "\n").encode("utf-8", "replace"))
        except OSError:
            pass


def _snapshot(paths):
    shot = {}
    for p in paths:
        try:
            st = os.stat(p)
            shot[p] = (st.st_ino, st.st_mtime_ns, st.st_size)
        except OSError:
            shot[p] = None
    return shot


def _remove_changed(shot):
    """Removes the files of `shot` that were created or changed since it was taken."""
    for p, before in shot.items():
        try:
            st = os.stat(p)
        except OSError:
            continue
        if not os.path.isfile(p):
            continue
        if before is None or before != (st.st_ino, st.st_mtime_ns, st.st_size):
            try:
                os.remove(p)
            except OSError:
                pass


def protected(fn, outputs=()):
    """fn() with every exception turned into one line and an exit status."""
    shot = _snapshot(outputs)
    try:
        return fn()
    except KeyboardInterrupt:
        _remove_changed(shot)
        _say("interrupted")
        return 130
    except MemoryError:
        _remove_changed(shot)
        _say("error: out of memory")
        return 1
    except RecursionError:
        _remove_changed(shot)
        _say("error: internal error (recursion too deep)")
        return 1
    except Exception as e:  # noqa: BLE001  (the promise: no traceback reaches the user)
        _remove_changed(shot)
        _say(f"error: internal error: {type(e).__name__}: {e}".splitlines()[0])
        return 1


def _signal_name(sig):
    try:
        return signal.Signals(sig).name
    except ValueError:
        return f"signal {sig}"


def _die_with_parent():
    """Asks Linux to kill this (child) process when its parent dies (best effort)."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except Exception:  # noqa: BLE001
        pass


class _Stop(Exception):
    def __init__(self, code, message):
        self.code = code
        self.message = message


def run(fn, outputs=(), supervise=True):
    """Runs fn() (returning an exit status) under supervision, as described above."""
    outputs = [p for p in outputs if p]
    if not supervise or not hasattr(os, "fork"):
        return protected(fn, outputs)
    shot = _snapshot(outputs)
    sys.stdout.flush()
    sys.stderr.flush()
    r, w = os.pipe()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: does the work
        global _PHASE_FD
        os.close(r)
        _PHASE_FD = w
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent decides
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        _die_with_parent()
        if os.getppid() != parent:  # the parent died (Ctrl-C) before the line above took effect
            os._exit(130)
        code = 1
        try:
            code = protected(fn, outputs)
        finally:
            try:
                sys.stdout.flush()
                sys.stderr.flush()
            except (OSError, ValueError):
                pass
            os._exit(code if isinstance(code, int) else 1)
    os.close(w)
    return _wait(pid, r, shot)


def _wait(pid, r, shot):
    def on_term(_sig, _frame):
        raise _Stop(143, "terminated")

    def on_int(_sig, _frame):
        raise _Stop(130, "interrupted")

    if signal.getsignal(signal.SIGINT) is not signal.SIG_IGN:
        signal.signal(signal.SIGINT, on_int)
    signal.signal(signal.SIGTERM, on_term)
    try:
        limit = float(os.environ.get("SAMRVIS_READ_TIMEOUT", "1800") or 0)
    except ValueError:
        limit = 1800.0
    current = ("run", "")
    since = time.monotonic()
    buf = b""
    status = None
    try:
        while status is None:
            ready, _, _ = select.select([r], [], [], 0.2)
            if ready:
                chunk = os.read(r, 65536)
                buf += chunk
                *lines, buf = buf.split(b"\n")
                for line in lines:
                    what, _, path = line.decode("utf-8", "replace").partition("\t")
                    current = (what, path)
                    since = time.monotonic()
                if not chunk:  # the child closed its end: it is exiting
                    _, status = os.waitpid(pid, 0)
                    break
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                status = st
                break
            if current[0] == "read" and limit > 0 and time.monotonic() - since > limit:
                raise _Stop(2, f"error: {current[1]}: the reader did not finish within {limit:g} s "
                               "(a corrupted file? raise SAMRVIS_READ_TIMEOUT to wait longer)")
    except (_Stop, KeyboardInterrupt) as e:
        code, message = (e.code, e.message) if isinstance(e, _Stop) else (130, "interrupted")
        _kill(pid)
        _remove_changed(shot)
        _say(message, fresh_line=True)
        return code
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        os.close(r)
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        _remove_changed(shot)
        what, path = current
        if what == "read":
            _say(f"error: {path}: VTK's reader crashed on it ({_signal_name(sig)}): the file is "
                 "corrupted or of a form the reader cannot read", fresh_line=True)
            return 2
        _say(f"error: the command crashed ({_signal_name(sig)})" + (f" while {what} {path}" if what != "run" else ""),
             fresh_line=True)
        return 70
    return os.WEXITSTATUS(status)


def _kill(pid):
    try:
        os.kill(pid, signal.SIGKILL)
    except OSError:
        pass
    while True:
        try:
            os.waitpid(pid, 0)
            return
        except ChildProcessError:
            return
        except InterruptedError:
            continue
        except KeyboardInterrupt:
            continue
