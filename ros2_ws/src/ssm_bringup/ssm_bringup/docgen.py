"""Keeps the README's parameter tables in step with the parameter dataclasses.

    python -m ssm_bringup.docgen README.md          # rewrite the tables in place
    python -m ssm_bringup.docgen README.md --check  # exit 1 if they are stale (a test runs this)

The tables live between ``<!-- params:begin -->`` and ``<!-- params:end -->``; one table
per node of config/graph.yaml, generated from the fields' ``param()`` declarations.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ssm_common.params import spec_table
from ssm_bringup.scenario import params_class
from ssm_bringup.graph import load_graph

BEGIN, END = '<!-- params:begin -->', '<!-- params:end -->'


def _cell(text: str) -> str:
    return text.replace('|', '\\|').replace('\n', ' ')


def parameter_tables() -> str:
    """Markdown: a heading and a table per node."""
    parts = []
    for spec in load_graph():
        cls = params_class(spec)
        parts.append(f'#### `{spec.name}` ({spec.package}, `{cls.__module__}.{cls.__name__}`)\n')
        parts.append('| name | default | range | unit | meaning |')
        parts.append('|---|---|---|---|---|')
        for name, default, rng, unit, desc in spec_table(cls):
            parts.append(f'| `{name}` | `{_cell(default)}` | {_cell(rng)} | {_cell(unit)} | {_cell(desc)} |')
        parts.append('')
    return '\n'.join(parts)


def render(text: str) -> str:
    """``text`` with the block between the markers replaced by fresh tables."""
    if BEGIN not in text or END not in text:
        raise SystemExit(f'markers {BEGIN} ... {END} not found')
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f'{head}{BEGIN}\n{parameter_tables()}{END}{tail}'


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('readme', type=Path)
    ap.add_argument('--check', action='store_true', help='exit 1 if the tables are out of date')
    args = ap.parse_args(argv)
    old = args.readme.read_text()
    new = render(old)
    if args.check:
        if new != old:
            print(f'{args.readme}: parameter tables are stale; run python -m ssm_bringup.docgen {args.readme}',
                  file=sys.stderr)
            return 1
        return 0
    args.readme.write_text(new)
    return 0


if __name__ == '__main__':
    sys.exit(main())
