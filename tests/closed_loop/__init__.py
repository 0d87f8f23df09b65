"""Closed-loop CE150 + FISC helpers of the cross-tool tests and the benchmark.

- :mod:`closed_loop.numpy_reference`: an independent NumPy/Python implementation of the design
  note's whole scheme (plant, identifier, FISC, co-simulation order, scenarios, presets).
- :mod:`closed_loop.pid_reference`: the same for the paper's comparison controller, the
  decentralized Ziegler-Nichols PID (its tuning computed again, by another method), on the
  reference's plant.
- :mod:`closed_loop.fmpy_master`: a co-simulation master over our two FMUs written with FMPy's
  ``FMU2Slave`` API (Gauss-Seidel as in docs/model.md section 6, and ecos's Jacobi exchange).
- :mod:`closed_loop.ecos_master`: the same loop in ecos (``ecospy``), from its Python API or
  from our ``systems/ce150-fisc.ssd`` packed as an ``.ssp``.
- :mod:`closed_loop.runs`: cached runs shared by the test modules, the orchestrator's command
  line and its result CSV.
"""
