"""``python -m dynamics``: see :mod:`dynamics.cli`."""
import os
import sys

# One BLAS thread: the matrices here are 4x4 (a threaded BLAS only adds contention), and the
# forced states' Newton iterations, hence the figures' bytes, then do not depend on how many
# threads a machine offers.  Set before numpy is first imported; the user's value wins.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

try:
    from .cli import main
except KeyboardInterrupt:           # Ctrl-C while the modules load: the same one line as later
    print("dynamics: interrupted; nothing written", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
