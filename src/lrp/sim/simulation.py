"""A running simulation: one world, one robot, simulated time, sensors and the trajectory.

`Simulation` owns the mutable state of a run (pose, wheel queues, time, random generator);
the world it runs in is an immutable value. Time only moves when the clock is advanced, so
the interpreter drives the world through `Simulation.clock`.
"""

from __future__ import annotations

import math
from array import array
from bisect import bisect_right
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from math import cos, floor, hypot, sin
from pathlib import Path
from typing import Any, cast

import numpy as np

from .devices import sim_bindings
from .floor import (
    _TILE_BITS,
    _TILE_MASK,
    _TILE_NODES,
    ReadingTable,
    floor_map,
    light_at,
    reading_of,
)
from .obstacles import Contact, obstacle_map
from .robot import TRAVEL_EPSILON, Drive, Wheel
from .trajectory import CHUNK, DEFAULT_MAX_SAMPLES, Sample, Trajectory
from .world import Pose, World
from .worldfile import load_world

#: Distance (mm) within which the body counts as touching an obstacle.
CONTACT_TOLERANCE = 0.5

@dataclass(frozen=True, slots=True)
class SensorNoise:
    """Gaussian sensor noise (standard deviations); drawn from the simulation's seeded generator."""

    light: float = 3.0  # counts
    range: float = 2.0  # mm


@dataclass(frozen=True, slots=True)
class Observation:
    """A snapshot of the simulation for UIs and bridges; sensor values are noise-free.

    `left_queue` and `right_queue` are the signed travel (mm) still queued per wheel.
    """

    time_ms: float
    x: float
    y: float
    theta: float
    left_queue: tuple[float, ...]
    right_queue: tuple[float, ...]
    light: int
    bumper: bool
    range_mm: float
    moving: bool
    label: str | None

    def to_dict(self) -> dict[str, Any]:
        """A JSON-serialisable dict of the same fields (queues as lists)."""
        return {
            "time_ms": self.time_ms,
            "x": self.x,
            "y": self.y,
            "theta": self.theta,
            "left_queue": list(self.left_queue),
            "right_queue": list(self.right_queue),
            "light": self.light,
            "bumper": self.bumper,
            "range_mm": self.range_mm,
            "moving": self.moving,
            "label": self.label,
        }


class SimClock:
    """The simulation's clock, in milliseconds of simulated time; give it to the interpreter.

    `sleep(ms)` and `advance(ms)` both move the world forward (in fixed physics substeps), so
    a blocking ``lrp.sleep(2)`` in a block lets queued motor commands run for 2 s: both are
    the simulation's own `Simulation.advance`, bound when the clock is made.
    """

    __slots__ = ("advance", "sleep", "now")

    #: Advance the world by `ms` milliseconds.
    advance: Callable[[float], None]
    #: Advance the world by `ms` milliseconds (the same as `advance`).
    sleep: Callable[[float], None]
    #: Simulated time since the start, ms. The interpreter asks several times a step, so it
    #: is no Python method: it reads the simulation's time cell (`Simulation._now`, which
    #: `advance` keeps) through C calls only (``partial(cell.__getitem__, 0)``: the list's
    #: own subscript, one C layer fewer than ``partial(getitem, cell, 0)``).
    now: Callable[[], float]

    def __init__(self, simulation: Simulation):
        self.advance = self.sleep = simulation.advance
        self.now = cast("Callable[[], float]", partial(simulation._now.__getitem__, 0))


