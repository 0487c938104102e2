"""Figures of a run, laid out like the paper's: Fig. 4 (simulation ground truth) and
Figs. 8/9 (what the experiment measured: mocap markers and the controller log).

Each function draws into a given list of four panels of ``ssm_analysis.raster_plot`` (so
``compare`` can overlay runs) and ``save_*`` makes a 2x2 PNG (1320 x 990 px). Data in
radians; degrees only on the axes.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from ssm_analysis.kinematics import axle_positions, axle_speeds, marker_speed
from ssm_analysis.raster_plot import Figure, Panel
from ssm_analysis.run import Run
from ssm_vehicle_sim.core.course import Course
from ssm_vehicle_sim.core.path_course import PathCourse

DEG = 180.0 / np.pi


def _t(t_ns: np.ndarray) -> np.ndarray:
    return t_ns * 1e-9


def draw_course(ax: Panel, course: Course | PathCourse) -> None:
    """Centreline (dashed) and tape edges of the course (the oval or a course file), equal axes."""
    n = max(720, int(course.lap_length / 0.005))
    ss = np.linspace(0.0, course.lap_length, n, endpoint=not course.closed)
    pose = np.array([course.pose_at(s) for s in ss])
    if course.closed:
        pose = np.vstack([pose, pose[:1]])
    ax.plot(pose[:, 0], pose[:, 1], color='0.5', lw=0.8, ls='--', label='course centreline')
    w = course.tape_width / 2
    normal = np.stack([-np.sin(pose[:, 2]), np.cos(pose[:, 2])], axis=1)  # left of travel
    for sign in (-1, 1):
        edge = pose[:, :2] + sign * w * normal
        ax.plot(edge[:, 0], edge[:, 1], color='0.8', lw=0.6)
    ax.set_aspect('equal', adjustable='datalim')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')


def _friction_spans(ax, run: Run) -> None:
    """Shade the time spans of friction case 2 (drift) and 3 (slip)."""
    if run.tyre is None or 'friction_case' not in run.tyre:
        return
    t = _t(run.tyre['t_ns'])
    case = np.nan_to_num(run.tyre['friction_case']).round()
    for value, colour, label in ((2, 'tab:red', 'case 2 drift'), (3, 'tab:orange', 'case 3 slip')):
        on = case == value
        edges = np.flatnonzero(np.diff(np.r_[0, on.astype(int), 0]))
        for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
            ax.axvspan(t[a], t[b - 1] + 1e-3, color=colour, alpha=0.25, lw=0,
                       label=label if k == 0 else None)


def fig4_axes(axes: Sequence, run: Run, colour: str | None = None, solo: bool = True) -> None:
    """Fig. 4-like panels from the plant's ground truth (odom, joint_states, tyre_state)."""
    a, b, c, d = axes
    tag = '' if solo else f' ({run.name})'
    if solo:
        draw_course(a, run.course)
    if run.odom is not None:
        front, rear = axle_positions(run.odom, run.l_f, run.l_r)
        a.plot(front[:, 0], front[:, 1], lw=1, color=colour or 'tab:blue', label='front axle' + tag)
        a.plot(rear[:, 0], rear[:, 1], lw=1, color=colour or 'tab:green', ls='-' if solo else ':',
               label='rear axle' + tag)
        vf, vr = axle_speeds(run.odom, run.l_f, run.l_r)
        t = _t(run.odom.t_ns)
        b.plot(t, vf, lw=1, color=colour or 'tab:blue', label='front axle' + tag)
        b.plot(t, vr, lw=1, color=colour or 'tab:green', ls='-' if solo else ':',
               label='rear axle' + tag)
    if run.joints is not None and 'rear_steer' in run.joints.position:
        c.plot(_t(run.joints.t_ns), run.joints.position['rear_steer'] * DEG, lw=1,
               color=colour or 'tab:purple', label='rear steering (measured)' + tag)
    front_steer = None if run.joints is None else run.joints.position.get('front_steer')
    if front_steer is not None and np.any(front_steer != 0.0):     # a car steered at the front
        c.plot(_t(run.joints.t_ns), front_steer * DEG, lw=1, color=colour or 'tab:orange',
               ls='-' if solo else ':', label='front steering (measured)' + tag)
    if run.tyre is not None:
        t = _t(run.tyre['t_ns'])
        if 'front_slip_angle' in run.tyre:
            d.plot(t, run.tyre['front_slip_angle'] * DEG, lw=1, color=colour or 'tab:blue',
                   label='front slip' + tag)
        if 'rear_slip_angle' in run.tyre:
            d.plot(t, run.tyre['rear_slip_angle'] * DEG, lw=1, color=colour or 'tab:green',
                   ls='-' if solo else ':', label='rear slip' + tag)
        if solo:
            _friction_spans(d, run)
    a.set_title('(a) axle trajectories')
    b.set(title='(b) axle speeds', xlabel='time [s]', ylabel='speed [m/s]')
    front_used = any((line.label or '').startswith('front steering') for line in c.lines)
    c.set(title='(c) steering angles' if front_used else '(c) rear steering angle',
          xlabel='time [s]', ylabel='angle [deg]')
    d.set(title='(d) tyre slip angles', xlabel='time [s]', ylabel='slip angle [deg]')


