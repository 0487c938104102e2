"""scripts/analyze and scripts/compare on synthetic bags: files written, metrics consistent."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import ssm_bag as bag
from ssm_analysis import cli, compare
from ssm_bag.errors import BagNotFoundError
from bag_synth import Synth, write_synth_bag


@pytest.fixture(scope='module')
def two_bags(tmp_path_factory):
    root = tmp_path_factory.mktemp('cli')
    write_synth_bag(root / 'fast' / 'bag', Synth(steps=2500, v=2.0, drop_odom=()))
    write_synth_bag(root / 'slow' / 'bag', Synth(steps=2500, v=1.0, drift_k=10**9, drop_odom=()))
    return root


def _png_ok(path):
    data = path.read_bytes()
    return data[:8] == b'\x89PNG\r\n\x1a\n' and len(data) > 20_000


def test_analyze_writes_figures_and_metrics(two_bags, capsys):
    out = two_bags / 'fast'  # default: the run folder holding the bag
    assert cli.main([str(two_bags / 'fast' / 'bag')]) == 0
    assert _png_ok(out / 'figures' / 'fig4_ground_truth.png')
    assert _png_ok(out / 'figures' / 'fig89_mocap.png')
    m = json.loads((out / 'metrics.json').read_text())
    assert m['overall']['laps_completed'] == 1 and m['overall']['drift_count'] == 1
    assert m['run'] == 'fast'
    assert 'laps completed 1' in capsys.readouterr().out


def test_analyze_refuses_damaged_bag(two_bags, tmp_path, capsys):
    import shutil
    d = tmp_path / 'bag'
    shutil.copytree(two_bags / 'fast' / 'bag', d)
    (d / 'metadata.yaml').unlink()
    assert cli.main([str(d), '--out', str(tmp_path / 'a')]) == 2
    assert 'scripts/bag repair' in capsys.readouterr().err


def test_compare_tabulates_side_by_side(two_bags, capsys):
    out = two_bags / 'cmp'
    assert compare.main([str(two_bags / 'fast' / 'bag'), str(two_bags / 'slow' / 'bag'),
                         '--out', str(out)]) == 0
    assert _png_ok(out / 'compare_fig4.png') and _png_ok(out / 'compare_fig89.png')
    text = (out / 'compare_metrics.md').read_text()
    assert text.splitlines()[0] == '| metric | fast | slow |'
    assert '| drift episodes | 1 | 0 |' in text
    assert '| mean front axle speed | 2.000 m/s | 1.000 m/s |' in text
    runs = json.loads((out / 'compare_metrics.json').read_text())
    assert [r['run'] for r in runs] == ['fast', 'slow']


def test_a_run_folder_is_taken_for_its_bag_and_runs_can_be_labelled(two_bags, capsys):
    # new-user walk-through: "scripts/analyze runs/x" failed with "holds no .mcap file"
    assert cli.main([str(two_bags / 'fast')]) == 0
    assert 'laps completed 1' in capsys.readouterr().out
    with pytest.raises(BagNotFoundError, match=f'looks like a run folder: its bag is {two_bags / "fast" / "bag"}'):
        bag.open_bag(two_bags / 'fast')  # the library takes paths as given, and says what was meant
    out = two_bags / 'cmp_labels'
    assert compare.main([str(two_bags / 'fast'), str(two_bags / 'slow'), '--out', str(out),
                         '--label', '2 m/s', '--label', '1 m/s']) == 0
    assert (out / 'compare_metrics.md').read_text().splitlines()[0] == '| metric | 2 m/s | 1 m/s |'
    with pytest.raises(SystemExit) as exc:
        compare.main([str(two_bags / 'fast'), str(two_bags / 'slow'), '--out', str(out),
                      '--label', 'only one'])
    assert exc.value.code == 2 and '1 --label for 2 bags' in capsys.readouterr().err


def test_a_folder_without_a_bag_says_so(tmp_path, capsys):
    (tmp_path / 'run' / 'bag').mkdir(parents=True)
    (tmp_path / 'run' / 'bag' / 'notes.txt').write_text('x')
    assert cli.main([str(tmp_path / 'run' / 'bag')]) == 2
    assert 'holds no .mcap file' in capsys.readouterr().err


def test_a_topic_counted_beyond_its_grid_is_an_error_not_zero_missing():
    # two graphs on one domain: /clock 8000 received for a 4 s run used to read "0 missing"
    from ssm_analysis.cli import over_count_error, summary_lines
    m = {'run': 'x', 'sim_duration_s': 4.0, 'overall': None, 'counts': {
        '/clock': {'received': 8000, 'expected': 4000, 'missing_gaps': 0},
        '/ssm/vehicle/odom': {'received': 4000, 'expected': 4000, 'missing_gaps': 0},
        '/ssm/controller/state': {'received': 3, 'expected': None, 'missing_gaps': 0}}}
    lines = summary_lines(m)
    assert any('/clock: 8000/4000' in ln and 'MORE THAN' in ln for ln in lines)
    assert not any('odom' in ln and 'MORE THAN' in ln for ln in lines)
    error = over_count_error(m)
    assert error.startswith('error: /clock hold more') and 'DDS domain' in error
    m['counts']['/clock']['received'] = 4000
    assert over_count_error(m) is None


def test_analyze_says_when_it_replaces_a_runs_own_figures(tmp_path, capsys):
    from ssm_analysis.cli import main
    write_synth_bag(tmp_path / 'bag', Synth(steps=300))
    assert main([str(tmp_path)]) == 0
    assert 'replacing' not in capsys.readouterr().out
    assert main([str(tmp_path)]) == 0
    assert 'replacing the 3 already there; --out DIR keeps them' in capsys.readouterr().out


def test_compare_needs_no_out(tmp_path, monkeypatch, capsys):
    from ssm_analysis.compare import main
    write_synth_bag(tmp_path / 'a' / 'bag', Synth(steps=300))
    write_synth_bag(tmp_path / 'b' / 'bag', Synth(steps=300))
    monkeypatch.chdir(tmp_path)
    assert main([str(tmp_path / 'a'), str(tmp_path / 'b')]) == 0
    made = list((tmp_path / 'compare').iterdir())
    assert len(made) == 1 and (made[0] / 'compare_metrics.json').is_file()


def _blas_setting(env_extra: dict, module: str = 'ssm_analysis.cli') -> tuple[str, int]:
    """OPENBLAS_NUM_THREADS and the thread count of a fresh interpreter that imports an
    analysis command's module (as ``python -m MODULE`` does) and then numpy."""
    env = {k: v for k, v in os.environ.items() if k != 'OPENBLAS_NUM_THREADS'} | env_extra
    code = (f'import {module}, os, numpy\n'
            'threads = [ln for ln in open("/proc/self/status") if ln.startswith("Threads:")]\n'
            'print(os.environ.get("OPENBLAS_NUM_THREADS"), threads[0].split()[1])\n')
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return out[0], int(out[1])


@pytest.mark.parametrize('module', ['ssm_analysis.cli', 'ssm_analysis.compare'])
def test_the_commands_run_numpy_on_one_blas_thread_unless_told_otherwise(module):
    """The analysis is one thread; OpenBLAS's pool (a thread per core) only costs CPU beside
    it, so scripts/analyze and scripts/compare set one BLAS thread before numpy loads, and
    keep a caller's value."""
    setting, threads = _blas_setting({}, module)
    assert setting == '1'
    assert threads == 1, 'numpy was imported before the BLAS setting took effect'
    setting, threads = _blas_setting({'OPENBLAS_NUM_THREADS': '2'}, module)
    assert setting == '2'
    if (os.cpu_count() or 1) > 1:  # OpenBLAS's own default: a pool beside the main thread
        assert threads > 1
