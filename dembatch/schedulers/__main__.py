"""``python -m dembatch.schedulers fake run|show --root R``: drive the fake scheduler's queue
(the one scheduler that is run on demand rather than by a batch system or at once)."""
import sys

from dembatch.schedulers import fake

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] != "fake":
        sys.exit("usage: python -m dembatch.schedulers fake {run,show} [--root ROOT] "
                 "[--max-tasks N]")
    sys.exit(fake.main(sys.argv[2:]))
