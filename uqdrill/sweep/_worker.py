"""A sweep worker process: ``python -m uqdrill.sweep._worker TASK_FD RESULT_FD PARENT_PID``.

Started by `uqdrill.sweep._executors.ProcessPool` as a fresh interpreter, so it never imports the
caller's script (no ``if __name__ == "__main__"`` guard is needed). It receives the parent's
``sys.path``, then runs ``fn(*args)`` for each task it is sent and sends the result back, over
two pipes. It exits when its parent dies, however the parent dies: the task pipe reaches end of
file, and on Linux the kernel sends SIGKILL (``PR_SET_PDEATHSIG``); elsewhere a thread polls the
parent's pid.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
import traceback
from multiprocessing.connection import Connection


def watch_parent(parent: int) -> None:
    """Exit this process when ``parent`` is no longer its parent."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            pr_set_pdeathsig = 1
            libc.prctl(pr_set_pdeathsig, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - unusual libc
            pass
    if os.getppid() != parent:  # the parent died before the watch was set
        os._exit(1)

    def poll() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=poll, name="uqdrill-parent-watch", daemon=True).start()


def main(argv: list[str]) -> None:
    task_fd, result_fd, parent = int(argv[0]), int(argv[1]), int(argv[2])
    watch_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    tasks, results = Connection(task_fd, writable=False), Connection(result_fd, readable=False)
    try:
        sys.path[:] = tasks.recv()
    except EOFError:
        return
    results.send(("ready", os.getpid()))
    while True:
        try:
            message = tasks.recv()
        except EOFError:
            return  # the parent is gone or closed the pool
        except Exception as exc:  # the task cannot be unpickled here
            results.send(("load-error", f"{type(exc).__name__}: {exc}"))
            continue
        if message is None:
            return
        fn, args = message
        try:
            results.send(("ok", fn(*args)))
        except Exception as exc:
            results.send(("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"))


if __name__ == "__main__":
    main(sys.argv[1:])
