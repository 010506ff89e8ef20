"""The README's interface table is the one generated from the declarations."""
from pathlib import Path

from tirefriction.interface import interface_table_markdown


def test_readme_interface_table_is_current():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert interface_table_markdown() in readme
