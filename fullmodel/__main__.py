"""``python -m fullmodel``: see :mod:`fullmodel.cli`."""
import os
import sys

# The matrices here are small (a few hundred rows): multithreaded BLAS only adds contention.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .cli import main  # noqa: E402

sys.exit(main())
