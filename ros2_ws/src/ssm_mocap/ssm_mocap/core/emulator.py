"""ProReflex emulation: 240 Hz marker positions from the 1 kHz vehicle state stream.

Sampling
    Sample ``n`` is taken at exactly ``t_n = n / rate`` seconds of sim time (``rate`` =
    ``MocapParams.sample_rate``, 240 Hz by default), ``n = 0, 1, ...``, and stamped
    ``round(n * 1e9 / rate)`` ns in integer arithmetic (:func:`sample_stamp_ns`). A sample
    is produced as soon as a state at or after ``t_n`` has been fed, so states
    ``t_k = k ms, k = 0..N-1`` give ``floor((N-1) * 240 / 1000) + 1`` samples. When the first
    state fed is later than 0, sampling starts at the first ``t_n`` at or after it.

Interpolation (sample instants fall between the 1 ms states)
    For each marker, the position ``p = p_cg + R(theta) r`` and velocity
    ``v = v_cg + omega x R(theta) r`` (``r`` the body-frame offset) are computed at the two
    bracketing states, and the position at ``t_n`` is the cubic Hermite interpolant of those
    two positions and velocities. With ``h`` = state spacing (1 ms) its error is

    * ``<= h**4 / 384 * max|p''''|`` for smooth motion: steady cornering at 2 m/s on
      R = 0.5 m (``|p''''| = v**4 / R**3``) gives 3.3e-13 m, where linear interpolation of the
      positions alone would be off by ``h**2 / 8 * v**2 / R`` = 1.0e-6 m;
    * ``<= h**2 / 16 * max|p''|`` for any motion with bounded acceleration (Peano-kernel
      bound, reached when the acceleration jumps, e.g. at a friction-case switch): even
      50 m/s**2 of marker acceleration gives 3.1e-6 m,

    far below the 0.2 mm measuring error. ``tests/unit/mocap/test_interpolation.py`` checks
    the first against an analytic circular motion.

Measuring error
    Independent per axis and marker: Gaussian with standard deviation ``noise_sigma``
    truncated to ``|e| <= noise_limit`` by redrawing (defaults 0.06667 mm and 0.2 mm, i.e.
    truncation at 3 sigma; spread after truncation :func:`truncated_sigma` = 0.0658 mm,
    mean 0). Drawn for every marker of every sample, lost or not, so occlusion does not
    shift the error sequence.

Lost markers (position NaN)
    Occlusion: a visible marker starts a dropout with probability
    ``occlusion_probability`` per sample and stays occluded for ``occlusion_length``
    samples. Capture volume: a marker whose true position lies outside the box
    ``[volume_min, volume_max]`` is lost (the real cameras do not see it); both are counted.

Random numbers come from ``numpy.random.default_rng(seed)``, split with ``spawn`` into
independent streams for the measuring error and the occlusion: the same seed and the same
states give identical samples, and the error and occlusion of sample ``n`` depend only on
the seed and ``n`` (not on the spacing of the states).
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ssm_mocap.core.errors import NonFiniteStateError, StampOrderError
from ssm_mocap.core.params import MocapParams

NS_PER_S = 1_000_000_000

#: Marker order of every sample (rows of ``MarkerSample.positions``).
MARKER_NAMES: tuple[str, str] = ('front', 'rear')


class MarkerStatus(enum.IntEnum):
    """Why a marker of a sample has (or lacks) a position."""

    VISIBLE = 0
    OCCLUDED = 1
    OUT_OF_VOLUME = 2


@dataclass(frozen=True, eq=False)
class MarkerSample:
    """One capture frame.

    Attributes:
        n: sample index, taken at ``n / rate`` s.
        t_ns: stamp ``round(n * 1e9 / rate)`` [ns].
        positions: measured positions, shape (2, 3), rows front and rear, columns x, y, z in
            frame mocap [m]; a lost marker's row is NaN.
        truth: noise-free interpolated positions, shape (2, 3) [m], always finite.
        status: per marker, visible, occluded or out of the capture volume.
    """

    n: int
    t_ns: int
    positions: np.ndarray
    truth: np.ndarray
    status: tuple[MarkerStatus, MarkerStatus]


def sample_stamp_ns(n: int, rate: int = 240) -> int:
    """Stamp [ns] of sample ``n``: ``n * 1e9 / rate`` rounded to the nearest ns (halves up)."""
    return (n * NS_PER_S + rate // 2) // rate


def samples_up_to(t_ns: int, rate: int = 240) -> int:
    """Number of samples ``n >= 0`` with ``t_n <= t_ns`` [ns] (exact integer arithmetic)."""
    return t_ns * rate // NS_PER_S + 1


def truncated_sigma(sigma: float, limit: float) -> float:
    """Standard deviation [m] of a zero-mean Gaussian ``sigma`` [m] truncated to ``+-limit`` [m]."""
    if sigma == 0.0:
        return 0.0
    c = limit / sigma
    mass = math.erf(c / math.sqrt(2.0))
    density = math.exp(-0.5 * c * c) / math.sqrt(2.0 * math.pi)
    return sigma * math.sqrt(1.0 - 2.0 * c * density / mass)


def marker_kinematics(offsets: np.ndarray, x: float, y: float, theta: float,
                      vx: float, vy: float, omega: float) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities of body-fixed markers.

    Args:
        offsets: body-frame marker positions relative to the CG, shape (m, 3) [m].
        x, y: CG position in the course frame [m]; theta: heading [rad].
        vx, vy: CG velocity in the course frame [m/s]; omega: yaw rate [rad/s].

    Returns:
        ``(p, v)``, each shape (m, 3): course-frame positions [m] and velocities [m/s].
    """
    c, s = math.cos(theta), math.sin(theta)
    rx = c * offsets[:, 0] - s * offsets[:, 1]
    ry = s * offsets[:, 0] + c * offsets[:, 1]
    p = np.column_stack((x + rx, y + ry, offsets[:, 2]))
    v = np.column_stack((vx - omega * ry, vy + omega * rx, np.zeros(len(offsets))))
    return p, v


