"""Rerun recordings of ``WaterRunner-v0`` episodes, to ``.rrd`` files or live to a viewer.

An :class:`EpisodeRecorder` collects one robot's rows — its render state
(``Batch.render_state``), observation, reward and info after the reset and after every step —
and sends them to a Rerun recording *columnar* (``send_columns``, one call per entity for all
the rows buffered), once at the end of the episode or, for a live viewer, every
``flush_every`` rows. Nothing is sent row by row, and recording only reads the env: an episode
is the same with and without it.

One stream (:func:`open_stream`: its sinks and the blueprint are set up once) takes any number
of episodes, one after the other, into one recording: the styles (colours, radii, series names)
are sent once per stream, static; everything that belongs to an episode (terrain, body, …) is
logged on its timelines. Every row is on three timelines: the stream's ``step`` (sequence) and
``sim_time`` (duration, s), on which the stream's episodes follow one another (the first starts
at 0, each next one a control step after the end of the one before), and the episode's own
timeline, named after it (``episode``, by default ``episode-0000``, ``episode-0001``, … in the
stream's order): its simulated time since its reset. Picking an episode's timeline in the
viewer's time panel shows that episode alone; ``sim_time`` shows them all in turn.

What is logged (world frame: x forward, y left, z up, the surface at z = 0):

============================  ===============================================================
entity                        content
============================  ===============================================================
``world/terrain``             ground strips (brown), water areas (blue), a line across every 0.5 m
``world/robot``               the body pose (``Transform3D``: COM position, quaternion)
``world/robot/body``          the body box, the tail rod and the tail's pad, in the body frame
``world/robot/legs``          per leg the crank O2–A, the rocker O4–B, the coupler B–A–P
``world/robot/pads``          per leg the deflected pad P–Q–T (cyan while in the water)
``world/forces/contact``      ground forces (yellow), one arrow per leg / tail / body at its point
``world/forces/water``        water forces (white), likewise
``world/com_trail``           the COM's path since the last multiple of ``TRAIL_BLOCK`` rows
``world/com_trail/past``      the COM's path up to there (sent at those rows only)
``plots/height``              COM height (m)
``plots/forward_speed``       mean forward speed over the step (m/s)
``plots/command``             commanded frequency (Hz) and phase offsets of FR, HL, HR (rad)
``plots/pad_theta``           pad deflection θ_t per leg (rad)
``plots/reward``              the reward's terms and their sum
``plots/power``               mean electrical power drawn by the four motors (W)
============================  ===============================================================

:func:`default_blueprint` puts the 3-D view, following the robot, beside the time-series
panels; these show the last seconds up to the time cursor, their legends in the empty part
after it.

Needs the ``viz`` extra (``rerun-sdk``).
"""

from __future__ import annotations

import functools
import math
import operator
import weakref
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import rerun as rr
import rerun.blueprint as rrb
from gymnasium.vector import AutoresetMode
from rerun.components import LineStrip3DBatch

from waterrunner import _core
from waterrunner.viz.side_view import rotation_matrix

__all__ = [
    "APPLICATION_ID",
    "EpisodeRecorder",
    "EpisodeSummary",
    "default_blueprint",
    "open_stream",
    "record_episode",
    "record_vector_episode",
]

#: The Rerun application id of every recording made here.
APPLICATION_ID = "waterrunner"
#: The stream's timelines, on which its episodes follow one another.
STREAM_TIMELINES = ("step", "sim_time")
_RESERVED_TIMELINES = (*STREAM_TIMELINES, "log_time", "log_tick")

LEGS = ("FL", "FR", "HL", "HR")
LEG_COLORS = np.array([[230, 80, 60], [240, 170, 40], [60, 120, 220], [60, 180, 120]], np.uint8)
PAD_DRY = np.array([235, 120, 40], np.uint8)
PAD_WET = np.array([30, 200, 200], np.uint8)
GROUND_COLOR = (139, 101, 62, 255)
WATER_COLOR = (64, 132, 204, 170)
#: Water forces: white, the brightest on the water's blue and unlike every part of the robot;
#: ground forces: yellow, bright on the brown ground.
CONTACT_COLOR = (255, 220, 0)
WATER_FORCE_COLOR = (250, 250, 250)
FORCE_RADIUS = 0.005
TRAIL_COLOR = (250, 0, 200)
SERIES_COLORS = {
    "plots/command": [(240, 240, 240), (240, 170, 40), (60, 120, 220), (60, 180, 120)],
    "plots/pad_theta": LEG_COLORS.tolist(),
    "plots/reward": [
        (230, 80, 60),
        (240, 170, 40),
        (60, 120, 220),
        (150, 150, 150),
        (240, 240, 240),
    ],
}
SERIES_NAMES = {
    "plots/height": ["height"],
    "plots/forward_speed": ["forward speed"],
    "plots/command": ["Hz", "Δφ FR", "Δφ HL", "Δφ HR"],
    "plots/pad_theta": list(LEGS),
    "plots/reward": ["forward", "energy", "attitude", "alive", "total"],
    "plots/power": ["power"],
}
#: The COM trail, at full resolution, is two strips: ``world/com_trail/past`` from the reset to
#: the last row whose index is a multiple of ``TRAIL_BLOCK`` (sent only at those rows) and
#: ``world/com_trail`` from there to the current row (sent every row, at most ``TRAIL_BLOCK``
#: points). A 400-step episode sends 9,000 points of trail, half of what one strip per row
#: thinned to 33–65 points sent.
TRAIL_BLOCK = 32
#: Room drawn around the stretch the robot has covered, in x and y (m). The terrain depends on
#: x only; it is drawn where the robot went (and over the whole track when the track ends),
#: and redrawn when the robot nears its edge.
TRACK_MARGIN = 1.0

