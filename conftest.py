import os

# The suite's linear algebra is on small matrices (collocation of a few hundred unknowns), where a
# multi-threaded BLAS only adds contention: on the 2-core machine, with another process busy, it
# made the full-model tests 8x slower.  One BLAS thread for the tests and every subprocess they
# start (set before numpy is first imported; a value the user set wins).
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

# Keep pytest's doctest collection to the library modules: command-line entry points and the
# benchmark scripts run work when imported, so they are not collected.
collect_ignore_glob = ["*/__main__.py", "bench/*", ".venv/*", "build/*", "figures/*", "generated/*"]
