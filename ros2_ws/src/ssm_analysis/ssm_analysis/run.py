"""One run's data as the analysis needs it, loaded from a bag in two passes.

``load_run(path)`` reads the plant's ground truth, the controller log and the mocap markers
(whichever are present) in one pass over their chunks, decoded in bulk (``ssm_bag.arrays``),
and the log times of every topic from the bag's message indexes for the counts.
Vehicle geometry (``l_f``, ``l_r``) and course geometry (``course.file``, a course file the
launcher names there when the run used one; else ``course.radius``, ``course.straight_length``,
``course.start_x``, ``course.start_y``, ``course.tape_width``) come from the bag's metadata
custom_data when present, else the paper's defaults; ``load_run(..., course_file=PATH)``
replaces the bag's course file (one that was moved).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import ssm_bag as bagmod
from ssm_bag.arrays import JointStates, Markers, Odometry
from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.course_file import load as load_course_file
from ssm_vehicle_sim.core.errors import CourseError
from ssm_vehicle_sim.core.path_course import PathCourse

L_F_DEFAULT = 0.075  # CG to front axle [m] (Table 1)
L_R_DEFAULT = 0.15   # CG to rear axle [m] (Table 1)
ODOM, JOINTS, TYRE = '/ssm/vehicle/odom', '/ssm/vehicle/joint_states', '/ssm/vehicle/tyre_state'
LOG, MARKERS, CLOCK = '/ssm/controller/log', '/ssm/mocap/markers', '/clock'


@dataclass
class Run:
    """Arrays of one run (None for a topic the bag does not have or that is empty).

    Attributes:
        name: label for legends (the bag directory's parent name, or its own).
        course: the course geometry. l_f, l_r: CG to front / rear axle [m].
        odom, joints, tyre, log, markers: topic data (see ``ssm_bag.reader``).
        log_times: log times [ns] of every topic in the bag.
        end_ns: sim end: newest /clock stamp, else newest odom stamp [ns].
    """

    name: str
    path: Path
    course: Course | PathCourse
    l_f: float
    l_r: float
    odom: Odometry | None
    joints: JointStates | None
    tyre: dict[str, np.ndarray] | None
    log: dict[str, np.ndarray] | None
    markers: Markers | None
    log_times: dict[str, np.ndarray] = field(default_factory=dict)
    end_ns: int | None = None


def _float(custom: dict[str, str], key: str, default: float) -> float:
    try:
        return float(custom[key])
    except (KeyError, ValueError):
        return default


class CourseFileError(ValueError):
    """The run's course file cannot be loaded (moved, changed into something invalid)."""


def course_from(custom: dict[str, str], course_file: str | None = None) -> Course | PathCourse:
    """The course of the run: its course file, else the oval of the defaults overridden by
    custom_data ``course.*`` entries. Raises CourseFileError."""
    name = course_file or custom.get('course.file')
    if name:
        try:
            return load_course_file(name)
        except CourseError as exc:
            raise CourseFileError(f'{exc}; give the course with --course FILE') from None
    base = Course()
    return Course(straight_length=_float(custom, 'course.straight_length', base.straight_length),
                  radius=_float(custom, 'course.radius', base.radius),
                  start_x=_float(custom, 'course.start_x', base.start_x),
                  start_y=_float(custom, 'course.start_y', base.start_y),
                  tape_width=_float(custom, 'course.tape_width', base.tape_width))


def run_name(path: Path) -> str:
    """Legend label of a bag: ``runs/fast/bag`` -> ``fast``."""
    path = Path(path).resolve()
    return path.parent.name if path.name == 'bag' else path.name


def load_run(path: Path | str, name: str | None = None, course_file: str | None = None) -> Run:
    """Load a run from a bag directory (raises ``BagError`` subclasses for damaged bags,
    CourseFileError for a course file that cannot be loaded)."""
    b = bagmod.open_bag(path)
    counts = b.counts()
    have = {t for t, n in counts.items() if n > 0}
    b.load_raw([t for t in (ODOM, JOINTS, TYRE, LOG, MARKERS) if t in have])
    times = b.log_times()
    ends = [int(times[t].max()) for t in (CLOCK, ODOM) if t in times and len(times[t])]
    custom = b.custom_data
    return Run(
        name=name or run_name(b.path), path=b.path, course=course_from(custom, course_file),
        l_f=_float(custom, 'l_f', L_F_DEFAULT), l_r=_float(custom, 'l_r', L_R_DEFAULT),
        odom=bagmod.odometry(b) if ODOM in have else None,
        joints=bagmod.joint_states(b) if JOINTS in have else None,
        tyre=bagmod.named_scalars(b, TYRE) if TYRE in have else None,
        log=bagmod.named_scalars(b, LOG) if LOG in have else None,
        markers=bagmod.markers(b) if MARKERS in have else None,
        log_times=times, end_ns=ends[0] if ends else None)
