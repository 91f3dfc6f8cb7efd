"""Writer subprocess for the live-read, kill and disk-full tests.

usage: python _io_writer_proc.py PATH N_SNAPSHOTS PAUSE_S [FSIZE_LIMIT_BYTES] [BASE]
Prints "ready" once the file exists and "snap K" after snapshot K is committed. With
IO_TEST_EXIT_AT="K:N" in the environment the process ends at once (os._exit, as a kill would
leave the file) after the N-th ``flush()`` of snapshot K's commit.
"""

import os
import resource
import signal
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
from _io_synthetic import make_fields, n_particles, series_row  # noqa: E402

from solver.io import RunWriter, SnapshotWriteError  # noqa: E402

path, n_snap, pause = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
limit = int(sys.argv[4]) if len(sys.argv) > 4 else 0
base = int(sys.argv[5]) if len(sys.argv) > 5 else 500
if limit:
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails with EFBIG
    resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
w = RunWriter(path, overwrite=True, series_flush_s=0.05)
w.write_metadata({"case": "synthetic", "n_snapshots": n_snap}, {"al": {"density": 2700.0}})
print("ready", flush=True)
exit_at = tuple(map(int, os.environ.get("IO_TEST_EXIT_AT", "-1:0").split(":")))


def exit_after_flush(n):
    flush, count = w._file.flush, [0]

    def counted():
        flush()
        count[0] += 1
        if count[0] == n:
            os._exit(9)

    w._file.flush = counted


try:
    for k in range(n_snap):
        for s in range(10 * k, 10 * k + 10):
            w.append_series(series_row(s))
        if k == exit_at[0]:
            exit_after_flush(exit_at[1])
        w.write_snapshot(1e-7 * k, 10 * k + 9, make_fields(n_particles(k, base), k))
        print(f"snap {k}", flush=True)
        time.sleep(pause)
except SnapshotWriteError as exc:
    print(f"error {exc}", flush=True)
    w.finish(status="failed", error=str(exc))
    sys.exit(3)
w.finish({"v_r": 600.0})
print("done", flush=True)
