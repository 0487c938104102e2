"""The README's parameter tables are generated from the dataclasses and must be current."""
from __future__ import annotations

from pathlib import Path

from ssm_bringup import docgen

README = Path(__file__).resolve().parents[3] / 'README.md'


def test_readme_parameter_tables_are_current():
    text = README.read_text()
    assert docgen.render(text) == text, 'stale tables: run python -m ssm_bringup.docgen README.md'


def test_every_node_has_a_table():
    text = README.read_text()
    for node in ('vehicle_sim', 'camera', 'controller', 'mocap', 'recorder'):
        assert f'#### `{node}`' in text
