"""Renderer of a course file (distance field): against the oval's closed form, the exact
distances, the square cut of an open end, tape gaps."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from ssm_camera.core.camera import CameraModel
from ssm_camera.core.params import CameraParams
from ssm_camera.core.render import Renderer
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.course import Course

P = CameraParams()
MODEL = CameraModel(P)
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


def load(tmp_path: Path, text: str):
    path = tmp_path / 'c.yaml'
    path.write_text(text)
    return course_file.load(str(path))


@pytest.fixture(scope='module')
def split_oval(tmp_path_factory):
    return load(tmp_path_factory.mktemp('course'), SPLIT_OVAL)


def test_field_renders_the_oval_as_its_closed_form_does(split_oval):
    """The same oval drawn from the distance field and from the closed form: within 1 DN."""
    field, closed_form = Renderer(split_oval, MODEL), Renderer(Course(), MODEL)
    oval = Course()
    worst, tape_px = 0, 0
    for i in range(120):
        x, y, h = oval.pose_at(oval.lap_length * i / 120)
        pose = (x - 0.075 * math.cos(h) + 0.01 * math.sin(i), y - 0.075 * math.sin(h), h, 0.2 * math.sin(0.7 * i))
        a = closed_form.render(*pose).astype(int)
        b = field.render(*pose).astype(int)
        worst = max(worst, int(np.abs(a - b).max()))
        tape_px += int((a > P.background_level + 100).sum())
    assert tape_px > 120 * 500  # the tape is in view
    assert worst <= 1


def test_field_holds_the_exact_distance_at_its_cells(split_oval):
    f = Renderer(split_oval, MODEL).field
    rng = np.random.default_rng(4)
    rows = rng.integers(0, f.dist.shape[0], 20000)
    cols = rng.integers(0, f.dist.shape[1], 20000)
    x, y = f.x0 + f.spacing * cols, f.y0 + f.spacing * rows
    exact = np.abs(Course().signed_distance(x, y))
    band = exact < f.far - 1.0
    assert band.sum() > 100
    assert np.max(np.abs(f.dist[rows, cols][band] - exact[band])) < 1e-6  # float32 of the exact value
    assert np.all(f.dist[rows, cols][exact > f.far - 1.0 + 0.003] == np.float32(f.far))


def test_an_open_end_is_cut_square(tmp_path):
    """A straight path ending at x = 0: tape up to the end line, none beyond it."""
    course = load(tmp_path, 'start: {x: -1.0, y: 0.0, heading: 0.0}\ntape_width: 0.02\n'
                            'closed: false\nsegments:\n  - line: 1.0\n')
    r = Renderer(course, MODEL)
    # pan axis 0.2 m before the end, looking along the tape: the end is in view
    img = r.render(-0.2 - MODEL.arm_offset, 0.0, 0.0, 0.0)
    rays = MODEL.ground_rays
    fx = rays.x - 0.2  # floor points in the course frame (x forward = course x)
    fy = rays.y
    w = rays.footprint_width
    inside = rays.valid & (np.abs(fy) < 0.01 - w) & (fx < -w) & (fx > -0.2)
    beyond = rays.valid & (fx > w)
    assert inside.sum() > 50 and beyond.sum() > 500
    assert np.all(img[inside] == P.tape_level)
    assert np.all(img[beyond] == P.background_level)


def test_file_course_gaps_hide_the_tape(tmp_path):
    course = load(tmp_path, SPLIT_OVAL + 'gaps: [0.45, 0.55]\n')
    plain = Renderer(load(tmp_path, SPLIT_OVAL), MODEL).render(-0.3 - MODEL.arm_offset, -0.5, 0.0, 0.0)
    gapped = Renderer(course, MODEL).render(-0.3 - MODEL.arm_offset, -0.5, 0.0, 0.0)
    rays = MODEL.ground_rays
    s = -0.3 + 0.5 + rays.x  # progress of each floor point on the bottom straight (start at x = -0.5)
    in_gap = rays.valid & (s > 0.455) & (s < 0.545) & (np.abs(rays.y) < 0.005)
    outside = rays.valid & (s < 0.445) & (np.abs(rays.y) < 0.005)
    assert in_gap.sum() > 20 and outside.sum() > 20
    assert np.all(plain[in_gap] == P.tape_level) and np.all(gapped[in_gap] == P.background_level)
    assert np.array_equal(plain[outside], gapped[outside])


def test_far_and_absurd_poses_show_only_the_floor(split_oval):
    r = Renderer(split_oval, MODEL)
    for pose in ((5.0, 5.0, 0.3, 0.0), (1e300, -1e300, 1.0, 0.0)):
        assert np.all(r.render(*pose) == P.background_level)