_OBS = dict(_core.OBS_INDEX)
_REWARD_TERMS = ("reward_forward", "reward_energy", "reward_attitude", "reward_alive")
#: The info entries kept per row, after its step, reward and distance.
_INFO_VALUES = (*_REWARD_TERMS, "forward_speed", "power")
_info_values = operator.itemgetter(*_INFO_VALUES)
_VALUES_AT = 3
#: Where the time sits in a render record.
_T = _core.RENDER_FIELDS["t"][0]


def _body_points() -> tuple[slice, np.ndarray, np.ndarray]:
    """Where a render record holds the points drawn in the body frame — per leg O2, A, B, O4,
    the foot P (4 each), then the pads' 3 points (12), one after the other — and which of them
    make the legs' strips O2-A-P-A-B-O4 (crank, coupler out to the foot and back, coupler,
    rocker: every link of the four-bar in one strip per leg, half the strips of two) and the
    pads' P-Q-T, leg by leg."""
    names = ("o2", "a", "b", "o4", "foot", "pad")
    fields = [_core.RENDER_FIELDS[k] for k in names]
    shapes = [tuple(shape) for _, _, shape in fields]
    adjacent = all(b[0] == a[1] for a, b in zip(fields, fields[1:], strict=False))
    if not adjacent or shapes != [(4, 3)] * 5 + [(4, 3, 3)]:
        raise RuntimeError(f"the render record no longer holds {names} one after the other")
    start, stop = fields[0][0], fields[-1][1]
    leg = np.arange(4)
    o2, a, b, o4, foot = (4 * i + leg for i in range(5))
    legs = np.stack([o2, a, foot, a, b, o4], axis=1).ravel()  # (leg, point)
    pads = 20 + np.arange(12)
    return slice(start, stop), legs, pads


_BODY_SLICE, _LEG_POINTS, _PAD_POINTS = _body_points()


def _fields(records: np.ndarray) -> dict[str, np.ndarray]:
    """Render records stacked ``(n, len)`` → each field as an ``(n, *shape)`` array (views)."""
    n = records.shape[0]
    return {
        name: records[:, start:stop].reshape(n, *shape)
        for name, (start, stop, shape) in _core.RENDER_FIELDS.items()
    }


#: The time-series views: title, origin; a legend only where there are several series.
PLOTS = (
    ("height (m)", "plots/height", False),
    ("speed (m/s)", "plots/forward_speed", False),
    ("command", "plots/command", True),
    ("pad θ_t (rad)", "plots/pad_theta", True),
    ("reward", "plots/reward", True),
    ("power (W)", "plots/power", False),
)
#: The plots show the last ``PLOT_HISTORY_S`` seconds before the time cursor and the
#: ``PLOT_AHEAD_S`` after it, where they draw nothing (on ``sim_time`` the data shown ends at
#: the cursor; on an episode's timeline, whose name the blueprint cannot know, only while the
#: cursor is on the last row, as when following): the legends sit there, in the top right
#: corner, over no data. 4 s in all keep a tick label per second at a 1200-pixel window.
PLOT_HISTORY_S = 2.5
PLOT_AHEAD_S = 1.5
LEGEND_CORNER = rrb.Corner2D.RightTop


def default_blueprint() -> rrb.Blueprint:
    """The 3-D view (following the robot) beside the time series, the time panel below."""
    eye = rrb.EyeControls3D(
        kind=rrb.Eye3DKind.Orbital,
        position=(-0.3, -0.7, 0.32),
        look_target=(0.05, 0.0, 0.05),
        eye_up=(0.0, 0.0, 1.0),
        tracking_entity="world/follow",
    )
    cursor = rrb.TimeRangeBoundary.cursor_relative
    axis = rrb.TimeAxis(
        link="Independent",
        view_range=rrb.TimeRange(
            start=cursor(seconds=-PLOT_HISTORY_S), end=cursor(seconds=PLOT_AHEAD_S)
        ),
    )
    up_to_cursor = rrb.VisibleTimeRanges(
        timeline="sim_time", start=rrb.TimeRangeBoundary.infinite(), end=cursor()
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Spatial3DView(name="robot", origin="world", eye_controls=eye),
            rrb.Grid(
                *(
                    rrb.TimeSeriesView(
                        name=name,
                        origin=origin,
                        axis_x=axis,
                        time_ranges=up_to_cursor,
                        plot_legend=rrb.PlotLegend(corner=LEGEND_CORNER, visible=legend),
                    )
                    for name, origin, legend in PLOTS
                ),
                grid_columns=2,
            ),
            column_shares=[1, 1],
        ),
        rrb.TimePanel(timeline="sim_time", state="collapsed"),
        collapse_panels=True,
    )


