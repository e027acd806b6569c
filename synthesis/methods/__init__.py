"""One module per synthesis method, registered in :mod:`synthesis.registry`.

Each module states its convex problem on the scaled regulation plant (ERRATA 7) and how its
optimum is verified; :func:`synthesis.statefbk.design` does the rest (scaling, solving,
mapping the gain back, the independent check). A method module defines:

- ``NORM``: the closed-loop norm (a key of ``SynthesisResult.norms``) that gamma must equal;
- ``TOLERANCE``: the relative agreement required between the two;
- ``parameters(n, mu, mw, mz) -> dict[str, cvxpy.Parameter]``: parameters beyond the plant's
  ``A, B, Bw, Cz, Dz`` (created before the decision variables);
- ``problem(d, Pi, Lam) -> (constraints, gamma2)``: the constraints in the parameters ``d``,
  Pi and Lambda = K Pi, and the objective gamma^2 to minimise;
- ``values(scaled, a, m_w) -> dict``: the values of its own parameters for one design.
"""
