"""Course files (issue 15): geometry against closed forms, the bundled courses, bad input.

Oracles: the oval's closed form (``Course``, its own code) for a chain of the same lines and
arcs that the loader cannot recognise as the oval; a full circle and a square, whose
distances and progress are one line of geometry each.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ssm_common.params import ParameterError
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course, LapCounter
from ssm_vehicle_sim.core.errors import CourseError
from ssm_vehicle_sim.core.params import CourseParams, SimParams, VehicleSimParams
from ssm_vehicle_sim.core.path_course import PathCourse

SPLIT_OVAL = """start: {x: -0.5, y: -0.5, heading: 0.0}
tape_width: 0.02
closed: true
segments:
  - line: 0.35
  - line: 0.35
  - arc: {radius: 0.5, angle: 180.0}
  - line: 0.7
  - arc: {radius: 0.5, angle: 180.0}
"""


def write(tmp_path: Path, text: str, name: str = 'c.yaml') -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def segments_file(tmp_path, segments: str, closed: bool = True, start='{x: 0.0, y: 0.0, heading: 0.0}',
                  extra: str = '') -> str:
    return write(tmp_path, f'start: {start}\ntape_width: 0.02\nclosed: {str(closed).lower()}\n'
                           f'segments:\n{segments}{extra}')


def test_a_chain_of_the_ovals_pieces_agrees_with_its_closed_form(tmp_path):
    chain = course_file.load(write(tmp_path, SPLIT_OVAL))
    oval = Course()
    assert isinstance(chain, PathCourse)  # the split straight keeps it from being recognised
    assert chain.lap_length == pytest.approx(oval.lap_length, abs=1e-12)
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-1.3, 1.0, 5000), rng.uniform(-0.9, 0.9, 5000)
    assert np.max(np.abs(chain.signed_distance(x, y) - oval.signed_distance(x, y))) < 1e-12
    near = np.abs(oval.signed_distance(x, y)) < 0.3
    ds = np.abs(chain.progress(x, y) - oval.progress(x, y))[near]
    assert np.max(np.minimum(ds, oval.lap_length - ds)) < 1e-9
    for s in np.linspace(0.0, oval.lap_length, 37):
        assert chain.pose_at(s) == pytest.approx(oval.pose_at(s), abs=1e-12)
        assert chain.curvature_at(s) == oval.curvature_at(s)
    # scalar (plant) path equals the array path
    pts = list(zip(x[:300].tolist(), y[:300].tolist()))
    assert [chain.progress(a, b) for a, b in pts] == pytest.approx(chain.progress(x[:300], y[:300]),
                                                                    abs=1e-12)


def test_the_oval_file_builds_the_built_in_oval_exactly():
    assert course_file.load('oval') == Course()
    assert CourseParams(file='oval').build() == CourseParams().build()


def test_a_full_circle_right_turn_distance_sign_and_progress():
    # arc of -360 deg (clockwise) from the origin heading +x: centre (0, -R)
    r = 0.6
    c = course_file.load(str(_circle_file(r)))
    ang = np.linspace(0.1, 6.0, 50)
    rho = np.linspace(0.3, 0.9, 50)
    x, y = rho * np.sin(ang), -r + rho * np.cos(ang)   # clockwise angle from the start, top
    # clockwise: the right of the driving direction is inside the circle
    assert c.signed_distance(x, y) == pytest.approx(r - rho, abs=1e-12)
    assert c.progress(x, y) == pytest.approx(r * ang, abs=1e-12)
    assert c.curvature_at(1.0) == pytest.approx(-1.0 / r)


def _circle_file(r: float) -> Path:
    import tempfile
    d = Path(tempfile.mkdtemp())
    p = d / 'circle.yaml'
    p.write_text(f'start: {{x: 0.0, y: 0.0, heading: 0.0}}\ntape_width: 0.02\nclosed: true\n'
                 f'segments:\n  - arc: {{radius: {r}, angle: -360.0}}\n')
    return p


def test_a_polyline_square_distances_progress_and_segments(tmp_path):
    (tmp_path / 'sq.csv').write_text('x,y\n0,0\n1,0\n1,1\n0,1\n0,0\n')  # closed: last repeats the first
    c = course_file.load(write(tmp_path, 'tape_width: 0.02\nclosed: true\npolyline: sq.csv\n'))
    assert c.lap_length == pytest.approx(4.0)
    assert c.signed_distance(0.5, 0.5) == pytest.approx(-0.5)      # inside a CCW loop
    assert c.signed_distance(0.5, -0.2) == pytest.approx(0.2)      # outside
    assert c.signed_distance(1.3, 1.4) == pytest.approx(0.5)       # beyond the corner (1, 1)
    assert c.progress(0.3, -0.1) == pytest.approx(0.3)
    assert c.progress(1.1, 0.7) == pytest.approx(1.7)
    # every piece turns 90 deg at its ends: all curves, merged into one segment per run
    assert [g.kind for g in c.segment_table()] == ['curve']


def test_open_path_progress_clamps_and_laps_are_never_counted(tmp_path):
    c = course_file.load(segments_file(tmp_path, '  - line: 1.0\n  - arc: {radius: 0.5, angle: 90.0}\n',
                                       closed=False))
    assert not c.closed
    assert c.progress(-0.3, 0.0) == 0.0
    assert c.progress(2.0, 5.0) == pytest.approx(c.lap_length)
    assert c.signed_distance(-0.3, 0.0) == pytest.approx(0.3)      # to the start point
    counter = LapCounter(c)
    for s in np.linspace(0.0, c.lap_length, 200):
        counter.update(float(s))
    assert counter.laps == 0 and counter.distance == pytest.approx(c.lap_length)


def test_bundled_courses_load_start_at_a_and_close():
    assert set(course_file.bundled()) >= {'oval', 's_bend', 'tight_curve', 'bay', 'ellipse'}
    for name in course_file.bundled():
        c = course_file.load(name)
        x0, y0, h0 = c.pose_at(0.0)
        assert (x0, y0) == pytest.approx((-0.5, -0.5), abs=1e-6), name
        assert h0 == pytest.approx(0.0, abs=0.01), name  # a polyline: its first chord
        if c.closed:
            x, y, _ = c.pose_at(c.lap_length - 1e-9)
            assert math.hypot(x + 0.5, y + 0.5) < 1e-3, name
    assert not course_file.load('bay').closed


def test_file_gaps_and_tape_gaps_both_hide_the_tape(tmp_path):
    path = write(tmp_path, SPLIT_OVAL + 'gaps: [0.1, 0.2]\n')
    c = CourseParams(file=path, tape_gaps=(1.0, 1.1)).build()
    assert c.gaps == ((0.1, 0.2), (1.0, 1.1))
    assert c.in_gap(0.15) and c.in_gap(1.05) and not c.in_gap(0.5)


# --- bad input: one line naming the file, line and segment or row ---------------------------
@pytest.mark.parametrize('segments, closed, expect', [
    ('  - line: 0.7\n  - arc: {radius: 0.5, angle: 180.0}\n  - line: 0.7\n'
     '  - arc: {radius: 0.5, angle: 170.0}\n', True, r'do not join: segment 4 \(arc\) ends at'),
    ('  - line: 0.7\n  - lin: 0.3\n', False, r':6: segment 2: .* is not a segment'),
    ('  - line: -1.0\n', False, r':5: segment 1: line must be >= 0'),
    ('  - arc: {radius: 0.5, angle: 0.0}\n', False, r'segment 1: arc needs radius > 0 m and 0 < \|angle\|'),
    # a figure eight of two circles: the centreline crosses itself
    ('  - arc: {radius: 0.5, angle: 360.0}\n  - arc: {radius: 0.5, angle: -360.0}\n', True,
     r'crosses itself: segment 2 \(arc\) meets segment 1 \(arc\)'),
])
def test_bad_segment_files_name_the_segment(tmp_path, segments, closed, expect):
    path = segments_file(tmp_path, segments, closed=closed)
    with pytest.raises(CourseError, match=expect) as err:
        course_file.load(path)
    assert '\n' not in str(err.value) and path in str(err.value)


@pytest.mark.parametrize('rows, expect', [
    ('0,0\n1,0\n1,0\n1,1\n', r'sq.csv:3: row repeats the point \(1.0, 0.0\) of line 2'),
    ('0,0\n1,0\n1,1\n0.5,-0.5\n', r'crosses itself: row 3 to 4 of sq.csv meets row 1 to 2 of sq.csv'),
    ('0,0\n1,zero\n', r'sq.csv:2: expected two numbers x,y'),
])
def test_bad_polylines_name_the_row(tmp_path, rows, expect):
    (tmp_path / 'sq.csv').write_text(rows)
    with pytest.raises(CourseError, match=expect) as err:
        course_file.load(write(tmp_path, 'tape_width: 0.02\nclosed: false\npolyline: sq.csv\n'))
    assert '\n' not in str(err.value)


def test_unknown_keys_and_names_are_refused_with_the_choices(tmp_path):
    with pytest.raises(CourseError, match=r':2: unknown key .tape.; a course file has'):
        course_file.load(write(tmp_path, 'closed: true\ntape: 0.02\n'))
    with pytest.raises(CourseError, match=r'unknown bundled course .ovl.; choose one of bay, ellipse'):
        course_file.load('ovl')


def test_params_refuse_oval_values_beside_a_file_and_laps_on_an_open_path():
    with pytest.raises(ParameterError, match=r'^course.radius: has no effect with course.file'):
        CourseParams(file='oval', radius=0.6)
    with pytest.raises(ParameterError, match=r'^sim.laps: 2 laps requested on an open course'):
        VehicleSimParams(course=CourseParams(file='bay'), sim=SimParams(laps=2))
    VehicleSimParams(course=CourseParams(file='bay'), sim=SimParams(duration=5.0))  # fine
    with pytest.raises(ParameterError, match=r'^course.file: .*does not exist'):
        CourseParams(file='/nonexistent/floor.yaml')