def open_stream(
    path: str | Path | None = None,
    *,
    spawn: bool = False,
    connect: str | None = None,
    recording_id: str | None = None,
    name: str | None = None,
    blueprint: rrb.Blueprint | None = None,
) -> rr.RecordingStream:
    """A recording stream writing to ``path`` (``.rrd``), a viewer spawned here (``spawn``,
    needs a display) and/or a running viewer at the gRPC url ``connect`` (e.g.
    ``"rerun+http://127.0.0.1:9876/proxy"``), any combination. With none of them the stream
    keeps the data in memory, in ``stream.memory`` (a ``rerun.MemoryRecording``).
    ``blueprint`` defaults to :func:`default_blueprint`. The sinks and the blueprint are set
    up here, once: record any number of episodes into the stream, one after the other
    (:func:`record_episode`, :class:`EpisodeRecorder`), then ``stream.disconnect()``, which
    finishes the file."""
    stream = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
    blueprint = default_blueprint() if blueprint is None else blueprint
    sinks: list[Any] = []
    if path is not None:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        sinks.append(rr.FileSink(str(path)))
    if spawn:
        rr.spawn(connect=False)
        sinks.append(rr.GrpcSink())
    if connect is not None:
        sinks.append(rr.GrpcSink(connect))
    if sinks:
        stream.set_sinks(*sinks, default_blueprint=blueprint)
    else:
        stream.memory = stream.memory_recording()  # type: ignore[attr-defined]
        stream.send_blueprint(blueprint)
    if name is not None:
        stream.send_recording_name(name)
    return stream


@dataclass(frozen=True)
class EpisodeSummary:
    """What a recorded episode did."""

    #: Rows logged (the reset and every step).
    rows: int
    #: Control steps.
    steps: int
    #: Simulated time (s).
    sim_time: float
    #: COM x travelled since the reset (m).
    distance: float
    #: How it ended: ``"success"``, ``"flipped"``, ``"sank"``, ``"diverged"``, ``"truncated"``
    #: or ``"running"`` (stopped by ``max_steps`` or the caller).
    end: str
    #: Sum of the rewards.
    total_reward: float


def _strips(points: np.ndarray, lengths: np.ndarray) -> pa.Array:
    """Line strips of ``lengths`` consecutive ``points`` (m, 3) as the Arrow array Rerun takes
    (its list-of-arrays conversion is per strip in Python, a thousand times slower)."""
    dtype = LineStrip3DBatch._ARROW_DATATYPE
    flat = pa.array(np.ascontiguousarray(points, dtype=np.float32).reshape(-1))
    inner = pa.FixedSizeListArray.from_arrays(flat, type=dtype.value_type)
    return pa.ListArray.from_arrays(_offsets(lengths, len(lengths)), inner, type=dtype)


def _offsets(per_row: int | np.ndarray, n: int) -> pa.Array:
    """Where each of n lists starts (and the last ends) in its values: ``per_row`` values each
    (a count, or one per list)."""
    if isinstance(per_row, int):
        return pa.array(np.arange(0, per_row * (n + 1), per_row, dtype=np.int32))
    return pa.array(np.concatenate([[0], np.cumsum(per_row)]).astype(np.int32))


class _Column:
    """One component column for ``send_columns``, built here from Arrow arrays: Rerun takes any
    object with these two methods. Its archetype helpers (``Arrows3D.columns(...)
    .partition(...)`` and the like) validate and convert in Python, 20–140 µs a column, most of
    what an episode's flush cost besides the sends themselves."""

    __slots__ = ("array", "descriptor")

    def __init__(self, descriptor: Any, array: pa.Array) -> None:
        self.descriptor, self.array = descriptor, array

    def component_descriptor(self) -> Any:
        return self.descriptor

    def as_arrow_array(self) -> pa.Array:
        return self.array


@functools.cache
def _column_kinds() -> dict[str, tuple[Any, pa.DataType]]:
    """The descriptor and Arrow type of each component column built per row, read once from
    Rerun's own helpers (so that they are what it builds)."""
    zeros = np.zeros((1, 3))
    templates = [
        *rr.Scalars.columns(scalars=np.zeros((1, 2))),
        *rr.Transform3D.columns(translation=zeros, quaternion=[(0.0, 0.0, 0.0, 1.0)]),
        *rr.Arrows3D.columns(origins=zeros, vectors=zeros).partition([1]),
        *rr.LineStrips3D.columns(
            strips=_strips(np.zeros((2, 3)), np.array([2])), colors=[0]
        ).partition([1]),
    ]
    return {
        str(c.component_descriptor()): (c.component_descriptor(), c.as_arrow_array().type)
        for c in templates
    }


