"""Amplitude equation -> C -> shared library -> Python ``Kernel`` (issue 4).

* :mod:`codegen.emit`: generated/amplitude_equation.json -> generated/kernel_<scene>.c
  (right-hand side, exact Jacobian, derived linearisation and steady residual);
* ``codegen/dop853.c``: the hand-written DOP853 integrator template (batch, events, dense output);
* :mod:`codegen.build`: compile the two into generated/lib/<sha256>.so (cached by content hash);
* :mod:`codegen.kernel`: the ctypes Python API (docs/ARCHITECTURE.md, "Kernel API");
* :mod:`codegen.reference`: 30-digit Taylor-series reference trajectories (mpmath) for checking.
"""
