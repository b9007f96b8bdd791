"""Every figure ``waterrunner paper`` writes reads cleanly: no legend box covers a data point
inside the axes, and every legend entry stands for something actually drawn inside them.

The figures are drawn by the reproductions' own figure functions; the cheap inputs are real
(the foot loop, a 1.5 s planar run, a short footpad study, Floquet analyses on a coarse step),
the slow ones (the Fig. 9 sweep, the water runs, the Fig. 13 map) are the shipped report's
values rounded, so that the layout is the real one's.

"Drawn" (see :func:`_drawn`): a legend entry's handle is matched, by its style, to a visible
artist with a data point inside its axes (a line or marker: same marker or line style and
colour; a patch: same face colour). A grey handle explains a style, not a colour: it matches a
drawn artist of any colour, by fill (filled or open markers) or line style alone.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import PathCollection, PolyCollection
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Annotation

from waterrunner import analysis
from waterrunner.optimize import footpad_cost
from waterrunner.paper import _common
from waterrunner.paper.ground import figures as ground_figures
from waterrunner.paper.ground.constants import FIG_EI, FIG_FREQ_HZ, sweep_ei_values
from waterrunner.paper.stability import figures as stability_figures
from waterrunner.paper.stability.constants import MAP_EI, MAP_FREQ_HZ, MAP_K_D
from waterrunner.paper.water import figures as water_figures
from waterrunner.paper.water import numbers as water_numbers
from waterrunner.planar import simulate
from waterrunner.stability import PAPER_CONFIG, PAPER_PARAMS, StabilityMap, floquet

# --------------------------------------------------------------------------------------------
# the report's values (out/ of `make demo`), rounded

#: Fig. 9: distance per step (mm) per frequency over the 8 EI of the sweep; + steady state
#: reached, x |θ_t| beyond 60° (else neither).
FIG9 = {
    1: "65.2x 58.3 49.8 46.1 44.8 44.1 43.3 41.7",
    2: "104.7x 79.2+ 83.5+ 91.5+ 89.1+ 93.0+ 113.0+ 133.2+",
    3: "197.7x 96.1+ 93.5+ 93.0+ 93.8+ 95.3 93.1 93.3",
    4: "144.2x 109.6+ 98.7+ 95.1+ 85.6+ 87.3 94.9 59.8",
    5: "157.4x 111.2x 98.8+ 94.5+ 91.8+ 88.4 88.2 94.5",
    6: "144.4x 110.8 97.9+ 93.4+ 91.0+ 88.9+ 84.8x 88.6",
    7: "153.2x 113.4x 96.9 92.4+ 90.3x 88.7+ 84.1 62.3x",
}
#: The water runs: EI (N m²), lowest frequency that stays up (Hz; - sinks at 15 Hz), peak pad
#: pressure at 9 Hz (Pa), sank at 9 Hz (1).
WATER = """
2.83e-5 - 1760 1; 3.76e-5 - 1725 1; 4.98e-5 12.92 1670 1; 6.61e-5 10.08 1590 1;
8.77e-5 7.34 1491 0; 1.16e-4 5.98 1533 0; 1.54e-4 5.27 1410 0; 2.05e-4 4.83 1848 0;
2.27e-4 4.77 1978 0; 2.72e-4 4.77 1960 0; 3.61e-4 4.77 1821 0; 4.79e-4 4.94 1943 0;
6.36e-4 5.10 1686 0; 7.65e-4 5.27 1862 0; 8.43e-4 5.32 1798 0; 1.12e-3 5.43 1682 0;
1.22e-3 5.48 1624 0; 1.49e-3 5.54 1631 0; 1.81e-3 5.59 1695 0; 1.97e-3 5.65 1769 0;
2.62e-3 5.70 1745 0; 3.47e-3 5.70 1686 0; 4.60e-3 5.76 1744 0; 6.00e-3 5.76 1881 0;
6.11e-3 5.81 1882 0
"""
#: Fig. 13: the class at 1 … 7 Hz of each (EI, K_d) design, EI outer (s stable limit cycle,
#: c chaotic, h subharmonic).
FIG13 = (
    "sssssss sssssss sssssss sssssss ssssscc "
    "ssscsss sssssss sssssss sssssss ssssssc "
    "sshcsss ssscsss sssssss sssssss sssccss "
    "ssccsss ssscsss ssscsss sssccss ssscccs "
    "sscccss sssccss sssccss sssccss ssscccs"
)
_CLASSES = {"s": "stable_limit_cycle", "c": "chaotic", "h": "subharmonic"}


def _sweep_rows() -> list[dict]:
    rows = []
    for f, cells in FIG9.items():
        for (t, ei), cell in zip(sweep_ei_values(), cells.split(), strict=True):
            rows.append(
                {
                    "freq_hz": float(f),
                    "thickness_ratio": t,
                    "ei": ei,
                    "distance_per_step": float(cell.rstrip("+x")) * 1e-3,
                    "mean_speed": 0.3,
                    "contact_fraction": 0.5,
                    "double_support_fraction": 0.0,
                    "steady_state_time": 1.0 if cell.endswith("+") else None,
                    "window_start": 1.0,
                    "window_end": 3.0,
                    "max_abs_theta_t_deg": 80.0 if cell.endswith("x") else 30.0,
                    "prbm_exceeded_fraction": 0.2 if cell.endswith("x") else 0.0,
                }
            )
    return rows


def _water_rows() -> list[dict]:
    rows = []
    for item in WATER.replace("\n", " ").split(";"):
        ei, f_min, pressure, sank = item.split()
        rows.append(
            {
                "ei": float(ei),
                "min_running_frequency_hz": None if f_min == "-" else float(f_min),
                "lift_freq_hz": 9.0,
                "sank": sank == "1",
                "sank_time": 1.0 if sank == "1" else None,
                "lift_to_weight": 1.0,
                "mean_lift": 1.06,
                "peak_pressure": float(pressure),
                "max_abs_theta_t_deg": 20.0,
            }
        )
    return rows


def _stability_map() -> StabilityMap:
    shape = (len(MAP_EI), len(MAP_K_D), len(MAP_FREQ_HZ))
    cls = np.array([_CLASSES[c] for c in FIG13.replace(" ", "")]).reshape(shape)
    rng = np.random.default_rng(0)
    max_abs = np.where(cls == "stable_limit_cycle", 0.6, 1.5) * rng.uniform(0.5, 1.0, shape)
    max_abs[cls == "chaotic"] = np.nan  # no period-T orbit: "none"
    nan = np.full(shape, np.nan)
    return StabilityMap(
        ei=np.array(MAP_EI),
        k_d=np.array(MAP_K_D),
        freq_hz=np.array(MAP_FREQ_HZ),
        classification=cls,
        max_abs=max_abs,
        multipliers=max_abs[..., None] + 0j,
        settling_time=nan,
        measured_settling_time=nan,
        perturbed_settling_time=nan,
        tail_period=np.zeros(shape, dtype=int),
        method="shooting",
    )


# --------------------------------------------------------------------------------------------
# the figures


@pytest.fixture(scope="module")
def figures(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Figure]:
    """Every figure the paper command writes, by file name, drawn as the reproductions draw
    them (their ``save_figure`` kept the figure)."""
    out = tmp_path_factory.mktemp("figures")
    drawn: dict[str, Figure] = {}

    def keep(fig: Figure, path: Path) -> None:
        _common.save_figure(fig, path)
        fig.draw_without_rendering()  # lay out at the figure's own dpi
        drawn[path.name] = fig

    with pytest.MonkeyPatch.context() as mp:
        for module in (ground_figures, water_figures, stability_figures):
            mp.setattr(module, "save_figure", keep)
        _ground(out)
        _water(out)
        _stability(out)
    return drawn


def _ground(out: Path) -> None:
    ground_figures.fig4(out, analysis.foot_loop())
    run = simulate(FIG_EI, FIG_FREQ_HZ, duration=1.5, **PAPER_PARAMS)
    win = analysis.window_mask(run.t, run.window_start, run.window_end)
    series = ground_figures.pad_series(run, win, ground_figures.stride(run))
    ground_figures.pad_figure(out, run, series, "theta_t")
    ground_figures.pad_figure(out, run, series, "theta_ct")
    ground_figures.fig8(out, run)
    ground_figures.fig9(out, _sweep_rows(), "regularized", 3.0, ", joint_contact = 0")


def _water(out: Path) -> None:
    cost = footpad_cost(water_numbers.ei_grid(3), ground_duration=1.0, water_duration=0.5)
    curve_ei, curves = water_numbers.fig10_curves(cost)
    raw = water_numbers.unclipped_length_ratio(cost)
    water_figures.fig10(out, cost, curve_ei, curves, raw, "")
    water_figures.fig11(out, cost, ", joint_contact = 0")
    water_figures.fig_water(out, _water_rows(), cost, "")


def _stability(out: Path) -> None:
    common = {"dt": 2e-4, "transient_periods": 8, **PAPER_PARAMS}
    shooting = floquet(**PAPER_CONFIG, **common)
    lstsq_z = floquet(**PAPER_CONFIG, method="lstsq", **common)
    lstsq_x = floquet(**PAPER_CONFIG, method="lstsq", state="paper", **common)
    period = 1.0 / PAPER_CONFIG["freq_hz"]
    run = simulate(
        PAPER_CONFIG["ei"],
        PAPER_CONFIG["freq_hz"],
        k_d=PAPER_CONFIG["k_d"],
        duration=8 * period,
        dt=2e-4,
        **PAPER_PARAMS,
    )
    from waterrunner.stability import paper_state

    x = paper_state(run)
    stability_figures.fig12(
        out, shooting, lstsq_z, lstsq_x, x, x[:: run.steps_per_period], "joint_contact = 0"
    )
    stability_figures.plot_stability_map(out, _stability_map(), "joint_contact = 0")


#: Every PNG the paper command writes (the CSV-only files have none).
PNGS = (
    "fig4_foot_trajectory.png",
    "fig6_theta_t.png",
    "fig7_theta_ct.png",
    "fig8_com.png",
    "fig9_distance_per_step.png",
    "fig10_lift_reduction.png",
    "fig11_cost.png",
    "water_min_frequency.png",
    "fig12_phase_plots.png",
    "fig13_stability_map.png",
    "fig13_by_frequency.png",
)


def test_every_figure_of_the_paper_command_is_drawn(figures):
    assert set(figures) == set(PNGS)


# --------------------------------------------------------------------------------------------
# geometry


def _legends(fig: Figure) -> Iterator[Legend]:
    yield from fig.legends
    for ax in fig.axes:
        if ax.get_legend() is not None:
            yield ax.get_legend()


def _inside(ax, points: np.ndarray, pad: float = 0.5) -> np.ndarray:
    """Which display points lie inside ``ax`` (its window, ``pad`` px of slack)."""
    box = ax.get_window_extent()
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    ok = np.isfinite(p).all(axis=1)
    return (
        ok
        & (p[:, 0] >= box.x0 - pad)
        & (p[:, 0] <= box.x1 + pad)
        & (p[:, 1] >= box.y0 - pad)
        & (p[:, 1] <= box.y1 + pad)
    )


def _points(artist) -> np.ndarray:
    """The display coordinates of an artist's data points (vertices, markers, offsets)."""
    if isinstance(artist, Line2D):
        xy = np.asarray(artist.get_xydata(), dtype=float)
        if xy.size == 0:
            return np.empty((0, 2))
        return artist.get_transform().transform(xy)
    if isinstance(artist, PathCollection):
        off = np.asarray(artist.get_offsets(), dtype=float)
        if off.size == 0:
            return np.empty((0, 2))
        return artist.get_offset_transform().transform(off)
    return np.empty((0, 2))


