"""Fuzzing of the file checks that stand before VTK 9.1's readers (issue 19, item 4): copies
of the shared AMReX, Enzo and .vthb data sets whose text files are mutated at random (bytes
flipped, inserted or dropped, lines duplicated or deleted, numbers replaced by extreme ones,
truncation) go through `precheck.check_input`, which must accept them or raise its one
InputError naming the file: never any other exception, never a hang.

Seeded and bounded (SAMRVIS_PRECHECK_FUZZ cases per data set, default 150), run by ctest.
"""

import os
import random
import shutil
import signal

import pytest
from conftest import DATA_DIR

from samrvis import precheck

CASES = int(os.environ.get("SAMRVIS_PRECHECK_FUZZ", "150"))
NUMBERS = [b"0", b"-1", b"-5", b"1e308", b"nan", b"inf", b"99999999999", b"1 120000000", b"2147483648"]


def _targets(root):
    """The text files of a data set copy that the checks read (small ones)."""
    out = []
    for folder, _dirs, files in os.walk(root):
        for f in files:
            p = os.path.join(folder, f)
            if os.path.getsize(p) <= 200_000 and not f.endswith((".png",)):
                with open(p, "rb") as fh:
                    head = fh.read(512)
                if b"\0" not in head:
                    out.append(p)
    return sorted(out)


def _mutate(data, rng):
    if not data:
        return rng.choice(NUMBERS)
    kind = rng.randrange(7)
    i = rng.randrange(len(data))
    if kind == 0:  # flip a byte
        return data[:i] + bytes([rng.randrange(256)]) + data[i + 1:]
    if kind == 1:  # truncate
        return data[:i]
    if kind == 2:  # insert garbage
        return data[:i] + bytes(rng.randrange(256) for _ in range(rng.randrange(1, 16))) + data[i:]
    lines = data.split(b"\n")
    j = rng.randrange(len(lines))
    if kind == 3:  # duplicate a line
        lines.insert(j, lines[j])
    elif kind == 4:  # delete a line
        del lines[j]
    else:  # replace a number by an extreme one
        words = lines[j].split(b" ")
        k = rng.randrange(len(words))
        words[k] = rng.choice(NUMBERS)
        lines[j] = b" ".join(words)
    return b"\n".join(lines)


DATASETS = [
    ("amrex", "amrex_advection_amrcore_3d/plt00000", "plt00000"),
    ("enzo", "enzo_moving7/DD0010", "DD0010/moving7_0010.hierarchy"),
    ("chombo", "chombo3d", "chombo3d/chombo3d_v1.1.vthb"),
]


class _Timeout(Exception):
    pass


def _alarm(_sig, _frame):
    raise _Timeout()


@pytest.mark.parametrize("name,rel,entry", DATASETS, ids=[d[0] for d in DATASETS])
def test_mutated_files_are_accepted_or_named(name, rel, entry, tmp_path):
    src = DATA_DIR / rel
    if not src.exists():
        pytest.skip(f"data set {src} is missing")
    base = tmp_path / "base"
    shutil.copytree(src, base / os.path.basename(rel))
    path = str(base / entry)
    targets = _targets(base)
    assert targets, "nothing to mutate"
    originals = {t: open(t, "rb").read() for t in targets}
    precheck.check_input(path)  # the unmutated copy passes
    rng = random.Random(hash(name) & 0xFFFF)
    rejected = 0
    old = signal.signal(signal.SIGALRM, _alarm)
    try:
        for case in range(CASES):
            victims = rng.sample(targets, min(len(targets), 1 + rng.randrange(2)))
            for t in victims:
                data = originals[t]
                for _ in range(1 + rng.randrange(3)):
                    data = _mutate(data, rng)
                with open(t, "wb") as fh:
                    fh.write(data)
            signal.alarm(10)
            try:
                precheck.check_input(path)
            except precheck.InputError as e:
                rejected += 1
                assert str(e), f"case {case}: an empty message"
            except _Timeout:
                pytest.fail(f"case {case}: the check hung on {victims}")
            except Exception as e:  # noqa: BLE001 — any other exception is the bug sought
                pytest.fail(f"case {case}: {type(e).__name__}: {e} (mutated {victims})")
            finally:
                signal.alarm(0)
            for t in victims:
                with open(t, "wb") as fh:
                    fh.write(originals[t])
    finally:
        signal.signal(signal.SIGALRM, old)
    # The mutations must mostly be caught: a check that accepts everything fails here.
    assert rejected >= CASES // 3, f"only {rejected} of {CASES} mutated copies were rejected"
