"""foldpath.robotics: the thesis's robot scenarios on the shared core (never imports protein).

- ``independent``: spherical robots in a spherical workspace, each on its own APF (Ch. 2);
- ``chain``: order-constrained robot chains with partial information (Ch. 3).
"""

from .chain import ChainExperimentSpec
from .independent import ExperimentSpec, make_scenarios, nrc, nrl, run_experiment, run_one, tightness
from .results import ExperimentResult, chain_experiment, experiment, read_experiment

__all__ = ["ExperimentSpec", "ChainExperimentSpec", "make_scenarios", "nrc", "nrl",
           "run_experiment", "run_one", "tightness", "experiment", "chain_experiment",
           "read_experiment", "ExperimentResult"]