class Simulation:
    """One simulated robot in one world.

    `world` is a `World`, a built-in world name or a TOML path. `dt_ms` is the physics
    substep (substeps are aligned to multiples of it, so how the caller splits time does not
    matter); a trajectory sample is recorded at the end of each (about 125 bytes: 44 MB an
    hour at 10 ms), and at most `trajectory_max_samples` are kept, by thinning the whole
    run evenly (None keeps every one; see `lrp.sim.trajectory`); `trajectory_limit` keeps
    only that many of the latest instead. `noise` turns on sensor noise, drawn from a
    generator seeded with `seed`. Not thread-safe: use it from the thread that runs the
    interpreter and hand snapshots (`observe`) to others.
    """

    #: Move the world forward by `ms` milliseconds of simulated time (in physics substeps;
    #: ValueError for a negative or NaN `ms`). Called after every interpretation step, so it
    #: is a closure over the state that changes every step (see `_core`), not a method.
    advance: Callable[[float], None]
    #: Queue a signed wheel travel in mm (what ``leftmotor.forward(d)`` does): the drive's own
    #: `Drive.queue`, bound per simulation, since the motors call it every step.
    queue_travel: Callable[[Wheel, float], None]
    #: A function that queues one travel (mm, a float) on each of the given wheels at once
    #: (what the motor devices call): the drive's own `Drive.travel_queue`.
    travel_queue: Callable[[tuple[Wheel, ...]], Callable[[float], None]]
    #: A motor's ``forward`` and ``backward`` for the given wheels (the device's name for
    #: errors): the drive's own `Drive.commands`, for the simulation's `SimMotor`s.
    motor_commands: Callable[[tuple[Wheel, ...], str], tuple[Callable[[float], None],
                                                             Callable[[float], None]]]
    #: The light sensor's reading, 0..255, with noise if it is on (see `_core`).
    read_light: Callable[[], int]
    #: The light sensor's reading without noise (what `observe` shows; `read_light` when the
    #: light has no noise).
    _light_noise_free: Callable[[], int]
    #: Whether the front bumper touches an obstacle. A program asks twice a step, so it is no
    #: Python method: it reads the bumper's cell (`_pressed`) through C calls only
    #: (``partial(cell.__getitem__, 0)``, as `SimClock.now`); whatever moves the robot or
    #: its contact refreshes the cell (`_refresh_bumper`).
    read_bumper: Callable[[], bool]

    def __init__(
        self,
        world: World | str | Path = "line",
        *,
        seed: int = 0,
        noise: SensorNoise | None = None,
        dt_ms: float = 10.0,
        trajectory_limit: int | None = None,
        trajectory_max_samples: int | None = DEFAULT_MAX_SAMPLES,
    ):
        if not dt_ms > 0:
            raise ValueError(f"dt_ms must be positive, got {dt_ms!r}")
        self.world = world if isinstance(world, World) else load_world(world)
        self.spec = self.world.robot
        self.dt_ms = float(dt_ms)
        self._noise = noise
        self._now = [0.0]  # the simulated time, ms, for `SimClock.now` (`advance` keeps it)
        self._light_offset = self.spec.light_offset
        self._floor = floor_map(self.world, self.spec.light_radius)
        self._obstacles = obstacle_map(self.world)
        self._drive = drive = Drive(self.spec)
        self.queue_travel = drive.queue
        self.travel_queue = drive.travel_queue
        self.motor_commands = drive.commands
        self._rng = np.random.default_rng(seed)
        self._trajectory = Trajectory(Sample(0.0, *self.world.start), limit=trajectory_limit,
                                      max_samples=trajectory_max_samples, measure=False)
        self._bumper_version = self._range_version = -1.0  # the pose version `_pressed` is for
        self._range = 0.0
        self._stalled: tuple[float, float, float, float] | None = None
        self._label: str | None = None
        self._pressed = [False]  # what `read_bumper` returns (`_refresh_bumper` keeps it)
        self.read_bumper = cast("Callable[[], bool]", partial(self._pressed.__getitem__, 0))
        self._core()  # `advance`, `read_light` and the state they share
        self.clock = SimClock(self)
        x, y, _ = self.world.start
        self._contact = Contact(x, y, *self._obstacles.nearest(x, y))
        self._note_contact(self._contact)
        self._refresh_bumper()

    def _core(self) -> None:
        """Make `advance` and `read_light`: closures over the state that changes every step,
        the pose, the free travel, the heading's cos and sin, the time, the pose's version
        and the distance travelled (cells they share, read and written without an attribute
        lookup; the rest of the simulation reaches them through the accessors made here
        too)."""
        drive = self._drive
        # The wheel queues and the drive's constants, which `advance` runs.
        left, right = drive.left, drive.right
        speed, longest_piece, wheel_base = drive.speed, drive.longest_piece, drive.wheel_base
        dt = self.dt_ms
        now = self._now
        pressed = self._pressed
        # What every substep calls, bound once.
        take_sample, settle = self._trajectory.take, self._trajectory.settle
        latest_sample = self._trajectory.latest
        constrain, refresh_bumper = self._constrain, self._refresh_bumper
        # The pose, as plain floats (`pose` makes the `Pose`): it changes every substep.
        x, y, theta = self.world.start
        time = 0.0
        # Substeps done, as a float: the next one ends at (tick + 1.0) * dt, the same float
        # as with an int count (exact below 2**53), without an int-float product.
        tick = 0.0
        settle_at = float(CHUNK)  # the substep count at which the waiting samples settle
        # How far (mm) the axle centre may still move before an obstacle could be touched
        # (conservative advancement): a piece of motion that moves it less needs no geometry.
        # Set whenever the obstacles are looked at (`_note_contact`); 0 means "look at once".
        free = 0.0
        # A heading and its cos and sin, kept from the piece before while the heading stays
        # (driving straight) or is where the last arc ended: the same values, computed once.
        heading = cos_heading = sin_heading = math.nan
        # Bumped whenever the pose or the contact changes; keys the sensor caches. A float
        # (exact up to 2**53), as `tick`: adding 1.0 to it is CPython's inline float add,
        # where an int past 256 is a new int object from the general add every substep.
        version = 0.0
        # The distance travelled: hypot(x - x0, y - y0) from each sample to the next, added
        # in order (what `Trajectory` sums, whatever it keeps), summed here as samples are
        # taken. `walked` is that step since the last sample when it is known already: 0.0
        # while the centre has not moved, the piece's `moved` after one free piece (the
        # same hypot of the same differences), -1.0 when it must be worked out (from the
        # trajectory's latest sample, which is asked for only then).
        distance = walked = 0.0

        def advance(ms: float) -> None:
            """Move the world forward by `ms` milliseconds of simulated time."""
            nonlocal x, y, theta, time, tick, settle_at, free, heading, cos_heading, sin_heading
            nonlocal version, distance, walked
            if not ms >= 0.0:
                raise ValueError(f"cannot advance time by {ms!r} ms")
            # Called after every interpretation step, usually for one whole substep with a
            # command a wheel that it finishes: one pass of each loop below, no call per
            # substep or piece, no object made but the sample. (Float comparisons stand
            # alone, against float constants, each before a jump: CPython 3.11 specialises
            # only those; a chained, stored or int-mixed comparison takes the generic path.)
            target = time + ms
            while True:  # substeps: each ends on a multiple of `dt`, or at `target` within one
                ticked = tick + 1.0  # (the count once this substep is done)
                boundary = ticked * dt
                if boundary > target + 1e-9:  # the rest of `ms` ends inside this substep
                    inside = True
                    duration = target - time
                else:
                    inside = False
                    duration = boundary - time
                while True:
                    # Pieces: each ends where a wheel's command does, or after
                    # `longest_piece` (`MAX_PIECE_MM` of travel), so each has constant wheel
                    # speeds. (The tests jump a short way, to a `break`: CPython 3.11
                    # specialises a float comparison only before a jump of one byte's reach.)
                    if not duration > 0.0:
                        break
                    piece = longest_piece
                    if duration < piece:
                        piece = duration
                    # Each wheel with a command takes `travel` off its head command: the
                    # branches are the wheels that drive, each queue tested once a piece.
                    # (Magnitudes without abs(): the builtin call costs more.)
                    if left:
                        head_left = left[0]
                        size_left = head_left if head_left >= 0.0 else -head_left
                        reach = size_left / speed
                        if reach < piece:
                            piece = reach
                        if right:  # both wheels
                            head_right = right[0]
                            size_right = head_right if head_right >= 0.0 else -head_right
                            reach = size_right / speed
                            if reach < piece:
                                piece = reach
                            travel = speed * piece
                            done = travel + TRAVEL_EPSILON
                            if size_right <= done:
                                right.popleft()
                                dr = head_right
                            else:  # copysign(travel, head): heads are never zero
                                dr = travel if head_right > 0.0 else -travel
                                right[0] = head_right - dr
                        else:
                            travel = speed * piece
                            done = travel + TRAVEL_EPSILON
                            dr = 0.0
                        if size_left <= done:
                            left.popleft()
                            dl = head_left
                        else:
                            dl = travel if head_left > 0.0 else -travel
                            left[0] = head_left - dl
                    elif right:
                        head_right = right[0]
                        size_right = head_right if head_right >= 0.0 else -head_right
                        reach = size_right / speed
                        if reach < piece:
                            piece = reach
                        travel = speed * piece
                        done = travel + TRAVEL_EPSILON
                        dl = 0.0
                        if size_right <= done:
                            right.popleft()
                            dr = head_right
                        else:
                            dr = travel if head_right > 0.0 else -travel
                            right[0] = head_right - dr
                    else:  # no command left: the rest of the substep stands still
                        break
                    # the piece's arc (`robot.arc_xy`, written out)
                    if theta != heading:
                        heading, cos_heading, sin_heading = theta, cos(theta), sin(theta)
                    if dl == dr:  # straight: no turn, and (dl + dr) / 2 is dl exactly
                        moved_x = x + dl * cos_heading
                        moved_y = y + dl * sin_heading
                        moved_theta = theta
                    else:
                        turn = (dr - dl) / wheel_base
                        forward = (dl + dr) / 2
                        if turn > -1e-12 and turn < 1e-12:
                            moved_x = x + forward * cos_heading
                            moved_y = y + forward * sin_heading
                            moved_theta = theta
                        else:
                            radius = forward / turn
                            moved_theta = turned = theta + turn
                            cos_turned, sin_turned = cos(turned), sin(turned)
                            moved_x = x + radius * (sin_turned - sin_heading)
                            moved_y = y - radius * (cos_turned - cos_heading)
                            heading, cos_heading, sin_heading = turned, cos_turned, sin_turned
                    moved = hypot(moved_x - x, moved_y - y)
                    if moved < free:  # cannot have reached an obstacle: no geometry
                        free -= moved
                        x, y, theta = moved_x, moved_y, moved_theta
                        version += 1.0  # (a piece always moves: travel is never zero)
                        # the step since the sample is this piece's if it is the first that
                        # moved the centre (a `moved` of 0.0 left it exactly where it was)
                        walked = moved if walked == 0.0 else -1.0
                    else:  # (the contact, looked at, bumps the version and sets `free`)
                        old = (x, y, theta)
                        x, y, theta = constrain(x, y, moved_x, moved_y, moved_theta)
                        if (x, y, theta) != old:
                            version += 1.0
                        walked = -1.0
                    duration -= piece
                if inside:
                    time = target
                    break
                time = boundary
                tick = ticked
                if walked != 0.0:  # (the centre did not move: the step is 0.0, the sum stays)
                    if walked < 0.0:
                        _, sample_x, sample_y, _, _ = latest_sample()
                        walked = hypot(x - sample_x, y - sample_y)
                    distance += walked
                    walked = 0.0
                take_sample((boundary, x, y, theta))  # (labelled by `Trajectory.relabel`)
                if tick == settle_at:
                    settle()
                    settle_at += CHUNK
                if boundary == target:  # the usual case: whole substeps
                    break
            now[0] = time
            if free > 0.0:  # not touching anything: the bumper is free (`_refresh_bumper`)
                if pressed[0]:
                    pressed[0] = False
            else:
                refresh_bumper()

        def state() -> tuple[float, float, float, float, float]:
            """The shared state: x, y, theta, free travel, pose version."""
            return (x, y, theta, free, version)

        def place(new_x: float, new_y: float, new_theta: float) -> None:
            nonlocal x, y, theta, version, walked
            x, y, theta = new_x, new_y, new_theta
            version += 1.0
            walked = -1.0  # (the step to the next sample includes the jump)

        def contacted(new_free: float) -> None:
            nonlocal free, version
            free = new_free
            version += 1.0

        def travelled() -> float:
            return distance

        # `read_light`: a closure over its cache and constants and the state it shares with
        # `advance`, since a program reads the light every step. It reads the floor under the
        # light spot at the current pose, noise-free, once per pose (the pose's version keys
        # it), with the spot's offset from the axle kept while the heading stays, as it does
        # driving straight, and taken from `advance`'s cos and sin of the heading when it
        # turned; noise, when the light has any, is added by a wrapper
        # (`read_noisy`), made only then: a noise-free run reads with no test for it, and
        # `observe` reads the noise-free closure itself.
        #
        # It is the floor map's reader (`FloorMap.reader`: the same cell lookup, kept cell
        # and interpolation, so the same edge distance) but for the last step: rather than
        # the coverage formula and rounding, the edge distance is turned into the reading by
        # the stroke width's table (`reading_table`: a bucket, and a bisect only where a
        # step falls in it), the same reading but within about 1e-13 mm of a step, where
        # the formula's own rounding wobbles (see `reading_steps`). A cell whose four
        # corners hold one width keeps that width's table; noisy readings are the formula's.
        offset = self._light_offset
        floor_map_ = self._floor
        scale = floor_map_.scale
        tiles_get, stride, last_column, last_row = floor_map_.cell_lookup()
        cell_tables = floor_map_.cell_tables()
        tables = floor_map_.reading_tables()
        white, radius = floor_map_.white, floor_map_.spot_radius
        contrast = floor_map_.dark - white
        white_reading = reading_of(white)
        seen = -1.0  # the pose version `reading` is for (none yet)
        reading = 0
        spot_theta = math.nan  # the heading `spot_dx`, `spot_dy` are for (none yet)
        spot_dx = spot_dy = 0.0
        # The spot's edge distance and width at `seen` (the width only below `radius`), for
        # the noise.
        spot_edge = spot_width = 0.0
        # The last cell read (a `Cell`: its corner as floats, its four edge distances, its
        # tile's widths and its corner's index in them), and its table when its four corners
        # hold one width (else None: the nearest node's).
        cell_u = cell_v = math.inf  # (none yet: u - inf is never in [0, 1))
        e00 = e01 = e10 = e11 = 0.0
        widths = array("d")
        corner = 0
        cell_table: ReadingTable | None = None

        def read_clean() -> int:
            """The light sensor's reading, 0..255, noise-free."""
            nonlocal seen, reading, spot_theta, spot_dx, spot_dy, spot_edge, spot_width
            nonlocal cell_u, cell_v, e00, e01, e10, e11, widths, corner, cell_table
            if version == seen:  # (this pose's reading: a short jump, see `advance`)
                return reading
            seen = version
            if theta != spot_theta:
                spot_theta = theta
                if theta == heading:  # the same values as cos(), sin()
                    spot_dx = offset * cos_heading
                    spot_dy = offset * sin_heading
                else:
                    spot_dx, spot_dy = offset * cos(theta), offset * sin(theta)
            # the floor map's `brightness` at the spot's centre, as far as the edge
            u = (x + spot_dx) * scale  # (x / resolution: a power of two)
            v = (y + spot_dy) * scale
            fu = u - cell_u  # (exact inside the cell: u - column)
            fv = v - cell_v
            if fu >= 0.0 and fu < 1.0 and fv >= 0.0 and fv < 1.0:  # the last cell again
                gu = 1.0 - fu
                edge = (e00 * gu + e01 * fu) * (1.0 - fv) + (e10 * gu + e11 * fu) * fv
            else:  # the floor map's cell lookup (`FloorMap.cell_finder`, written out)
                tile = None
                if u >= 0.0 and u < last_column and v >= 0.0 and v < last_row:
                    column = floor(u)
                    row = floor(v)
                    tile = tiles_get((row >> _TILE_BITS) * stride + (column >> _TILE_BITS))
                if tile is None:
                    edge = radius  # white
                else:
                    edges, widths, codes = tile
                    corner = (row & _TILE_MASK) * _TILE_NODES + (column & _TILE_MASK)
                    above = corner + _TILE_NODES
                    cell_u = float(column)  # (cheaper than column + 0.0: an int's
                    cell_v = float(row)  # add of a float is the generic add's last try)
                    e00 = edges[corner]
                    e01 = edges[corner + 1]
                    e10 = edges[above]
                    e11 = edges[above + 1]
                    # the width's table if the four corners hold one width, else None
                    cell_table = cell_tables[codes[corner]]
                    fu = u - cell_u
                    fv = v - cell_v
                    gu = 1.0 - fu
                    edge = ((e00 * gu + e01 * fu) * (1.0 - fv)
                            + (e10 * gu + e11 * fu) * fv)
            spot_edge = edge
            if edge >= radius:
                reading = white_reading
            else:
                table = cell_table
                if table is None:  # the width at the nearest node (`FloorMap.reader`)
                    node = corner
                    if fv > 0.5:
                        node += _TILE_NODES
                    if fu > 0.5:
                        node += 1
                    table = tables[widths[node]]
                low, per_mm, direct, search, spot_width = table
                if edge >= low:
                    bucket = floor((edge - low) * per_mm)
                    reading = direct[bucket]
                    if reading < 0:  # a step of the reading falls in this bucket
                        firsts, breaks, readings = search
                        reading = readings[bisect_right(breaks, edge, firsts[bucket],
                                                        firsts[bucket + 1])]
                else:
                    reading = reading_of(light_at(edge, spot_width, white, contrast,
                                                  radius))
            return reading

        self._light_noise_free = read_clean
        noise = self._noise
        if noise is None or not noise.light > 0.0:
            self.read_light = read_clean
        else:
            deviation, normal = noise.light, self._rng.normal

            def read_noisy() -> int:
                """The light sensor's reading, 0..255, with noise."""
                read_clean()  # (sets the spot's edge distance and width)
                value = white if spot_edge >= radius else light_at(
                    spot_edge, spot_width, white, contrast, radius)
                return reading_of(value + normal(0.0, deviation))

            self.read_light = read_noisy

        self.advance = advance
        self._state = state
        self._place = place
        self._contacted = contacted
        self._travelled = travelled

    @property
    def noise(self) -> SensorNoise | None:
        """The sensor noise, or None: fixed when the simulation is made (its sensors' reads
        are made for it then)."""
        return self._noise

    # -- time ---------------------------------------------------------------------------

    @property
    def time_ms(self) -> float:
        """Simulated time since the start, ms."""
        return self._now[0]

    def _constrain(self, old_x: float, old_y: float, x: float, y: float,
                   theta: float) -> tuple[float, float, float]:
        """Keep the body disc out of obstacles: slide along what it touches, never through.

        `advance` asks only when a piece may reach an obstacle (it used up the free travel).
        """
        attempt = (old_x, old_y, x, y)
        if attempt == self._stalled:  # still pushing the same way: same answer, no geometry
            return (old_x, old_y, theta)
        contact = self._obstacles.push_out(x, y, self.spec.body_radius)
        if contact is None:  # wedged: keep the old position, still turn
            contact = Contact(old_x, old_y, *self._obstacles.nearest(old_x, old_y))
        elif math.hypot(contact.x - old_x, contact.y - old_y) < 1e-9:
            contact = contact._replace(x=old_x, y=old_y)
        self._note_contact(contact)
        # Remembered only while touching (no free travel): then `advance` keeps asking, and
        # the same push gets the same answer. With free travel left, asking again would give
        # the same answer too, and a free move in between could not reset it.
        stuck = (contact.x, contact.y) == (old_x, old_y) and self._state()[3] <= 0
        self._stalled = attempt if stuck else None
        return (contact.x, contact.y, theta)

    def _note_contact(self, contact: Contact) -> None:
        """Remember the nearest obstacle of the pose being taken, for the bumper and for
        skipping geometry until the robot has moved far enough to possibly touch something."""
        self._contact = contact
        self._contacted(contact.distance - self.spec.body_radius - CONTACT_TOLERANCE)

    # -- devices ------------------------------------------------------------------------

    def bindings(self) -> dict[str, Any]:
        """The device objects for LRP blocks: motors, leftmotor, rightmotor, light, bumper, range,
        robot (fresh objects, all bound to this simulation; the motors queue through
        `motor_commands`)."""
        return sim_bindings(self)

    @property
    def pose(self) -> Pose:
        """The robot's current pose."""
        x, y, theta, _, _ = self._state()
        return Pose(x, y, theta)

    def place(self, pose: Pose) -> bool:
        """Move the robot to `pose` at once (another robot pushed it), kept out of obstacles;
        False (and no move) if it would not fit there."""
        contact = self._obstacles.push_out(pose.x, pose.y, self.spec.body_radius)
        if contact is None:
            return False
        self._place(contact.x, contact.y, pose.theta)
        self._stalled = None
        self._note_contact(contact)
        self._refresh_bumper()
        return True

    def clearance(self) -> float:
        """Distance (mm) from the body's rim to the nearest obstacle, at the current pose."""
        x, y, _, _, _ = self._state()
        return self._obstacles.nearest(x, y)[2] - self.spec.body_radius

    def stop_wheel(self, wheel: Wheel | None = None) -> None:
        """Drop the travel queued on one wheel, or on both."""
        self._drive.clear(wheel)

    def _refresh_bumper(self) -> None:
        """Set `read_bumper`'s cell for the current pose and contact: called by whatever
        changes them (`advance`, `place`), so a read is only a look at the cell."""
        _, _, _, free, version = self._state()
        if free > 0:  # not touching anything (see `_bumper_value`): the usual case
            self._pressed[0] = False
        elif self._bumper_version != version:  # (else the cell holds this pose's value:
            self._pressed[0] = self._bumper_value()  # at one version the free travel is
            self._bumper_version = version  # one value, so nothing set it False since)

    def read_range(self) -> float:
        """Distance (mm) from the front of the body to the nearest obstacle ahead, capped."""
        distance = self._range_value_cached()
        if self.noise is not None and self.noise.range > 0:
            noisy = distance + self._rng.normal(0.0, self.noise.range)
            distance = min(self.spec.range_max, max(0.0, noisy))
        return distance

    def _bumper_value(self) -> bool:
        x, y, theta, free, _ = self._state()
        if free > 0:
            return False
        # With no free travel left, the last contact check was made at the current pose.
        contact = self._contact
        bearing = math.atan2(contact.py - y, contact.px - x) - theta
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        return abs(bearing) <= self.spec.bumper_half_angle

    def _range_value(self) -> float:
        x, y, theta, _, _ = self._state()
        radius = self.spec.body_radius
        front_x, front_y = x + radius * math.cos(theta), y + radius * math.sin(theta)
        return self._obstacles.ray(front_x, front_y, theta, self.spec.range_max)

    # -- observation --------------------------------------------------------------------

    def set_label(self, label: str | None) -> None:
        """Label the trajectory samples recorded from now on (e.g. the active state's name)."""
        self._label = label
        self._trajectory.relabel(label)

    def trajectory(self) -> tuple[Sample, ...]:
        """The samples so far: the start, then one at the end of every physics substep, or
        of every 2nd, 4th, ... once `trajectory_max_samples` were taken (the latest sample
        always ends it); only the latest `trajectory_limit`, if that was set."""
        return self._trajectory.samples()

    @property
    def distance_mm(self) -> float:
        """How far the robot's centre has travelled, whatever the trajectory keeps: the
        straight lines between consecutive samples, added in order (as `Trajectory` adds
        them), summed as they are taken."""
        return self._travelled()

    def observe(self) -> Observation:
        """A snapshot of time, pose, queues and noise-free sensor readings.

        Observing never changes the run: it draws no noise, so a UI polling it cannot make a
        seeded run diverge.
        """
        x, y, theta, _, _ = self._state()
        return Observation(
            time_ms=self._now[0],
            x=x,
            y=y,
            theta=theta,
            left_queue=self._drive.pending(Wheel.LEFT),
            right_queue=self._drive.pending(Wheel.RIGHT),
            light=self._light_noise_free(),
            bumper=self.read_bumper(),
            range_mm=self._range_value_cached(),
            moving=self._drive.busy,
            label=self._label,
        )

    def _range_value_cached(self) -> float:
        version = self._state()[4]
        if self._range_version != version:
            self._range = self._range_value()
            self._range_version = version
        return self._range
