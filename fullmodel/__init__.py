"""Full-model validation stage: the problem of Section 2 solved numerically, without any expansion.

Shares no code with the pipeline (derivation, numerics, codegen, dynamics).  Modules:

* ``collocation``  Chebyshev nodes, differentiation and quadrature on s in [0, 1];
* ``model``        the collocated DAE R(u, u_t; force, G, c) = 0 and its exact Jacobians (public API);
* ``series``       exact Taylor coefficients of polynomial maps (discrete Cauchy integral);
* ``steady``       steady sheared states (Newton, continuation in G) and their G-series;
* ``stability``    the pencil J + lambda B, eigenvalues per symmetry block, d lambda/dF, xi, (Fc, omega);
* ``normalform``   alpha, beta by a Poincare-Lindstedt expansion of the discretised DAE;
* ``whirling``     exact circular whirling (rotating-frame steady state): an independent check of beta;
* ``coefficients`` all coefficients with error estimates;  ``thresholds`` exact Hopf curves;
* ``timestep``, ``compiled`` Radau IIA (numpy reference, and the compiled residual and solves);
  ``runs``, ``readout``, ``report``, ``sweep``, ``validity``: runs in time, sweeps, the map;
* ``orbits``       periodic orbits by Newton on a Fourier collocation in time, Floquet (Hill);
* ``periodic``     the paper's periodic states by kind, seeds, continuation to G, error ladder;
* ``branches``     pseudo-arclength branches in G with stability and special points;
* ``figures``, ``cli``, ``commands``, ``cli_time``, ``cli_orbit``: figures and the command line
  (``python -m fullmodel``).
"""
