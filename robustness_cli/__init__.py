"""robustness_cli: a quantitative test for the robustness of graspless manipulation.

Implements Maeda and Arai's measure: virtual-sliding patterns (eq. 28), LP (34) per pattern and
disturbance direction, and min over directions of max over patterns (eq. 33).

    from robustness_cli import load_scenario, evaluate
    result = evaluate(load_scenario("scenarios/paper/push-two-fingers.yaml"))
    result.robustness   # 0.882
"""

from .api import certify_minimum, evaluate, load_scenario, scenario_from_dict
from .design import Optimum, optimize
from .errors import InputError, OutputError
from .lp import SolverError
from .measure import Result
from .minimum.certify import Certified
from .scenario import Scenario, with_overrides

__version__ = "0.1.0"

__all__ = ["evaluate", "certify_minimum", "optimize", "load_scenario", "scenario_from_dict", "with_overrides",
           "Result", "Scenario", "Certified", "Optimum", "InputError", "OutputError", "SolverError", "__version__"]
