"""Scenario files: the schema, loading with clear errors, atomic saving."""

from .errors import ScenarioError as ScenarioError
from .io import LoadedScenario as LoadedScenario
from .io import load_scenario as load_scenario
from .io import parse_scenario_text as parse_scenario_text
from .io import save_scenario as save_scenario
from .io import scenario_to_json as scenario_to_json
from .schema import SCHEMA_ID as SCHEMA_ID
from .schema import Scenario as Scenario

__all__ = [
    "SCHEMA_ID",
    "LoadedScenario",
    "Scenario",
    "ScenarioError",
    "load_scenario",
    "parse_scenario_text",
    "save_scenario",
    "scenario_to_json",
]
