"""Dynamics of eq. (amplitude shear) (paper Sections 3.3, 4.2-5.4), from the computed coefficients.

coefficients (load generated/coefficients.json) -> closed_forms (thresholds, beating, whirling,
dispersion relations; mpmath with verified digits) -> states (steady amplitude equation, 4x4
stability, Goldstone mode) -> continuation (pseudo-arclength in dF/G^2, folds, branch points,
elliptical whirling) -> runs (compiled-kernel IVPs, attractor classification) -> shapes, ellipse
-> figures; ``python -m dynamics`` (cli).
"""