def _data_points(ax) -> Iterator[tuple[object, np.ndarray]]:
    """Each visible line or marker artist of ``ax`` with its points inside the axes."""
    for artist in [*ax.lines, *ax.collections]:
        if not artist.get_visible():
            continue
        p = _points(artist)
        if p.size:
            yield artist, p[_inside(ax, p)]


def _no_marker(m: object) -> bool:
    return m is None or m in ("None", "none", "", " ")


def _no_line(ls: object) -> bool:
    return ls in ("None", "none", "", " ")


def _grey(rgb: tuple[float, float, float]) -> bool:
    return max(rgb) - min(rgb) < 1e-6


def _open(line: Line2D) -> bool:
    fc = line.get_markerfacecolor()
    return isinstance(fc, str) and fc.lower() == "none" or to_rgb(fc) == (1.0, 1.0, 1.0)


def _same(a, b) -> bool:
    return np.allclose(to_rgb(a), to_rgb(b), atol=1e-3)


def _patches(ax) -> Iterator[tuple[object, tuple[float, float, float]]]:
    """Each visible patch or filled collection of ``ax`` overlapping it, with its face colour."""
    box = ax.get_window_extent()
    for artist in [*ax.patches, *ax.collections]:
        if not artist.get_visible() or isinstance(artist, PathCollection):
            continue
        if isinstance(artist, Patch):
            colours = [artist.get_facecolor()]
        elif isinstance(artist, PolyCollection):
            colours = list(artist.get_facecolor())
        else:
            continue
        ext = artist.get_window_extent()
        if ext.width <= 0 and ext.height <= 0 or not ext.overlaps(box):
            continue
        for c in colours:
            yield artist, to_rgb(c)


