"""A throwaway PostgreSQL cluster for tests: initdb in a temporary folder, a server on a free
loopback port (its unix socket in that folder too), one database; stopped and removed after.

PostgreSQL refuses to run as root, so as root the cluster belongs to ``nobody`` and its
commands run through ``runuser``. The server binaries come from ``PATH`` or Debian's
``/usr/lib/postgresql/<version>/bin`` (``.ci/run`` installs Debian's ``postgresql`` where
they are missing).
"""

from __future__ import annotations

import contextlib
import glob
import os
import pathlib
import pwd
import shutil
import socket
import subprocess
import tempfile
from collections.abc import Iterator

__all__ = ["bin_dir", "cluster"]

USER = "nobody"  # the cluster's owner when the tests run as root


def bin_dir() -> pathlib.Path | None:
    """Folder of ``initdb``, ``pg_ctl`` and ``createdb``, or None if PostgreSQL is missing."""
    found = shutil.which("initdb")
    if found:
        return pathlib.Path(found).resolve().parent
    versions = sorted(glob.glob("/usr/lib/postgresql/*/bin/initdb"), key=_version)
    return pathlib.Path(versions[-1]).parent if versions else None


def _version(path: str) -> tuple[int, ...]:
    return tuple(int(p) for p in pathlib.Path(path).parts[-3].split(".") if p.isdigit())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _run(cmd: list[str], as_owner: bool) -> None:
    if as_owner and os.geteuid() == 0:
        cmd = ["runuser", "-u", USER, "--", *cmd]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {res.stdout[-1000:]}{res.stderr[-2000:]}")


@contextlib.contextmanager
def cluster(database: str = "sweep") -> Iterator[str]:
    """Run a cluster for the duration of the ``with`` block; yields its database URL."""
    bins = bin_dir()
    if bins is None:
        raise FileNotFoundError("PostgreSQL's initdb is not installed")
    root = pathlib.Path(tempfile.mkdtemp(prefix="sweep-pg-"))
    if os.geteuid() == 0:
        os.chown(root, pwd.getpwnam(USER).pw_uid, -1)
    data, log, port = root / "data", root / "server.log", _free_port()
    started = False
    try:
        _run([str(bins / "initdb"), "-D", str(data), "-U", "postgres", "--auth=trust",
              "-E", "UTF8", "--no-sync"], as_owner=True)  # fmt: skip
        options = f"-p {port} -k {root} -c listen_addresses=127.0.0.1 -c fsync=off"
        _run([str(bins / "pg_ctl"), "-D", str(data), "-l", str(log), "-w", "-t", "60",
              "-o", options, "start"], as_owner=True)  # fmt: skip
        started = True
        _run([str(bins / "createdb"), "-h", "127.0.0.1", "-p", str(port), "-U", "postgres",
              database], as_owner=False)  # fmt: skip
        yield f"postgresql://postgres@127.0.0.1:{port}/{database}"
    finally:
        if started:
            _run([str(bins / "pg_ctl"), "-D", str(data), "-m", "fast", "-w", "stop"],
                 as_owner=True)  # fmt: skip
        shutil.rmtree(root, ignore_errors=True)
