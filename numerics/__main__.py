"""``python -m numerics {coefficients,drag-table}`` (see numerics/cli.py)."""
import os
import sys

# The threshold's double-precision starting scan solves many small (64x64) eigenproblems; a
# multi-threaded BLAS only adds contention there (measured 0.9-2.6 s vs 0.25-0.4 s single-threaded
# on the 2-core machine under load).  Set before numpy is first imported; the user's value wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

try:       # the import too: Ctrl-C while modules load is still one line
    from .cli import main
    sys.exit(main())
except KeyboardInterrupt:
    sys.stderr.write("interrupted; nothing written\n")
    sys.exit(130)