def _drawn(handle, axes) -> bool:
    """Whether a legend handle stands for a visible artist with data inside one of ``axes``
    (see the module docs for the matching)."""
    if isinstance(handle, Patch):
        face = to_rgb(handle.get_facecolor())
        return any(_same(face, c) for ax in axes for _, c in _patches(ax))
    if isinstance(handle, PathCollection):
        return any(
            isinstance(a, PathCollection) and p.size for ax in axes for a, p in _data_points(ax)
        )
    assert isinstance(handle, Line2D), type(handle)
    marker, style = handle.get_marker(), handle.get_linestyle()
    colour = to_rgb(handle.get_color())
    if isinstance(marker, str) and marker.startswith("$") and "arrow" in marker:
        return any(  # a mathtext arrow stands for the arrows drawn along a curve
            isinstance(a, Annotation)
            and a.arrow_patch is not None
            and a.arrow_patch.get_window_extent().overlaps(ax.get_window_extent())
            for ax in axes
            for a in ax.texts
        )
    for ax in axes:
        for artist, p in _data_points(ax):
            if not p.size:
                continue
            if isinstance(artist, PathCollection):
                if not _no_marker(marker) and _grey(colour):
                    return True
                continue
            assert isinstance(artist, Line2D)
            if not _no_marker(marker):
                if _no_marker(artist.get_marker()):
                    continue
                if _grey(colour):
                    if _open(artist) == _open(handle):
                        return True
                elif artist.get_marker() == marker and _same(artist.get_color(), colour):
                    return True
            elif not _no_line(style):
                if len(p) < 2 or _no_line(artist.get_linestyle()):
                    continue
                if artist.get_linestyle() == style and (
                    _grey(colour) or _same(artist.get_color(), colour)
                ):
                    return True
    return False