def hermite_weights(s: float) -> tuple[float, float, float, float]:
    """Cubic Hermite basis ``(h00, h10, h01, h11)`` at fraction ``s`` in [0, 1]."""
    s2 = s * s
    s3 = s2 * s
    return 2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2


def hermite(p0: np.ndarray, v0: np.ndarray, p1: np.ndarray, v1: np.ndarray,
            h: float, s: float) -> np.ndarray:
    """Cubic Hermite interpolant at fraction ``s`` in [0, 1] of an interval of ``h`` [s].

    ``p0, p1`` are the end positions [m], ``v0, v1`` the end velocities [m/s]. ``s = 0`` and
    ``s = 1`` return ``p0`` and ``p1`` exactly.
    """
    h00, h10, h01, h11 = hermite_weights(s)
    return h00 * p0 + (h10 * h) * v0 + h01 * p1 + (h11 * h) * v1


Flat = tuple[float, float, float, float, float, float]
"""Both markers' (x, y, z) in row order front, rear: a (2, 3) array as six floats."""


def _flat_kinematics(offsets: tuple[tuple[float, float, float], ...], x: float, y: float,
                     theta: float, vx: float, vy: float, omega: float) -> tuple[Flat, Flat]:
    """:func:`marker_kinematics` of the two markers in plain floats, the same bits.

    Each element is formed with the operations numpy applies element-wise there (no
    reordering), so ``np.array(p).reshape(2, 3)`` equals the array function's ``p``.
    """
    c, s = math.cos(theta), math.sin(theta)
    (ox0, oy0, oz0), (ox1, oy1, oz1) = offsets
    rx0, rx1 = c * ox0 - s * oy0, c * ox1 - s * oy1
    ry0, ry1 = s * ox0 + c * oy0, s * ox1 + c * oy1
    return ((x + rx0, y + ry0, oz0, x + rx1, y + ry1, oz1),
            (vx - omega * ry0, vy + omega * rx0, 0.0, vx - omega * ry1, vy + omega * rx1, 0.0))


def _flat_hermite(p0: Flat, v0: Flat, p1: Flat, v1: Flat, h: float, s: float) -> Flat:
    """:func:`hermite` of six values (the same weights, products and sums in the same order)."""
    h00, h10, h01, h11 = hermite_weights(s)
    a, b = h10 * h, h11 * h
    return tuple(h00 * q0 + a * w0 + h01 * q1 + b * w1  # type: ignore[return-value]
                 for q0, w0, q1, w1 in zip(p0, v0, p1, v1))


class _Noise:
    """Truncated Gaussian measuring error, drawn six values (2 markers x 3 axes) a sample."""

    def __init__(self, rng: np.random.Generator, sigma: float, limit: float) -> None:
        self._rng, self._sigma, self._limit = rng, sigma, limit

    def draw(self) -> np.ndarray:
        """Errors [m], shape (2, 3), each within ``+-limit``."""
        if self._sigma == 0.0:
            return np.zeros((2, 3))
        e = self._rng.standard_normal(6) * self._sigma
        bad = np.abs(e) > self._limit
        while bad.any():
            e[bad] = self._rng.standard_normal(int(bad.sum())) * self._sigma
            bad = np.abs(e) > self._limit
        return e.reshape(2, 3)


class _Occlusion:
    """Per-marker dropouts of a fixed length, started with a fixed probability per sample."""

    def __init__(self, rng: np.random.Generator, probability: float, length: int) -> None:
        self._rng, self._p, self._length = rng, probability, length
        self._left = [0, 0]

    def step(self) -> tuple[bool, bool]:
        """Whether each marker is occluded in the next sample."""
        if self._p == 0.0:
            return (False, False)
        u = self._rng.random(2)
        out = []
        for m in range(2):
            if self._left[m] == 0 and u[m] < self._p:
                self._left[m] = self._length
            out.append(self._left[m] > 0)
            if self._left[m] > 0:
                self._left[m] -= 1
        return (out[0], out[1])


