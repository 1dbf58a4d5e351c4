"""runout: run-out of rock falls and landslides with Vardoulakis' sliding-block model.

The Python API::

    import runout
    cases = runout.read_cases("cases/example2-frictional-spiral.yaml")
    results = runout.simulate(cases)          # a list in, a list out, in lockstep
    results[0].to_dict()                      # the object of `runout simulate --format json`

The names below are imported on first use, so that ``runout.physics`` stays free of the
YAML reader and the command line starts fast.
"""

import importlib

__version__ = "0.1.0"

_API = {
    "Case": "cases",
    "CaseError": "cases",
    "case_from_dict": "cases",
    "iter_cases": "cases",
    "read_cases": "cases",
    "Result": "results",
    "Sweep": "sweeps",
    "SimulationError": "api",
    "UnknownKey": "api",
    "simulate": "api",
    "simulate_iter": "api",
    "sweep_mu": "api",
    "sweep": "api",
    "alpha_beta": "empirical",
    "empirical_runout": "empirical",
    "SpiralFit": "fitting",
    "fit_spiral": "fitting",
    "Target": "backanalysis",
    "back_analyse": "backanalysis",
    "monte_carlo": "probabilistic",
}
__all__ = list(_API)


def __getattr__(name):
    if name not in _API:
        raise AttributeError(f"module 'runout' has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_API[name]}", __name__), name)


def __dir__():
    return sorted(list(globals()) + __all__)
