"""Dynamics of eq. (amplitude shear) (paper Sections 3.3, 4.2-5.4), from the computed coefficients.

coefficients (load generated/coefficients.json, or a drag law's set; what their digits rest on)
-> closed_forms (thresholds, beating, whirling, dispersion relations; mpmath with verified
digits) -> equations (steady amplitude equation, 4x4 linearisation, Newton, stability, Goldstone
mode) -> continuation (pseudo-arclength in dF/G^2, folds, branch points, elliptical whirling)
-> states (every quasi-steady state at (dF, G), its digits) -> runs (compiled-kernel IVPs; the
verdict from the refined, stable end state) -> shapes, ellipse -> figures; ``python -m dynamics``
(cli).
"""