def mocap_axes(axes: Sequence, run: Run, colour: str | None = None, solo: bool = True) -> None:
    """Figs. 8/9-like panels from the mocap markers and the controller log alone."""
    a, b, c, d = axes
    tag = '' if solo else f' ({run.name})'
    if solo:
        draw_course(a, run.course)
    mk = run.markers
    if mk is not None:
        a.plot(mk.front[:, 0], mk.front[:, 1], lw=1, color=colour or 'tab:blue',
               label='front marker' + tag)
        a.plot(mk.rear[:, 0], mk.rear[:, 1], lw=1, color=colour or 'tab:green',
               ls='-' if solo else ':', label='rear marker' + tag)
        t = _t(mk.t_ns)
        b.plot(t, marker_speed(mk.t_ns, mk.front), lw=1, color=colour or 'tab:blue',
               label='front axle' + tag)
        b.plot(t, marker_speed(mk.t_ns, mk.rear), lw=1, color=colour or 'tab:green',
               ls='-' if solo else ':', label='rear axle' + tag)
    log = run.log
    if log is not None:
        t = _t(log['t_ns'])
        if 'steer_measured' in log:
            c.plot(t, log['steer_measured'] * DEG, lw=1, color=colour or 'tab:purple',
                   label='measured' + tag)
        if solo and 'steer_target' in log:
            c.plot(t, log['steer_target'] * DEG, lw=0.8, color='0.4', ls='--', label='target')
        if 'steer_error' in log:
            d.plot(t, log['steer_error'] * DEG, lw=1, color=colour or 'tab:red',
                   label='target - measured' + tag)
    a.set_title('(a) marker trajectories (mocap)')
    b.set(title='(b) axle speeds from markers', xlabel='time [s]', ylabel='speed [m/s]')
    c.set(title='(c) steering angle (controller log)', xlabel='time [s]', ylabel='angle [deg]')
    d.set(title='(d) steering error (controller log)', xlabel='time [s]', ylabel='error [deg]')


def new_figure(title: str) -> tuple[Figure, list[Panel]]:
    """A 2x2 figure (12 x 9 in at 110 dpi) with its four panels in paper order (a)..(d)."""
    fig = Figure(2, 2, figsize=(12, 9), dpi=110, title=title)
    return fig, fig.panels


def finish(fig: Figure, axes: Sequence[Panel], path: Path) -> Path:
    """Write ``path`` (PNG; grids and legends are part of every panel)."""
    return fig.save(path)


def fig4(run: Run) -> Figure:
    """The Fig. 4-like figure of one run (``Figure.save`` writes it; the panels keep their
    pixel transform, ``Panel.to_px``, for tests)."""
    fig, axes = new_figure(f'{run.name}: plant ground truth (cf. paper Fig. 4)')
    fig4_axes(axes, run)
    return fig


def mocap_figure(run: Run) -> Figure:
    """The Figs. 8/9-like figure of one run."""
    fig, axes = new_figure(f'{run.name}: motion capture and controller log (cf. paper Figs. 8/9)')
    mocap_axes(axes, run)
    return fig


def save_fig4(run: Run, path: Path) -> Path:
    """Fig. 4-like PNG of one run."""
    return fig4(run).save(path)


def save_mocap(run: Run, path: Path) -> Path:
    """Figs. 8/9-like PNG of one run."""
    return mocap_figure(run).save(path)