class MocapEmulator:
    """Turns vehicle states (any spacing, strictly increasing stamps) into capture samples.

    Counters (read-only after each ``feed``): ``samples`` emitted, ``occluded`` and
    ``out_of_volume`` marker-samples per marker (front, rear); a marker both occluded and
    outside the volume counts as out of the volume.
    """

    def __init__(self, params: MocapParams, seed: int | None = None) -> None:
        """``seed`` overrides ``params.seed`` when given."""
        self.params = params
        self._rate = params.sample_rate
        self._offsets = np.array([[params.vehicle.l_f, 0.0, params.marker_height],
                                  [-params.vehicle.l_r, 0.0, params.marker_height]])
        self._offset_rows = tuple(tuple(map(float, row)) for row in self._offsets)
        self._lo = np.array(params.volume_min, dtype=float)
        self._hi = np.array(params.volume_max, dtype=float)
        self._box = tuple(map(float, self._lo)) + tuple(map(float, self._hi))
        noise_rng, occl_rng = np.random.default_rng(params.seed if seed is None else seed).spawn(2)
        self._noise = _Noise(noise_rng, params.noise_sigma, params.noise_limit)
        self._occlusion = _Occlusion(occl_rng, params.occlusion_probability,
                                     params.occlusion_length)
        self._prev: tuple[int, Flat, Flat] | None = None  # stamp [ns], positions, velocities
        self._next_n = 0
        self.samples = 0
        self.occluded = [0, 0]
        self.out_of_volume = [0, 0]

    @property
    def next_n(self) -> int:
        """Index of the next sample to be emitted."""
        return self._next_n

    @property
    def last_state_ns(self) -> int | None:
        """Stamp [ns] of the newest state accepted, None before the first."""
        return None if self._prev is None else self._prev[0]

    def feed(self, state_t_ns: int, x: float, y: float, theta: float,
             vx: float, vy: float, omega: float) -> list[MarkerSample]:
        """Accept one vehicle state and return the samples it completes (often none).

        Args:
            state_t_ns: state stamp [ns], strictly greater than the previous one.
            x, y: CG position in the course frame [m]; theta: heading [rad].
            vx, vy: CG velocity in the course frame [m/s]; omega: yaw rate [rad/s].

        Raises:
            NonFiniteStateError: a value is NaN or inf (state refused, nothing changes).
            StampOrderError: the stamp is negative or not newer than the previous state.
        """
        isfinite = math.isfinite
        if not (isfinite(x) and isfinite(y) and isfinite(theta) and isfinite(vx) and isfinite(vy)
                and isfinite(omega)):
            raise NonFiniteStateError(
                f'state at {state_t_ns} ns has a non-finite value (x, y, theta, vx, vy, omega) = '
                f'{(x, y, theta, vx, vy, omega)}; fix the publisher of the vehicle state')
        if state_t_ns < 0:
            raise StampOrderError(f'state stamp {state_t_ns} ns is negative')
        if self._prev is not None and state_t_ns <= self._prev[0]:
            raise StampOrderError(
                f'state stamp {state_t_ns} ns is not after the previous state at '
                f'{self._prev[0]} ns; states must arrive in order, each once')
        # marker_kinematics and hermite in plain floats (most states emit no sample)
        p1, v1 = _flat_kinematics(self._offset_rows, x, y, theta, vx, vy, omega)
        rate = self._rate
        out: list[MarkerSample] = []
        if self._prev is None:
            self._next_n = -(-state_t_ns * rate // NS_PER_S)  # first t_n at or after the state
            if self._next_n * NS_PER_S == state_t_ns * rate:
                out.append(self._emit(p1))
        else:
            t0, p0, v0 = self._prev
            h = (state_t_ns - t0) / NS_PER_S
            span = rate * (state_t_ns - t0)
            while self._next_n * NS_PER_S <= state_t_ns * rate:
                s = (self._next_n * NS_PER_S - rate * t0) / span
                out.append(self._emit(_flat_hermite(p0, v0, p1, v1, h, s)))
        self._prev = (state_t_ns, p1, v1)
        return out

    def _emit(self, flat_truth: Flat) -> MarkerSample:
        n = self._next_n
        truth = np.array(flat_truth).reshape(2, 3)
        error = self._noise.draw()
        occluded = self._occlusion.step()
        status = []
        measured = truth + error
        x0, y0, z0, x1, y1, z1 = self._box
        for m in range(2):
            tx, ty, tz = flat_truth[3 * m:3 * m + 3]  # outside [volume_min, volume_max]?
            if tx < x0 or ty < y0 or tz < z0 or tx > x1 or ty > y1 or tz > z1:
                status.append(MarkerStatus.OUT_OF_VOLUME)
                self.out_of_volume[m] += 1
            elif occluded[m]:
                status.append(MarkerStatus.OCCLUDED)
                self.occluded[m] += 1
            else:
                status.append(MarkerStatus.VISIBLE)
                continue
            measured[m] = np.nan
        self._next_n = n + 1
        self.samples += 1
        return MarkerSample(n, sample_stamp_ns(n, self._rate), measured, truth,
                            (status[0], status[1]))
