"""State-feedback synthesis on matrices only (no robot).

Modules: ``plant`` (GeneralisedPlant, paper_plant), ``sysnorm`` (H2, H-infinity, anisotropic
norms), ``statefbk`` (H2 / H-infinity / anisotropic designs, cvxpy + Clarabel), ``sweep``
(gamma(a)), ``shaping`` (disturbances of prescribed mean anisotropy, worst cases),
``sampling`` (simulation, seeded stationary samples), ``anisotropy_estimate`` (mean anisotropy
of a sampled sequence), ``attenuation`` (power gains of the designs' closed loops).
Nothing is imported here, so ``synthesis.sysnorm`` does not pull in cvxpy.
"""
