#!/usr/bin/env python3
"""Coverage-guided fuzzing of the command's file checks (`precheck.check_input`, issue 19)
with atheris (libFuzzer for Python; not a Debian package: `pip install --target DIR atheris`
and PYTHONPATH=DIR). Optional and not run by CI; tests/faults/test_precheck_fuzz.py is the
seeded random test that CI runs.

Each input is one byte choosing a small text file of a copy of the shared AMReX, Enzo or
Chombo (.vthb) data set, then the file's new contents; the seed corpus is the files as they
are, so libFuzzer mutates real headers. The check must accept the copy or raise its one
InputError: any other exception is a crash, and so is a hang past -timeout.

    PYTHONPATH=DIR /usr/bin/python3 tests/faults/fuzz_precheck_atheris.py \\
        -max_total_time=600 -timeout=10 -rss_limit_mb=2048 CORPUS_DIR
"""

import os
import shutil
import sys
import tempfile

import atheris

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "vtk-plugin", "Python"))
with atheris.instrument_imports():
    import precheck  # noqa: E402

DATA_DIR = os.environ.get(
    "SAMRVIS_DATA_DIR", os.path.join(HERE, "..", "..", "..", "shared", "data"))
DATASETS = [
    ("amrex_advection_amrcore_3d/plt00000", "plt00000"),
    ("enzo_moving7/DD0010", "DD0010/moving7_0010.hierarchy"),
    ("chombo3d", "chombo3d/chombo3d_v1.1.vthb"),
]
MAX_FILE = 16_000

ROOT = tempfile.mkdtemp(prefix="samrvis-precheck-fuzz-")
TARGETS = []  # (entry path, file path, original bytes)
for rel, entry in DATASETS:
    src = os.path.join(DATA_DIR, rel)
    if not os.path.isdir(src):
        continue
    dst = os.path.join(ROOT, os.path.basename(rel))
    shutil.copytree(src, dst)
    for folder, _dirs, files in sorted(os.walk(dst)):
        for f in sorted(files):
            p = os.path.join(folder, f)
            if os.path.getsize(p) <= MAX_FILE:
                with open(p, "rb") as fh:
                    data = fh.read()
                if b"\0" not in data[:512]:
                    TARGETS.append((os.path.join(ROOT, entry), p, data))
assert TARGETS, f"no data sets under {DATA_DIR}"


def one_input(data):
    if not data:
        return
    entry, path, original = TARGETS[data[0] % len(TARGETS)]
    with open(path, "wb") as fh:
        fh.write(data[1:])
    try:
        precheck.check_input(entry)
    except precheck.InputError as e:
        assert str(e), "an InputError without a message"
    finally:
        with open(path, "wb") as fh:
            fh.write(original)


def main():
    corpus = [a for a in sys.argv[1:] if not a.startswith("-")]
    for d in corpus[:1]:
        os.makedirs(d, exist_ok=True)
        if not os.listdir(d):
            for i, (_entry, _path, original) in enumerate(TARGETS):
                with open(os.path.join(d, f"seed-{i}"), "wb") as fh:
                    fh.write(bytes([i]) + original)
    try:
        atheris.Setup(sys.argv + [f"-max_len={MAX_FILE + 1}"], one_input)
        atheris.Fuzz()
    finally:
        shutil.rmtree(ROOT, ignore_errors=True)


if __name__ == "__main__":
    main()
