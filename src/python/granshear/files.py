"""Whole-file writes and the small statistics every script shares.

atomic_write puts a file in place whole or not at all (a temporary in the same directory,
fsynced, renamed over the target), so a reader never sees half a table and an interrupted
script leaves the previous file. mean_se is the one mean-and-error of independent values.
"""

import hashlib
import json
import math
import os
import tempfile


def _umask():
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def atomic_write(path, data):
    """Writes `data` (str or bytes) to `path` whole: a temporary beside it, fsynced, renamed; the
    file's mode as a plain open() would give it (0666 less the umask). On any error the temporary
    is removed and the previous file, if any, is left as it was."""
    data = data.encode() if isinstance(data, str) else data
    directory = os.path.dirname(path) or "."
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{os.path.basename(path)}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def atomic_write_json(path, obj, indent=1):
    """`obj` as JSON (a trailing newline) written with atomic_write."""
    atomic_write(path, json.dumps(obj, indent=indent) + "\n")


def sha256_file(path):
    """The SHA-256 of a file's bytes, in hex, read in 1 MiB pieces."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def mean_se(values):
    """(mean, standard error of the mean) of independent values.

    No values give (None, None): a mean of no samples is absent, never 0. One value gives
    (value, None): its error cannot be stated. A non-finite value is refused (ValueError), since
    it would make both numbers meaningless without saying so."""
    v = [float(x) for x in values]
    bad = [x for x in v if not math.isfinite(x)]
    if bad:
        raise ValueError(f"mean_se: {bad[0]!r} is not a finite number")
    if not v:
        return None, None
    m = math.fsum(v) / len(v)
    if len(v) == 1:
        return m, None
    return m, math.sqrt(math.fsum((x - m) ** 2 for x in v) / (len(v) - 1) / len(v))
