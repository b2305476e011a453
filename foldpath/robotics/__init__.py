"""foldpath.robotics: the thesis's robot scenarios on the shared core (never imports protein).

- ``independent``: spherical robots in a spherical workspace, each on its own APF (Ch. 2);
- ``chain``: order-constrained robot chains with partial information (Ch. 3).
"""

from .independent import ExperimentSpec, make_scenarios, nrc, nrl, run_experiment, run_one, tightness

__all__ = ["ExperimentSpec", "make_scenarios", "nrc", "nrl", "run_experiment", "run_one", "tightness"]
