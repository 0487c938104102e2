"""A command whose reader closes the pipe (| head) ends quietly with 141, no traceback."""
from __future__ import annotations

import subprocess
import sys

import pytest

from ssm_common.cli_exit import EXIT_BROKEN_PIPE


@pytest.mark.parametrize('module', ['ssm_bag.cli', 'ssm_analysis.cli',
                                    'ssm_analysis.compare', 'ssm_tools.topic_tool',
                                    'ssm_tools.param_tool'])
def test_every_tool_ends_through_run_main(module):
    import importlib.util
    source = open(importlib.util.find_spec(module).origin).read()
    assert 'sys.exit(run_main(main))' in source, module


def test_a_closed_pipe_ends_with_141_and_no_traceback():
    code = ('import sys\nfrom ssm_common.cli_exit import run_main\n'
            'def main():\n    for _ in range(100000):\n        print("x" * 100)\n    return 0\n'
            'sys.exit(run_main(main))\n')
    res = subprocess.run(['bash', '-c', f'set -o pipefail; {sys.executable} -c \'{code}\' | head -c 10 > /dev/null'],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == EXIT_BROKEN_PIPE == 141, res.stderr
    assert 'Traceback' not in res.stderr and 'BrokenPipeError' not in res.stderr, res.stderr
