"""ProReflex-like TSV export: header, units [mm], NaN for lost markers, flushed as it goes."""
from __future__ import annotations

import datetime
from dataclasses import replace

import numpy as np
import pytest

from mocap_motion import circle_run
from ssm_mocap.core import ExportError, MocapParams, TsvExporter
from ssm_mocap.core.export import HEADER_LINES

WHEN = datetime.datetime(2024, 5, 1, 12, 30, 0)


def _export(path, samples, **kwargs) -> None:
    with TsvExporter(str(path), 240, created=WHEN, **kwargs) as exporter:
        for s in samples:
            exporter.write(s)


def test_file_layout_and_values(tmp_path):
    samples = circle_run(replace(MocapParams(), occlusion_probability=0.05), 1001)
    path = tmp_path / 'run.tsv'
    _export(path, samples)
    lines = path.read_text().splitlines()
    header = dict(line.split('\t', 1) for line in lines[:HEADER_LINES - 1])
    assert int(header['NO_OF_FRAMES']) == len(samples) == 241
    assert header['NO_OF_MARKERS'] == '2' and header['FREQUENCY'] == '240'
    assert header['MARKER_NAMES'] == 'front\trear'
    assert header['TIME_STAMP'] == '2024-05-01, 12:30:00'
    assert lines[HEADER_LINES - 1].split('\t') == [
        'Frame', 'Time', 'front X', 'front Y', 'front Z', 'rear X', 'rear Y', 'rear Z']
    data = np.loadtxt(path, skiprows=HEADER_LINES, delimiter='\t')
    assert data.shape == (241, 8)
    assert (data[:, 0] == np.arange(1, 242)).all()
    assert np.allclose(data[:, 1], np.arange(241) / 240, rtol=0, atol=5e-7)
    want = np.array([s.positions.reshape(-1) for s in samples]) * 1000.0
    assert np.array_equal(np.isnan(data[:, 2:]), np.isnan(want))
    assert np.isnan(want).any()
    assert np.allclose(data[:, 2:], want, rtol=0, atol=5e-4, equal_nan=True)


def test_rows_are_on_disk_before_close(tmp_path):
    samples = circle_run(MocapParams(), 1001)
    path = tmp_path / 'live.tsv'
    exporter = TsvExporter(str(path), 240, flush_every=100)
    for s in samples[:150]:
        exporter.write(s)
    lines = path.read_text().splitlines()
    assert len(lines) == HEADER_LINES + 100
    assert lines[0].split('\t')[1].strip() == '0'             # not filled in until close
    exporter.close()
    exporter.close()                                          # second close: no effect
    assert len(path.read_text().splitlines()) == HEADER_LINES + 150
    with pytest.raises(ExportError, match='closed'):
        exporter.write(samples[0])


def test_unwritable_path_says_what_to_do(tmp_path):
    with pytest.raises(ExportError, match='export_path'):
        TsvExporter(str(tmp_path / 'no_such_dir' / 'run.tsv'), 240)