def _titles(fig: Figure) -> Iterator[tuple[str, object]]:
    """The figure's titles and axis labels that are shown: text and window extent."""
    texts = [*fig.texts, *([fig._suptitle] if fig._suptitle is not None else [])]
    for ax in fig.axes:
        texts += [ax.title, ax._left_title, ax._right_title, ax.xaxis.label, ax.yaxis.label]
    for t in texts:
        if t.get_visible() and t.get_text():
            yield t.get_text(), t.get_window_extent()


@pytest.mark.parametrize("name", PNGS)
def test_no_legend_covers_a_data_point_or_a_title(figures, name):
    fig = figures[name]
    legends = list(_legends(fig))
    assert legends, f"{name} has no legend"
    for legend in legends:
        box = legend.get_window_extent()
        assert fig.bbox.x0 - 1 <= box.x0 and box.x1 <= fig.bbox.x1 + 1, f"{name}: legend cut off"
        assert fig.bbox.y0 - 1 <= box.y0 and box.y1 <= fig.bbox.y1 + 1, f"{name}: legend cut off"
        for text, ext in _titles(fig):
            assert not box.overlaps(ext), f"{name}: the legend covers the title {text!r}"
        for ax in fig.axes:
            for artist, points in _data_points(ax):
                covered = [tuple(np.round(p)) for p in points if box.contains(*p)]
                assert not covered, (
                    f"{name}: the legend ({[t.get_text() for t in legend.texts][:2]}…) covers "
                    f"{len(covered)} point(s) of {artist} at {covered[:3]}"
                )


