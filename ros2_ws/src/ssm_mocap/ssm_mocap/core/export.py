"""ProReflex-like tab-separated capture file, written while the run goes.

Layout (like a Qualisys TSV export, positions in millimetres)::

    NO_OF_FRAMES<TAB>14400          (filled in by close(); 0 while the run goes)
    NO_OF_CAMERAS<TAB>0             (emulated: no cameras)
    NO_OF_MARKERS<TAB>2
    FREQUENCY<TAB>240
    NO_OF_ANALOG<TAB>0
    ANALOG_FREQUENCY<TAB>0
    DESCRIPTION<TAB>ssm-sim ProReflex emulation ...
    TIME_STAMP<TAB>2025-01-01, 12:00:00
    DATA_INCLUDED<TAB>3D
    MARKER_NAMES<TAB>front<TAB>rear
    Frame<TAB>Time<TAB>front X<TAB>front Y<TAB>front Z<TAB>rear X<TAB>rear Y<TAB>rear Z
    1<TAB>0.000000<TAB>-425.012<TAB>...

Frame numbers start at 1 (frame = sample index n + 1), time is ``n / rate`` [s] with six
decimals, positions are [mm] with three decimals; a lost marker's three fields read
``NaN`` (``numpy.loadtxt(path, skiprows=HEADER_LINES)`` reads the data block). Rows are
flushed every ``flush_every`` samples (one second of capture by default), so a run that
is killed leaves all but its last second on disk, with ``NO_OF_FRAMES`` still 0.
"""
from __future__ import annotations

import datetime
import math
from typing import TextIO

from ssm_mocap.core.emulator import MARKER_NAMES, NS_PER_S, MarkerSample
from ssm_mocap.core.errors import ExportError

#: Lines before the first data row (header keys plus the column-title line).
HEADER_LINES = 11
#: Text written for each coordinate of a lost marker.
MISSING = 'NaN'
_COUNT_WIDTH = 12  # room reserved for NO_OF_FRAMES, rewritten in place by close()


class TsvExporter:
    """Writes capture samples to ``path`` as they come; use as a context manager or close()."""

    def __init__(self, path: str, rate: int, *, description: str = 'ssm-sim ProReflex emulation',
                 created: datetime.datetime | None = None, flush_every: int | None = None) -> None:
        """Create (truncate) ``path`` and write the header.

        Args:
            path: output file; its directory must exist.
            rate: capture rate [Hz] written as FREQUENCY.
            description: one line for the DESCRIPTION key (tabs and newlines are replaced).
            created: TIME_STAMP of the header; default now (local time).
            flush_every: rows between flushes; default ``rate`` (one second of capture).

        Raises:
            ExportError: the file cannot be created.
        """
        self.path = path
        self.rows = 0
        self._flush_every = max(1, rate if flush_every is None else flush_every)
        try:
            self._f: TextIO | None = open(path, 'w', encoding='ascii', newline='\n')
        except OSError as exc:
            raise ExportError(f'cannot create the capture file {path!r}: {exc.strerror}; '
                              f'set export_path to a writable file in an existing directory '
                              f'(or to an empty string for no file)') from exc
        stamp = (created or datetime.datetime.now()).strftime('%Y-%m-%d, %H:%M:%S')
        text = ' '.join(description.split())
        self._guard(self._f.write, 'NO_OF_FRAMES\t')
        self._count_at = self._f.tell()
        columns = ['Frame', 'Time'] + [f'{m} {a}' for m in MARKER_NAMES for a in 'XYZ']
        self._guard(self._f.write, ''.join([
            '0'.ljust(_COUNT_WIDTH), '\n',
            'NO_OF_CAMERAS\t0\n',
            f'NO_OF_MARKERS\t{len(MARKER_NAMES)}\n',
            f'FREQUENCY\t{rate}\n',
            'NO_OF_ANALOG\t0\n',
            'ANALOG_FREQUENCY\t0\n',
            f'DESCRIPTION\t{text}\n',
            f'TIME_STAMP\t{stamp}\n',
            'DATA_INCLUDED\t3D\n',
            'MARKER_NAMES\t' + '\t'.join(MARKER_NAMES) + '\n',
            '\t'.join(columns) + '\n',
        ]))
        self._guard(self._f.flush)

    def write(self, sample: MarkerSample) -> None:
        """Append one row: frame, time [s], front X Y Z [mm], rear X Y Z [mm]."""
        if self._f is None:
            raise ExportError(f'capture file {self.path!r} is already closed; create a new '
                              f'TsvExporter to write more samples')
        fields = [str(sample.n + 1), f'{sample.t_ns / NS_PER_S:.6f}']
        for value in sample.positions.reshape(-1):
            fields.append(MISSING if math.isnan(value) else f'{value * 1000.0:.3f}')
        self._guard(self._f.write, '\t'.join(fields) + '\n')
        self.rows += 1
        if self.rows % self._flush_every == 0:
            self._guard(self._f.flush)

    def close(self) -> None:
        """Fill in NO_OF_FRAMES, flush and close the file (a second call does nothing)."""
        if self._f is None:
            return
        f, self._f = self._f, None
        try:
            f.seek(self._count_at)
            f.write(str(self.rows).ljust(_COUNT_WIDTH))
            f.close()
        except OSError as exc:
            raise ExportError(f'cannot finish the capture file {self.path!r}: {exc.strerror}; '
                              f'check free disk space') from exc

    def __enter__(self) -> 'TsvExporter':
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _guard(self, fn, *args):  # type: ignore[no-untyped-def]
        try:
            return fn(*args)
        except OSError as exc:
            raise ExportError(f'cannot write the capture file {self.path!r}: {exc.strerror}; '
                              f'check free disk space and permissions') from exc
