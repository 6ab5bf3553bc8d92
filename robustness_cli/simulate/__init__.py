"""``robustness simulate``: the measure's predictions replayed in MuJoCo (the extra ``sim``).

``simulate(scenario, ...)`` builds a MuJoCo model of the scenario's geometry (model.py), finds the
onset of motion along each disturbance direction asked about (trial.py, onset.py) and returns a
Report (report.py); present.py writes it as text and JSON. MuJoCo is imported only when a model
is built.
"""

from .constants import DEFAULT_CONTACT, DEFAULT_PROTOCOL, ContactSettings, Protocol
from .present import summary, to_json
from .report import FORMAT, Report, simulate

__all__ = ["simulate", "Report", "summary", "to_json", "ContactSettings", "Protocol", "DEFAULT_CONTACT",
           "DEFAULT_PROTOCOL", "FORMAT"]
