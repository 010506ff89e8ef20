"""The README's interface and model-structure tables are the ones generated from the declarations."""
from pathlib import Path

from tirefriction.fmi.interface import ABS, BRAKE_TORQUE, MAGIC_FORMULA, ONE_WHEEL, VEHICLE, WHEEL
from tirefriction.fmi.tables import (corner_table_markdown, initial_dependencies_markdown, interface_table_markdown)


def test_readme_interface_tables_are_current():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert interface_table_markdown() in readme
    assert interface_table_markdown((ONE_WHEEL, BRAKE_TORQUE)) in readme
    assert interface_table_markdown((MAGIC_FORMULA,)) in readme
    assert interface_table_markdown((VEHICLE, WHEEL, ABS)) in readme
    assert corner_table_markdown() in readme
    assert initial_dependencies_markdown() in readme
