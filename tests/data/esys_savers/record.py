"""Re-record the ESyS-Particle 2.3.5 output of the field-saver cases (needs ESyS installed):
``python tests/data/esys_savers/record.py [case ...]``. Each case directory holds script.py
(plus any .msh it reads); this runs it under ESyS in a scratch directory and writes

  esys_files.txt.gz   every file the run wrote, sorted by name, each as a line
                      ``=== <name> <number of bytes>`` followed by its bytes (gzip, mtime 0)
  esys_stdout.txt.gz  what it printed, less the MPI banner lines and ESyS's
                      "constructing FieldMaster for field ..." lines
"""
import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).parent
NOISE = ("constructing FieldMaster", "CSubLatticeControler::initMPI()", "slave started at")


def gz(path: Path, data: bytes) -> None:
    with open(path, "wb") as fh, gzip.GzipFile(fileobj=fh, mode="wb", mtime=0, filename="") as g:
        g.write(data)


def bundle(d: Path, inputs: set) -> bytes:
    parts = []
    for f in sorted(d.iterdir()):
        if f.name in inputs or f.name in ("out.txt", "err.txt"):
            continue
        data = f.read_bytes()
        parts.append(b"=== %s %d\n" % (f.name.encode(), len(data)) + data)
    return b"".join(parts)


def record(case: str) -> None:
    src = HERE / case
    inputs = {f.name for f in src.iterdir() if f.name == "script.py" or f.suffix == ".msh"}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        for name in inputs:
            shutil.copy(src / name, d)
        with open(d / "out.txt", "w") as out:
            subprocess.run(["timeout", "300", "mpirun.openmpi", "--allow-run-as-root", "-x",
                            "PYTHONUNBUFFERED=1", "--oversubscribe", "-np", "2", "esysparticle",
                            "script.py"], cwd=d, stdout=out, stderr=subprocess.DEVNULL,
                           check=True)
        text = (d / "out.txt").read_text()
        (d / "out.txt").unlink()
        gz(src / "esys_files.txt.gz", bundle(d, inputs))
        kept = [ln for ln in text.splitlines(True) if not any(n in ln for n in NOISE)]
        gz(src / "esys_stdout.txt.gz", "".join(kept).encode())


if __name__ == "__main__":
    for c in sys.argv[1:] or sorted(p.name for p in HERE.iterdir() if (p / "script.py").exists()):
        record(c)
        print("recorded", c, file=sys.stderr)
