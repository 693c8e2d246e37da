"""Re-record the ESyS-Particle 2.3.5 output of the interaction-saver cases (needs ESyS
installed): ``python tests/data/esys_isavers/record.py case [case ...]``. Runs each case's
script.py under ESyS in a scratch directory and writes esys_files.txt.gz: every file the run
wrote, sorted by name, each as a line ``=== <name>`` followed by its text (gzip, mtime 0), the
layout tests/test_interaction_savers.py reads.
"""
import gzip
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).parent


def record(case: str) -> None:
    src = HERE / case
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        shutil.copy(src / "script.py", d)
        with open(d / "out.txt", "w") as out:
            subprocess.run(["timeout", "300", "mpirun.openmpi", "--allow-run-as-root", "-x",
                            "PYTHONUNBUFFERED=1", "--oversubscribe", "-np", "2", "esysparticle",
                            "script.py"], cwd=d, stdout=out, stderr=subprocess.STDOUT,
                           check=True)
        parts = [("=== %s\n" % f.name) + f.read_text() for f in sorted(d.iterdir())
                 if f.name not in ("script.py", "out.txt")]
        with open(src / "esys_files.txt.gz", "wb") as fh, \
                gzip.GzipFile(fileobj=fh, mode="wb", mtime=0, filename="") as g:
            g.write("".join(parts).encode())


if __name__ == "__main__":
    for c in sys.argv[1:]:
        record(c)
        print("recorded", c, file=sys.stderr)
