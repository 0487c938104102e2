"""Metrics on a course from a file (issue 15): segments by kind, the open end, the course
named in the bag's custom_data."""
from __future__ import annotations

import numpy as np
import pytest

from ssm_analysis import metrics
from ssm_analysis.kinematics import mid_curve, segments
from ssm_analysis.run import CourseFileError, course_from
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course


def test_segments_of_the_oval_are_its_straights_and_curves():
    c = Course()
    s1, s2, s3, lap = c.segment_bounds()
    s = np.array([0.1, s1 + 0.1, s2 + 0.1, s3 + 0.1, lap + 0.1])
    curve, index = segments(c, s)
    assert curve.tolist() == [False, True, False, True, False]
    assert index.tolist() == [0, 0, 1, 1, 0]
    mid = mid_curve(c, np.array([s1 + (s2 - s1) / 2, s1 + 0.01, s3 + (lap - s3) / 2]))
    assert mid.tolist() == [True, False, True]


def test_segments_of_a_file_course_follow_its_lines_and_arcs():
    c = course_file.load('s_bend')
    table = c.segment_table()
    assert [g.kind for g in table][:4] == ['straight', 'curve', 'curve', 'straight']
    mids = np.array([(g.start + g.end) / 2 for g in table])
    curve, index = segments(c, mids)
    assert curve.tolist() == [g.kind == 'curve' for g in table]
    assert index.tolist() == [g.index for g in table]
    assert mid_curve(c, mids).tolist() == [g.kind == 'curve' for g in table]


def test_tracking_on_an_open_path_leaves_out_what_lies_beyond_its_ends():
    c = course_file.load('bay')   # first aisle: y = -0.5 from x = -0.5 to 0.5
    x = np.linspace(-0.4, 0.4, 81)
    front = np.stack([x, np.full_like(x, -0.5 + 0.004)], axis=1)      # 4 mm left of the tape
    behind = np.array([[-0.7, -0.5 + 0.05]])                           # before the start line
    t = metrics.tracking(c, np.vstack([behind, front]), np.vstack([behind, front]))
    assert t['front_rms_straight'] == pytest.approx(0.004)
    assert t['front_max'] == pytest.approx(0.004)
    assert t['front_rms_curve'] is None


def test_the_course_comes_from_custom_data_and_a_moved_file_says_what_to_do(tmp_path):
    assert course_from({}) == Course()
    assert course_from({'course.radius': '0.6'}).radius == 0.6
    assert course_from({'course.file': 'bay'}).closed is False
    with pytest.raises(CourseFileError, match=r'does not exist .*; give the course with --course FILE'):
        course_from({'course.file': str(tmp_path / 'moved.yaml')})
    assert course_from({'course.file': str(tmp_path / 'moved.yaml')}, 'ellipse').closed
