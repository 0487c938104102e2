"""The launcher's course checks (issue 15): steering geometry, laps on an open path, the mocap
volume, and what the bag's metadata says about the course."""
from __future__ import annotations

import math

import pytest

from ssm_bringup import course_checks, launcher
from ssm_vehicle_sim.core import course_file
from ssm_vehicle_sim.core.params import CourseParams


def _plan(argv):
    return launcher.build_plan(launcher.parse_args(argv))


def _refusal(argv) -> str:
    with pytest.raises(launcher.LaunchError) as exc:
        _plan(argv)
    return str(exc.value)


def _both(name: str, value) -> list[str]:
    """A shared fact, given once for every node (no node prefix)."""
    return ['--param', f'{name}={value}']


def _hairpins(tmp_path, radius: float) -> str:
    p = tmp_path / f'hairpin_{radius}.yaml'
    p.write_text('start: {x: -0.5, y: -0.5, heading: 0.0}\ntape_width: 0.02\nclosed: true\n'
                 'segments:\n  - line: 0.7\n  - line: 0.1\n'
                 f'  - arc: {{radius: {radius}, angle: 180.0}}\n  - line: 0.8\n'
                 f'  - arc: {{radius: {radius}, angle: 180.0}}\n')
    return str(p)


def test_the_smallest_radius_follows_from_the_rear_steering_limit(tmp_path):
    # wheelbase W = 0.225 m, steering limit 0.6 rad: R_min = W / tan(0.6) = 0.3289 m
    r_min = 0.225 / math.tan(0.6)
    _plan(_both('course.file', _hairpins(tmp_path, round(r_min + 0.002, 4))) + ['--duration', '1'])
    msg = _refusal(_both('course.file', _hairpins(tmp_path, 0.32)) + ['--duration', '1'])
    assert 'segment 3 (arc): radius 0.320 m is tighter than the car can steer' in msg, msg
    assert f'atan(W / R) = {math.atan(0.225 / 0.32):.3f} rad' in msg
    assert f'smallest radius {r_min:.3f} m' in msg and '\n' not in msg


def test_a_longer_arm_needs_more_arm_angle_and_can_be_refused_for_it(tmp_path):
    # arm limit 0.8 rad (controller.arm_limit): asin(L / 2R) <= 0.8 needs L <= 2 R sin(0.8)
    course = _hairpins(tmp_path, 0.5)
    ok = 2 * 0.5 * math.sin(0.8) - 0.01
    _plan(_both('course.file', course) + ['--param', f'look_ahead={ok}', '--duration', '1'])
    msg = _refusal(_both('course.file', course) + ['--param', 'look_ahead=0.8', '--duration', '1'])
    assert 'arm angle asin(L / 2R) = 0.927 rad' in msg, msg


def test_laps_on_an_open_path_are_refused_and_nothing_starts(capsys):
    assert launcher.main(['--scenario', 'bay', '--laps', '2', '--out', '/nonexistent/never']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'vehicle_sim.sim.laps: 2 laps requested on an open course' in err


@pytest.mark.parametrize('name', course_file.bundled())
def test_every_bundled_course_passes_its_checks_with_the_paper_car(name, capsys):
    plan = _plan(_both('course.file', name) + ['--duration', '1'])
    assert course_checks.volume_warning(plan['resolved']) is None
    assert capsys.readouterr().err == ''


def test_a_course_outside_the_capture_volume_is_warned_about(tmp_path, capsys):
    p = tmp_path / 'long.yaml'
    p.write_text('start: {x: -0.5, y: -0.5, heading: 0.0}\ntape_width: 0.02\nclosed: false\n'
                 'segments:\n  - line: 3.0\n')
    _plan(_both('course.file', str(p)) + ['--duration', '1'])
    err = capsys.readouterr().err
    assert err.startswith('warning: course.file ') and 'leaves the mocap capture volume' in err
    assert 'x [-0.500, 2.500] m' in err and err.count('\n') == 1


def test_the_bag_names_the_course_and_the_oval_file_as_the_oval():
    oval = course_checks.course_facts(CourseParams())
    assert oval == {'course.straight_length': '0.7', 'course.radius': '0.5', 'course.start_x': '-0.5',
                    'course.start_y': '-0.5', 'course.tape_width': '0.02'}
    assert course_checks.course_facts(CourseParams(file='oval')) == oval  # same bag as the built-in
    assert course_checks.course_facts(CourseParams(radius=0.6))['course.radius'] == '0.6'
    assert course_checks.course_facts(CourseParams(file='s_bend')) == {'course.file': 's_bend'}
    plan = _plan(_both('course.file', 's_bend') + ['--duration', '1'])
    assert plan['overrides']['recorder']['custom_data'].startswith('course.file=s_bend,l_f=')


def test_a_front_steered_car_is_checked_against_its_own_geometry(tmp_path):
    """Front-steer SSM (front_ratio 2/3): with the pivot on the steered axle the arm needs
    about delta_f + asin(L / 2R) (docs/PHYSICS.md 12.3), which reaches the 0.8 rad arm limit
    near R = 0.440 m, far wider than the rear-steer car's 0.329 m."""
    course = _hairpins(tmp_path, 0.36)
    front = ['--scenario', 'front_steer', '--duration', '1']
    _plan(_both('course.file', course) + ['--duration', '1'])          # the paper's car: fits
    msg = _refusal(_both('course.file', course) + front)
    assert 'segment 3 (arc): radius 0.360 m is tighter than the car can steer' in msg, msg
    assert 'front_ratio 0.6667, rear_ratio 0' in msg and '\n' not in msg
    r_min = float(msg.split('smallest radius ')[1].split(' m')[0])
    phi, delta_f, _ = course_checks.steady_angles(0.6667, 0.0, 0.225, 0.225, r_min)
    assert phi == pytest.approx(0.8, abs=1e-3)                       # the arm limit binds
    # the closed form of 12.3 (pivot on the tape) is within a degree of the law's steady state
    assert phi == pytest.approx(math.asin(0.225 / r_min) + math.asin(0.225 / (2 * r_min)), abs=0.02)
    _plan(_both('course.file', _hairpins(tmp_path, round(r_min + 0.005, 3))) + front)


def test_steady_angles_of_the_four_wheel_steer_ssm_are_exact():
    """Reverse phase, l = L: phi = 2 delta with sin delta = L / 2R at every radius (12.4)."""
    for radius in (0.3, 0.5, 2.0):
        phi, delta_f, delta_r = course_checks.steady_angles(0.5, -0.5, 0.225, 0.225, radius)
        assert delta_f == pytest.approx(math.asin(0.225 / (2 * radius)), abs=1e-9)
        assert delta_r == -delta_f and phi == pytest.approx(2 * delta_f, abs=1e-9)