def _column(component: str, values: pa.Array, per_row: int | np.ndarray, n: int) -> _Column:
    """Component ``component`` (e.g. ``"Arrows3D:origins"``) for n rows of ``per_row``
    instances each (a count, or one per row) of ``values``."""
    descriptor, list_type = _column_kinds()[component]
    return _Column(
        descriptor, pa.ListArray.from_arrays(_offsets(per_row, n), values, type=list_type)
    )


def _vectors(component: str, values: np.ndarray, per_row: int | np.ndarray, n: int) -> _Column:
    """A column of fixed-size float vectors (positions, vectors, quaternions) ``values``
    (instances, size)."""
    _, list_type = _column_kinds()[component]
    flat = pa.array(np.ascontiguousarray(values, dtype=np.float32).reshape(-1))
    return _column(
        component, pa.FixedSizeListArray.from_arrays(flat, type=list_type.value_type), per_row, n
    )


def _packed(colors: np.ndarray) -> pa.Array:
    """RGB colours (instances, 3) as Rerun's packed 0xRRGGBBAA, opaque."""
    c = colors.astype(np.uint32)
    return pa.array((c[:, 0] << 24) | (c[:, 1] << 16) | (c[:, 2] << 8) | 0xFF)


@functools.lru_cache(maxsize=16)
def _trail_picks(first: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """For the rows ``first`` … ``first + n - 1`` (k counted from the reset): which COM
    positions make row k's recent strip (those from the last multiple of ``TRAIL_BLOCK`` up to
    k) and how many per row; then the rows (within the n) that re-send the past strip — k a
    multiple of ``TRAIL_BLOCK``, the past from the reset to k (empty at the reset) — and how
    many positions each of those has. The same every episode of the same length, so kept."""
    k = np.arange(first, first + n)
    counts = k % TRAIL_BLOCK + 1
    starts = np.repeat(k - counts + 1, counts)
    picks = starts + np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    past_rows = np.flatnonzero(k % TRAIL_BLOCK == 0)
    past_counts = np.where(k[past_rows] > 0, k[past_rows] + 1, 0)
    for a in (picks, counts, past_rows, past_counts):
        a.flags.writeable = False
    return picks, counts, past_rows, past_counts


@functools.lru_cache(maxsize=8)
def _terrain_columns(
    track: tuple[tuple[str, float, float], ...], lo: int, hi: int, y_lo: int, y_hi: int
) -> tuple[Any, Any]:
    """The terrain's boxes and the ticks every 0.5 m, drawn over x in [lo, hi] and y in
    [y_lo, y_hi] (m), as one row of columns each (kept: the same every episode on a track)."""
    centers, half_sizes, colors = [], [], []
    for i, (kind, start, end) in enumerate(track):
        a = lo if i == 0 else start  # the first kind reaches back to -inf, the last to +inf
        e = hi if i == len(track) - 1 else end
        if e <= a:
            continue
        depth = 0.06 if kind == "water" else 0.02
        centers.append((0.5 * (a + e), 0.5 * (y_lo + y_hi), -0.5 * depth))
        half_sizes.append((0.5 * (e - a), 0.5 * (y_hi - y_lo), 0.5 * depth))
        colors.append(WATER_COLOR if kind == "water" else GROUND_COLOR)
    boxes = rr.Boxes3D.columns(
        centers=centers, half_sizes=half_sizes, colors=np.array(colors, np.uint8)
    ).partition([len(centers)])
    xs = np.arange(2 * lo, 2 * hi + 1) / 2
    ticks = np.zeros((len(xs), 2, 3))
    ticks[:, :, 0] = xs[:, None]
    ticks[:, :, 1] = (y_lo, y_hi)
    ticks[:, :, 2] = 0.001
    strips = _strips(ticks.reshape(-1, 3), np.full(len(xs), 2))
    return boxes, rr.LineStrips3D.columns(strips=strips).partition([len(xs)])


@functools.lru_cache(maxsize=8)
def _body_columns(
    center: tuple[float, ...], half_size: tuple[float, ...], tail: tuple[float, ...], r_t: float
) -> tuple[Any, Any, Any]:
    """The body box, the tail rod and the tail's pad in the body frame (m), one row each."""
    rod = np.reshape(tail, (-1, 3))
    return (
        rr.Boxes3D.columns(centers=[center], half_sizes=[half_size]),
        rr.LineStrips3D.columns(strips=_strips(rod, np.array([len(rod)]))),
        rr.Ellipsoids3D.columns(centers=[rod[1]], half_sizes=[(r_t, r_t, 0.002)]),
    )


def _end_of(info: Mapping[str, Any], terminated: bool, truncated: bool) -> str:
    for key, name in (("is_success", "success"), ("flipped", "flipped"), ("sank", "sank")):
        if info.get(key):
            return name
    if info.get("diverged"):
        return "diverged"
    if terminated:
        return "terminated"
    return "truncated" if truncated else "running"


@dataclass
class _StreamState:
    """What a stream remembers between its episodes."""

    #: Episodes begun on it.
    episodes: int = 0
    #: Where the next episode starts on the stream's ``step`` and ``sim_time`` (s).
    next_step: int = 0
    next_time: float = 0.0
    #: The styles (colours, radii, series names) are sent, static, once per stream.
    styles_sent: bool = False
    #: The episode timelines used so far.
    timelines: set[str] = field(default_factory=set)
    #: The force entities whose last row on the stream has no arrows (or that have none yet):
    #: rows with no arrows are not sent to them again, the viewer shows none either way.
    no_forces: set[str] = field(default_factory=lambda: {"contact", "water"})


_STREAMS: weakref.WeakKeyDictionary[rr.RecordingStream, _StreamState] = weakref.WeakKeyDictionary()


def _stream_state(stream: rr.RecordingStream) -> _StreamState:
    state = _STREAMS.get(stream)
    if state is None:
        state = _STREAMS[stream] = _StreamState()
    return state


def _styles() -> list[tuple[str, Any]]:
    """What every episode shares: colours, radii, fill modes, series names (static)."""
    styles: list[tuple[str, Any]] = [
        ("world/terrain", rr.Boxes3D.from_fields(fill_mode="solid")),
        # The ticks, on the terrain's entity.
        ("world/terrain", rr.LineStrips3D.from_fields(radii=0.002, colors=(235, 235, 235))),
        # The body box, the tail rod and the tail's pad: one entity, three archetypes.
        ("world/robot/body", rr.Boxes3D.from_fields(colors=(80, 80, 90), fill_mode="solid")),
        ("world/robot/body", rr.LineStrips3D.from_fields(radii=0.003, colors=(60, 60, 60))),
        (
            "world/robot/body",
            rr.Ellipsoids3D.from_fields(colors=(90, 90, 90), fill_mode="solid"),
        ),
        # What the 3-D view tracks: two invisible points around the COM's footprint on the
        # surface (moved by world/follow's transform, without the body's rotation).
        (
            "world/follow",
            rr.Points3D([(-0.2, -0.12, -0.04), (0.2, 0.12, 0.12)], radii=1e-4, colors=(0, 0, 0, 0)),
        ),
        ("world/robot/legs", rr.LineStrips3D.from_fields(colors=LEG_COLORS, radii=0.0025)),
        ("world/robot/pads", rr.LineStrips3D.from_fields(radii=0.004)),
        (
            "world/forces/contact",
            rr.Arrows3D.from_fields(colors=CONTACT_COLOR, radii=FORCE_RADIUS),
        ),
        (
            "world/forces/water",
            rr.Arrows3D.from_fields(colors=WATER_FORCE_COLOR, radii=FORCE_RADIUS),
        ),
        ("world/com_trail", rr.LineStrips3D.from_fields(colors=TRAIL_COLOR, radii=0.0015)),
        ("world/com_trail/past", rr.LineStrips3D.from_fields(colors=TRAIL_COLOR, radii=0.0015)),
    ]
    for path, names in SERIES_NAMES.items():
        colors = SERIES_COLORS.get(path, [(240, 240, 240)])
        styles.append((path, rr.SeriesLines(names=names, colors=colors)))
    return styles


class EpisodeRecorder:
    """Collects one episode of one robot and logs it to ``stream`` columnar.

    Call :meth:`add` after the reset (``step=0``) and after every step, then :meth:`close`.
    A stream takes its episodes one after the other: each recorder starts, on the stream's
    timelines, where the one before it on that stream ended (record one episode at a time per
    stream). ``episode`` names the episode's own timeline (default ``episode-NNNN``, NNNN its
    index on the stream); it must be new on the stream. ``flush_every`` (rows) sends what is
    buffered that often — for a live viewer; ``None`` sends everything at :meth:`close`.
    ``force_scale`` is the arrow length per newton (m/N).
    """

    def __init__(
        self,
        stream: rr.RecordingStream,
        track: Sequence[tuple[str, float, float]],
        *,
        episode: str | None = None,
        flush_every: int | None = None,
        force_scale: float = 0.05,
    ) -> None:
        if flush_every is not None and flush_every < 1:
            raise ValueError(f"flush_every must be >= 1 or None, got {flush_every}")
        state = _stream_state(stream)
        name = f"episode-{state.episodes:04d}" if episode is None else episode
        if not isinstance(name, str) or not name or name in _RESERVED_TIMELINES:
            raise ValueError(
                f"episode must be a non-empty name other than {_RESERVED_TIMELINES}, got {name!r}"
            )
        if name in state.timelines:
            raise ValueError(f"episode {name!r} is already on this stream")
        state.timelines.add(name)
        state.episodes += 1
        self.stream = stream
        self.episode = name
        self.track = [(str(k), float(a), float(b)) for k, a, b in track]
        self.flush_every = flush_every
        self.force_scale = force_scale
        #: Where the episode starts on the stream's ``step`` and ``sim_time``.
        self.start = (state.next_step, state.next_time)
        self._state = state
        # The rows not sent yet: render records, observations and (step, reward, distance,
        # info values), in arrays that grow by doubling; a flush hands them over to Rerun and
        # starts anew.
        self._buffer: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        #: Rows buffered, not sent yet.
        self.pending = 0
        self._trail = np.empty((0, 3), np.float32)
        self._bounds = np.zeros(4)  # x min, x max, y min, y max of the COM sent so far
        self._drawn: np.ndarray | None = None  # the terrain's drawn rectangle, likewise
        self._body_done = False
        self._closed = False
        self.rows = 0
        self._total_reward = 0.0
        self._last: tuple[int, float, float] | None = None  # step, time (s), distance (m)

    # ---------------------------------------------------------------- collecting

    def add(
        self,
        step: int,
        record: np.ndarray,
        obs: np.ndarray,
        reward: float,
        info: Mapping[str, Any],
    ) -> None:
        """One row after step ``step`` (0: the reset): the robot's render record
        (``render_record()``, laid out by ``_core.RENDER_FIELDS``), observation, reward and
        info."""
        if self._closed:
            raise RuntimeError("the recorder is closed")
        buffer, i = self._buffer, self.pending
        if buffer is None or i == len(buffer[0]):
            buffer = self._buffer = self._grow(np.asarray(record), np.asarray(obs))
        buffer[0][i] = record
        buffer[1][i] = obs
        buffer[2][i] = (step, reward, info.get("distance", 0.0), *_info_values(info))
        self.pending += 1
        self.rows += 1
        if self.flush_every is not None and self.pending >= self.flush_every:
            self.flush()

    def _grow(
        self, record: np.ndarray, obs: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Room for twice the rows buffered (at least ``flush_every`` or 512)."""
        rows = max(2 * self.pending, self.flush_every or 512)
        grown = (
            np.empty((rows, record.size)),
            np.empty((rows, obs.size), obs.dtype),
            np.empty((rows, _VALUES_AT + len(_INFO_VALUES))),
        )
        if self._buffer is not None:
            for new, old in zip(grown, self._buffer, strict=True):
                new[: self.pending] = old[: self.pending]
        return grown

    def _tally(self) -> tuple[float, tuple[int, float, float] | None]:
        """The sum of the rewards and the last row's (step, time, distance), buffered rows
        included."""
        total, last = self._total_reward, self._last
        if self.pending and self._buffer is not None:
            records, values = self._buffer[0][: self.pending], self._buffer[2][: self.pending]
            total += float(values[values[:, 0] > 0, 1].sum())
            last = (int(values[-1, 0]), float(records[-1, _T]), float(values[-1, 2]))
        return total, last

    @property
    def total_reward(self) -> float:
        """The sum of the rewards after the reset."""
        return self._tally()[0]

    @property
    def last(self) -> tuple[float, float] | None:
        """Time (s) and distance (m) of the last row."""
        last = self._tally()[1]
        return None if last is None else last[1:]

    # ---------------------------------------------------------------- logging

    def _index(self, steps: np.ndarray, t: np.ndarray) -> list[rr.TimeColumn]:
        """The rows' times on the stream's timelines and on the episode's."""
        step0, time0 = self.start
        return [
            rr.TimeColumn("step", sequence=step0 + steps),
            rr.TimeColumn("sim_time", duration=time0 + t),
            rr.TimeColumn(self.episode, duration=t),
        ]

    def _log_terrain(self, index: list[rr.TimeColumn]) -> None:
        """(Re)draw the terrain, at the time ``index`` (one row), if the robot has come within
        half a margin of its edge; its rectangle in whole metres."""
        b, m = self._bounds, TRACK_MARGIN
        if self._drawn is not None:
            d = self._drawn
            inside = d[0] + m / 2 <= b[0] and b[1] <= d[1] - m / 2
            if inside and d[2] + m / 2 <= b[2] and b[3] <= d[3] - m / 2:
                return
        finite_end = max((e for _, _, e in self.track if math.isfinite(e)), default=0.0)
        drawn = (
            math.floor(min(0.0, b[0]) - m),
            math.ceil(max(finite_end, b[1]) + m),
            math.floor(b[2] - m),
            math.ceil(b[3] + m),
        )
        self._drawn = np.array(drawn, float)
        boxes, ticks = _terrain_columns(tuple(self.track), *drawn)
        self.stream.send_columns("world/terrain", indexes=index, columns=[*boxes, *ticks])

    def _log_body(self, record: np.ndarray, index: list[rr.TimeColumn]) -> None:
        """What does not move in the body frame (box, tail), at the episode's first row; the
        stream's styles if it has none yet."""
        rec = self.stream
        if not self._state.styles_sent:
            for path, style in _styles():
                rec.log(path, style, static=True)
            self._state.styles_sent = True
        state = {k: v[0] for k, v in _fields(record[None]).items()}
        pos, rot = np.asarray(state["position"]), rotation_matrix(state["quaternion"])
        body = lambda p: (np.asarray(p) - pos) @ rot  # noqa: E731  world -> body frame
        # Keyed to the micrometre: the same robot gives the same columns every episode.
        key = (body(state["body_center"]), state["body_half_size"], body(state["tail"]))
        geometry = tuple(tuple(np.round(np.ravel(v), 6)) for v in key)
        box, rod, pad = _body_columns(*geometry, round(float(state["tail_radius"]), 6))
        rec.send_columns("world/robot/body", indexes=index, columns=[*box, *rod, *pad])

    def _log_trail(
        self, pos: np.ndarray, steps: np.ndarray, t: np.ndarray, index: list[rr.TimeColumn]
    ) -> None:
        """The COM trail of the rows whose positions are ``pos`` (following those sent; their
        steps, times (s) and ``index``): the recent strip every row, the past one where it
        changes."""
        first = len(self._trail)
        self._trail = np.concatenate([self._trail, pos.astype(np.float32)])
        picks, counts, past_rows, past_counts = _trail_picks(first, len(pos))
        rec = self.stream
        strips = _strips(self._trail[picks], counts)
        columns = [_column("LineStrips3D:strips", strips, 1, len(pos))]
        rec.send_columns("world/com_trail", indexes=index, columns=columns)
        if len(past_rows):
            past = np.concatenate([np.arange(c) for c in past_counts])
            strips = _strips(self._trail[past], past_counts[past_counts > 0])
            per_row = (past_counts > 0).astype(np.int64)
            columns = [_column("LineStrips3D:strips", strips, per_row, len(past_rows))]
            at = self._index(steps[past_rows], t[past_rows])
            rec.send_columns("world/com_trail/past", indexes=at, columns=columns)

    def flush(self) -> None:
        """Send the buffered rows (one ``send_columns`` per entity)."""
        n = self.pending
        if n == 0 or self._buffer is None:
            return
        # Rerun may keep referring to these arrays: hand them over, buffer anew.
        self._total_reward, self._last = self._tally()
        records, obs, values = (b[:n] for b in self._buffer)
        self._buffer, self.pending = None, 0
        rec = self.stream
        steps = values[:, 0].astype(np.int64)
        rewards = values[:, 1]
        info = dict(zip(_INFO_VALUES, values[:, _VALUES_AT:].T, strict=True))
        f = _fields(records)
        index = self._index(steps, f["t"])
        first = self._index(steps[:1], f["t"][:1])
        if not self._body_done:
            self._log_body(records[0], first)
            self._body_done = True

        pos, quat = f["position"], f["quaternion"]
        b = self._bounds
        b[:] = (
            min(b[0], pos[:, 0].min()),
            max(b[1], pos[:, 0].max()),
            min(b[2], pos[:, 1].min()),
            max(b[3], pos[:, 1].max()),
        )
        rot = rotation_matrix(quat)

        # The linkage points and the pads, in each row's body frame: (p - COM) @ R.
        world = records[:, _BODY_SLICE].reshape(n, -1, 3)
        local = np.matmul(world - pos[:, None, :], rot)

        rec.send_columns(
            "world/robot",
            indexes=index,
            columns=[
                _vectors("Transform3D:translation", pos, 1, n),
                _vectors("Transform3D:quaternion", quat, 1, n),
            ],
        )
        ground = pos * np.array([1.0, 1.0, 0.0])
        follow = [_vectors("Transform3D:translation", ground, 1, n)]
        rec.send_columns("world/follow", indexes=index, columns=follow)
        # Per leg the crank O2-A, the coupler A-P and back, the coupler A-B and the rocker
        # B-O4 as one strip, O2-A-P-A-B-O4: 6 points.
        legs = local[:, _LEG_POINTS]  # (n, 4 × 6, 3)
        rec.send_columns(
            "world/robot/legs",
            indexes=index,
            columns=[
                _column(
                    "LineStrips3D:strips", _strips(legs.reshape(-1, 3), np.full(4 * n, 6)), 4, n
                )
            ],
        )
        wet = f["cavity"][:, :4] != 0
        pad_colors = np.where(wet[..., None], PAD_WET, PAD_DRY).reshape(-1, 3)
        rec.send_columns(
            "world/robot/pads",
            indexes=index,
            columns=[
                _column(
                    "LineStrips3D:strips",
                    _strips(local[:, _PAD_POINTS].reshape(-1, 3), np.full(4 * n, 3)),
                    4,
                    n,
                ),
                _column("LineStrips3D:colors", _packed(pad_colors), 4, n),
            ],
        )
        for name in ("contact", "water"):
            points, forces = f[f"{name}_point"], f[f"{name}_force"]
            keep = np.any(forces != 0.0, axis=2)  # (n, sites)
            if not keep.any() and name in self._state.no_forces:
                continue  # none now and none shown (on water, no ground forces)
            if keep[-1].any():
                self._state.no_forces.discard(name)
            else:
                self._state.no_forces.add(name)
            per_row = keep.sum(axis=1)
            rec.send_columns(
                f"world/forces/{name}",
                indexes=index,
                columns=[
                    _vectors("Arrows3D:origins", points[keep], per_row, n),
                    _vectors("Arrows3D:vectors", forces[keep] * self.force_scale, per_row, n),
                ],
            )
        self._log_trail(pos, steps, f["t"], index)
        h0 = _OBS["height"][0]
        c0, c1 = _OBS["command"]
        command = obs[:, c0:c1]
        scalars = {
            "plots/height": obs[:, h0],
            "plots/forward_speed": info["forward_speed"],
            "plots/command": command,
            "plots/pad_theta": f["pad_theta"],
            "plots/reward": np.column_stack([info[k] for k in _REWARD_TERMS] + [rewards]),
            "plots/power": info["power"],
        }
        for path, values in scalars.items():
            per_row = 1 if values.ndim == 1 else values.shape[1]
            flat = pa.array(np.ascontiguousarray(values, dtype=np.float64).reshape(-1))
            column = _column("Scalars:scalars", flat, per_row, n)
            rec.send_columns(path, indexes=index, columns=[column])
        self._log_terrain(first)

    def close(self) -> None:
        """Send what is left, move the stream's clock past the episode and start the
        stream's flush without waiting for it (idempotent; the stream stays open for the
        caller, and its file is complete once the stream is disconnected)."""
        if self._closed:
            return
        self.flush()
        self._closed = True
        if self._last is not None:
            step0, time0 = self.start
            last_step, t, _ = self._last
            gap = t / last_step if last_step > 0 else 0.05  # one control step
            state = self._state
            state.next_step = max(state.next_step, step0 + last_step + 1)
            state.next_time = max(state.next_time, time0 + t + gap)
        self.stream.flush(timeout_sec=0.0)


# -------------------------------------------------------------------------------- drivers

Policy = Callable[[np.ndarray], Any]


def _summary(rec: EpisodeRecorder, end: str) -> EpisodeSummary:
    t, distance = rec.last if rec.last is not None else (0.0, 0.0)
    return EpisodeSummary(
        rows=rec.rows,
        steps=rec.rows - 1,
        sim_time=t,
        distance=distance,
        end=end,
        total_reward=rec.total_reward,
    )


def record_episode(
    env: Any,
    policy: Policy,
    stream: rr.RecordingStream,
    *,
    seed: int | None = None,
    max_steps: int | None = None,
    episode: str | None = None,
    flush_every: int | None = None,
) -> EpisodeSummary:
    """Run one episode of a single ``WaterRunner-v0`` env (wrapped or not) under ``policy``
    (observation → action) and record it into ``stream`` (after the episodes already there;
    ``episode`` names its timeline, see :class:`EpisodeRecorder`); stops at the episode's end
    or after ``max_steps`` steps. The caller owns ``env`` and ``stream`` (close / disconnect
    them)."""
    core = env.unwrapped
    obs, info = env.reset(seed=seed)
    rec = EpisodeRecorder(stream, core.track(), episode=episode, flush_every=flush_every)
    rec.add(0, core.render_record(), obs, 0.0, info)
    step, end = 0, "running"
    while max_steps is None or step < max_steps:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        step += 1
        rec.add(step, core.render_record(), obs, float(reward), info)
        if terminated or truncated:
            end = _end_of(info, terminated, truncated)
            break
    rec.close()
    return _summary(rec, end)


def record_vector_episode(
    env: Any,
    policy: Policy,
    stream: rr.RecordingStream,
    *,
    index: int = 0,
    seed: int | None = None,
    max_steps: int | None = None,
    episode: str | None = None,
    flush_every: int | None = None,
) -> EpisodeSummary:
    """Run a ``WaterRunner-v0`` vector env
    (:class:`~waterrunner.envs.vector.WaterRunnerVectorEnv` in autoreset mode ``NEXT_STEP`` or
    ``DISABLED``) under ``policy`` (batched observations → batched actions) and record env
    ``index``'s first episode into ``stream``; the other envs run along."""
    core = env.unwrapped
    if not 0 <= index < core.num_envs:
        raise ValueError(f"index must be in [0, {core.num_envs}), got {index}")
    if core.metadata.get("autoreset_mode") is AutoresetMode.SAME_STEP:
        raise ValueError(
            "record_vector_episode needs autoreset_mode NEXT_STEP or DISABLED: in SAME_STEP the "
            "ending step already shows the next episode"
        )
    obs, infos = env.reset(seed=seed)

    def row(infos: Mapping[str, Any]) -> dict[str, Any]:
        return {k: v[index] for k, v in infos.items() if not k.startswith("_")}

    rec = EpisodeRecorder(stream, core.track(index), episode=episode, flush_every=flush_every)
    rec.add(0, core.render_record(index), obs[index], 0.0, row(infos))
    step, end = 0, "running"
    while max_steps is None or step < max_steps:
        obs, rewards, terminated, truncated, infos = env.step(policy(obs))
        step += 1
        rec.add(step, core.render_record(index), obs[index], float(rewards[index]), row(infos))
        if terminated[index] or truncated[index]:
            end = _end_of(row(infos), bool(terminated[index]), bool(truncated[index]))
            break
    rec.close()
    return _summary(rec, end)