@pytest.mark.parametrize("name", PNGS)
def test_every_legend_entry_is_drawn_inside_the_axes(figures, name):
    fig = figures[name]
    for legend in _legends(fig):
        axes = [legend.axes] if legend.axes is not None else fig.axes
        for handle, text in zip(legend.legend_handles, legend.texts, strict=True):
            assert _drawn(handle, axes), f"{name}: legend entry {text.get_text()!r} is not drawn"


def test_the_sinking_pads_are_marked_at_the_top_of_the_scale(figures):
    """The EIs that sink even at 15 Hz get a marker each, inside the top of the axes."""
    fig = figures["water_min_frequency.png"]
    ax = fig.axes[0]
    sinks = [line for line in ax.lines if "sinks" in str(line.get_label())]
    assert len(sinks) == 1
    p = _points(sinks[0])
    assert len(p) == 2 and _inside(ax, p).all()
    top = ax.get_window_extent().y1
    assert (top - p[:, 1] < 0.1 * ax.get_window_extent().height).all()


def test_fig9_tells_what_t_is_and_keeps_its_lines_apart(figures):
    fig = figures["fig9_distance_per_step.png"]
    ax = fig.axes[0]
    assert "t³" in ax.get_xlabel()
    labels = " ".join(a.get_xlabel() for a in fig.axes) + " ".join(
        c.get_xlabel() for a in fig.axes for c in a.child_axes
    )
    assert "thickness" in labels
    lines = [line for line in ax.lines if str(line.get_label()).endswith(" Hz")]
    assert len(lines) == 7
    styles = {(line.get_linestyle(), line.get_marker(), line.get_color()) for line in lines}
    assert len(styles) == 7
    # neighbouring frequencies differ in line style as well as in colour and marker
    assert all(
        a.get_linestyle() != b.get_linestyle() for a, b in zip(lines, lines[1:], strict=False)
    )


def test_the_per_frequency_map_says_none_in_words(figures):
    fig = figures["fig13_by_frequency.png"]
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "none" in texts and "—" not in texts
    assert "(— none found)" not in fig.get_suptitle()
    legend = fig.legends[0]
    assert {t.get_text() for t in legend.texts} == {"stable limit cycle", "chaotic", "subharmonic"}


def test_the_check_finds_a_legend_over_data_and_an_entry_drawn_nowhere(tmp_path):
    """The checks themselves: a legend put over data points, and an entry whose points all fall
    outside the axes, are found."""
    fig = Figure(figsize=(4, 3), layout="constrained")
    ax = fig.add_subplot()
    ax.plot([0, 1, 2], [0, 1, 2], "o-", label="data")
    ax.plot([0.5], [50.0], "v", color="tab:red", label="off the axes")
    ax.set_ylim(0, 2.2)
    legend = ax.legend(loc="center", bbox_to_anchor=(0.5, 0.5))
    _common.save_figure(fig, tmp_path / "x.png")
    fig.draw_without_rendering()
    box = legend.get_window_extent()
    assert any(box.contains(*p) for _, pts in _data_points(ax) for p in pts)
    handles = dict(zip([t.get_text() for t in legend.texts], legend.legend_handles, strict=True))
    assert _drawn(handles["data"], [ax]) and not _drawn(handles["off the axes"], [ax])
    assert math.isfinite(box.width)
