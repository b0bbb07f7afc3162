"""Design studies on the batch engine: tolerance analysis, sensitivities
and multi-objective optimisation, each a few to 10⁶ designs through
:func:`islider_rs.simulate_batch` in chunks (the sweeps' path: sized by
work, interruptible, a progress bar, an optional resumable Zarr store).

    sampling.py     tolerance draws (numpy Generator, scipy.stats.qmc Sobol)
                    and space-filling samples of a box of bounds
    spec.py         a study's spec (compared when its store resumes) and attributes
    batch.py        a flat list of designs through the sweeps' chunked path,
                    optionally into a store (the flat layout of islider_rs.store)
    results.py      the result types
    tolerance.py    tolerance(): spread, yield, failures, variance shares
    sensitivity.py  sensitivity(): central differences at two steps
    pareto.py       the non-dominated set, its normalisation, the scalarisations
    problem.py      objectives, constraints, motor limits: each design's verdict
    refine.py       SLSQP and differential evolution on the batch engine
    optimize.py     optimize(): sample, front, choice, refinement
    motors.py       one motor of a catalogue: its columns, its drive and limits
    catalogue_rows.py  one catalogue row read: cells with units, the core's rules
    catalogue.py    MotorCatalogue: the motors, from CSV, TOML or dicts
    motor_runs.py   a selection's candidates through the batch engine (and store)
    motor_table.py  a selection's table: verdicts, utilisations, figures; ranking
    motor_select.py select_motor(): every motor x gear ratio checked and ranked

Their TOML front end (``islider tolerance|sensitivity|optimize|select-motor``, which
also draws the charts) is in the command line's layer:
:mod:`islider_rs.cli.study_config`. No physics here: every number comes
from the Rust core, every rule a design breaks is the core's status code.
"""

from .catalogue import MotorCatalogue
from .motor_select import MotorSelection, select_motor
from .motors import CatalogueError, Motor
from .optimize import optimize
from .results import OptimizeResult, SensitivityResult, ToleranceResult
from .sensitivity import sensitivity
from .tolerance import tolerance

__all__ = [
    "CatalogueError",
    "Motor",
    "MotorCatalogue",
    "MotorSelection",
    "OptimizeResult",
    "SensitivityResult",
    "ToleranceResult",
    "optimize",
    "select_motor",
    "sensitivity",
    "tolerance",
]
