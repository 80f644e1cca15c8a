"""The viewer in a real browser: headless Chromium from Debian's ``chromium`` package, driven
by Playwright, offline, from ``file://``.

``.ci/run`` installs chromium with apt-get when it is missing and Playwright comes with the
``test`` extra, so these tests run everywhere and never skip. With ``MECATRAIL_WRITE_DOCS=1``
the screenshot test also writes ``docs/viewer.png``.
"""

from __future__ import annotations

import io
import itertools
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from playwright.sync_api import Browser, Page, sync_playwright
from scipy.interpolate import CubicHermiteSpline

from mecatrail.present.viewer import embed, write_page
from mecatrail.simulation.simulator import simulate

CHROMIUM = "/usr/bin/chromium"
FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
DOCS = Path(__file__).parents[1] / "docs"
LIMIT = 1.5  # hitch limit of the test page [rad]; alpha runs from 0.84 to 2.09 rad


@pytest.fixture(scope="module")
def browser():
    assert shutil.which(CHROMIUM), "Debian's chromium is needed (apt-get install chromium)"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield browser
        browser.close()


@pytest.fixture(scope="module")
def trajectory():
    # time-varying inputs, so that interpolation between samples matters
    return simulate(
        "four-mecanum-trailer",
        {"phi1_dot": "5 + 3*sin(t)", "phi2_dot": "10*cos(0.7*t)", "phi3_dot": 15},
        t_end=6.0,
        dt=0.05,
    )


class Opened:
    """A page opened offline from disk, with everything it logged and requested."""

    def __init__(self, browser: Browser, url: str) -> None:
        self.context = browser.new_context(offline=True, viewport={"width": 1200, "height": 950})
        self.page: Page = self.context.new_page()
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.clock.install()  # the page's clock, driven by the tests (:func:`_pause`)
        self.page.goto(url)
        self.page.wait_for_function("window.mecatrail && window.mecatrail.ready === true")

    def close(self) -> None:
        self.context.close()


@pytest.fixture
def opened(browser, trajectory, tmp_path):
    path = write_page(trajectory, tmp_path / "run.html", hitch_limit=LIMIT)
    page = Opened(browser, path.as_uri())
    yield page
    page.close()


def expected(trajectory, t: float) -> dict[str, float]:
    """The table's row at ``t``: coordinates by cubic Hermite with their rates (SciPy),
    rates linearly (NumPy), times clamped to the run."""
    t = min(max(t, trajectory.t[0]), trajectory.t[-1])
    row = {}
    for k, name in enumerate(trajectory.coordinates):
        spline = CubicHermiteSpline(trajectory.t, trajectory.q[:, k], trajectory.qdot[:, k])
        row[name] = float(spline(t))
    for k, name in enumerate(trajectory.rates):
        row[name] = float(np.interp(t, trajectory.t, trajectory.qdot[:, k]))
    return row


TIMES = [0.0, 0.05, 1.234567, 2.5, 2.525, 3.14159, 5.999, 6.0, -1.0, 99.0]
TIMES += np.random.default_rng(13).uniform(0.0, 6.0, 20).tolist()


def test_state_is_the_interpolated_row(opened, trajectory):
    for t in TIMES:
        now = opened.page.evaluate("t => window.mecatrail.seek(t)", t)
        state = opened.page.evaluate("window.mecatrail.state()")
        want = expected(trajectory, t)
        assert now == state["t"] == min(max(t, 0.0), 6.0)
        assert float(opened.page.get_attribute("#mecatrail", "data-t")) == now
        assert set(want) <= set(state)
        for name, value in want.items():
            assert abs(state[name] - value) <= 1e-9 * max(1.0, abs(value)), (t, name)
    assert opened.errors == []


def test_linear_coordinates_would_fail_the_check(opened, trajectory):
    """The check above can fail: linear interpolation of the coordinates is off by far
    more than 1e-9 between samples."""
    t = 2.525
    state = opened.page.evaluate(
        "t => { window.mecatrail.seek(t); return window.mecatrail.state(); }", t
    )
    linear = float(np.interp(t, trajectory.t, trajectory["psi"]))
    assert abs(state["psi"] - linear) > 1e-7


def test_at_samples_state_is_the_row_exactly(opened, trajectory):
    for k in (0, 7, 60, trajectory.t.size - 1):
        t = float(trajectory.t[k])
        state = opened.page.evaluate(
            "t => { window.mecatrail.seek(t); return window.mecatrail.state(); }", t
        )
        assert [state[n] for n in trajectory.columns] == trajectory.table()[k].tolist()


def test_one_sample_and_extra_columns(browser, trajectory, tmp_path):
    """A single state shows without error; extra columns (a dynamics run's T, tau1, or
    hostile names) are interpolated linearly, shown and plottable."""
    from mecatrail.simulation.trajectory import Trajectory

    one = Trajectory(trajectory.train, trajectory.t[:1], trajectory.q[:1], trajectory.qdot[:1])
    extras = {"T": np.linspace(0, 1, trajectory.t.size) ** 2, "__proto__": trajectory.t * 2,
              "<b>x</b>": -trajectory.t}  # fmt: skip
    for traj, more in ((one, {}), (trajectory, extras)):
        path = write_page(traj, tmp_path / "page.html", extras=more)
        opened = Opened(browser, path.as_uri())
        state = opened.page.evaluate("window.mecatrail.seek(1.03), window.mecatrail.state()")
        if traj is one:
            assert [state[n] for n in traj.columns] == traj.table()[0].tolist()
        else:
            for name, values in extras.items():
                want = float(np.interp(1.03, traj.t, values))
                # one by one: Playwright's serialiser drops a key "__proto__"
                got = opened.page.evaluate("n => window.mecatrail.state()[n]", name)
                assert abs(got - want) <= 1e-12, name
            opened.page.locator('.mt-readout tr[data-name="T"] input').check()
            assert opened.page.locator('canvas.mt-plot[data-unit="J"]').count() == 1
            assert opened.page.locator("b").count() == 0  # a name is text, never markup
        assert opened.errors == []
        opened.close()


def _shot(page: Page) -> np.ndarray:
    png = page.locator(".mt-view canvas").screenshot()
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=int)


def _region(page: Page, trajectory, t: float) -> tuple[slice, slice]:
    """Where the train is on the canvas at ``t`` (pixels around every body)."""
    page.evaluate("t => window.mecatrail.seek(t)", t)
    state = page.evaluate("window.mecatrail.state()")
    points = [
        page.evaluate(
            "p => window.mecatrail.project(p[0], p[1])",
            [state[b.position[0]], state[b.position[1]]],
        )
        for b in trajectory.train.bodies
    ]
    pad = 0.3 * page.evaluate("window.mecatrail.scale()")  # 0.3 m around each body
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    dpr = page.evaluate("window.devicePixelRatio")
    return (
        slice(int((min(ys) - pad) * dpr), int((max(ys) + pad) * dpr) + 1),
        slice(int((min(xs) - pad) * dpr), int((max(xs) + pad) * dpr) + 1),
    )


def test_drawn_train_moves(opened, trajectory):
    page = opened.page
    rows, cols = _region(page, trajectory, 1.0)
    first = _shot(page)
    again = _shot(page)
    assert np.array_equal(first, again)  # the same time draws the same picture
    page.evaluate("window.mecatrail.seek(4.0)")
    later = _shot(page)
    changed = np.abs(first[rows, cols] - later[rows, cols]).sum(axis=2) > 30
    assert changed.mean() > 0.02, changed.mean()  # the train left its place at t = 1 s
    page.evaluate("window.mecatrail.seek(1.0)")
    assert np.array_equal(_shot(page), first)  # and comes back when seeking back
    assert opened.errors == []


def _pause(page: Page) -> None:
    """Stop the page's clock (installed by :class:`Opened`): from now on time, and with it
    playback (``requestAnimationFrame``, ``performance.now``), moves only by
    ``page.clock.run_for(ms)``, however loaded the machine is."""
    page.clock.pause_at(page.evaluate("Date.now()") + 1000)


def test_offline_from_disk_fetches_nothing(opened):
    _pause(opened.page)
    opened.page.evaluate("window.mecatrail.seek(3)")
    opened.page.locator(".mt-play").click()
    opened.page.clock.run_for(300)
    assert opened.requests == [opened.page.url]  # the file itself and nothing else
    assert opened.page.url.startswith("file://")
    assert opened.errors == []


def test_play_pause_keyboard_and_slider(opened, trajectory):
    page = opened.page
    _pause(page)
    page.evaluate("window.mecatrail.seek(0)")
    page.keyboard.press("Space")
    page.clock.run_for(400)
    assert page.evaluate("window.mecatrail.playing()")
    page.keyboard.press("Space")
    t = float(page.get_attribute("#mecatrail", "data-t"))
    # 0.4 s of the page's time at 1x, less the frame that starts playback (one frame at
    # 60 Hz, 16 ms); monotone: one frame later, a little more
    assert 0.4 - 0.04 <= t <= 0.4, t
    page.clock.run_for(200)
    assert float(page.get_attribute("#mecatrail", "data-t")) == t  # paused
    page.locator(".mt-play").click()  # the button, then space: pause (not a second click)
    page.keyboard.press("Space")
    assert not page.evaluate("window.mecatrail.playing()")
    page.evaluate("window.mecatrail.seek(1.0)")
    page.keyboard.press("ArrowRight")
    assert float(page.get_attribute("#mecatrail", "data-t")) == trajectory.t[21]
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    assert float(page.get_attribute("#mecatrail", "data-t")) == trajectory.t[19]
    page.keyboard.press("End")
    assert float(page.get_attribute("#mecatrail", "data-t")) == 6.0
    page.locator(".mt-slider").fill("2.5")
    assert float(page.get_attribute("#mecatrail", "data-t")) == 2.5
    readout = page.locator('.mt-readout tr[data-name="alpha"] .mt-value').inner_text()
    assert abs(float(readout) - expected(trajectory, 2.5)["alpha"]) < 1e-5
    assert opened.errors == []


def test_pan_and_zoom(opened):
    page = opened.page
    canvas = page.locator(".mt-view canvas")
    box = canvas.bounding_box()
    assert box is not None
    scale = page.evaluate("window.mecatrail.scale()")
    origin = page.evaluate("window.mecatrail.project(0, 0)")
    page.mouse.move(box["x"] + 200, box["y"] + 150)
    page.mouse.wheel(0, -300)  # zoom in about the pointer
    # wait for the wheel event to be handled (a condition, not a time: 5 s at most)
    page.wait_for_function(f"window.mecatrail.scale() > {1.3 * scale!r}", timeout=5000)
    zoomed = page.evaluate("window.mecatrail.scale()")
    before = page.evaluate("window.mecatrail.project(0, 0)")
    page.mouse.move(box["x"] + 300, box["y"] + 300)
    page.mouse.down()
    page.mouse.move(box["x"] + 340, box["y"] + 270, steps=4)
    page.mouse.up()
    after = page.evaluate("window.mecatrail.project(0, 0)")
    assert abs(after[0] - before[0] - 40) < 1e-6 and abs(after[1] - before[1] + 30) < 1e-6
    assert page.evaluate("window.mecatrail.scale()") == zoomed  # a pan does not zoom
    page.locator(".mt-fit").click()
    assert page.evaluate("window.mecatrail.scale()") == scale
    assert page.evaluate("window.mecatrail.project(0, 0)") == origin
    assert opened.errors == []


def test_plot_cursor_follows_the_slider(opened, trajectory):
    """The dark cursor line of a plot sits at the current time (margins 56 px left, 12 px
    right) and moves with it."""
    page = opened.page
    plot = page.locator("canvas.mt-plot").first
    width = plot.bounding_box()["width"]
    for t in (1.0, 4.5):
        page.evaluate("t => window.mecatrail.seek(t)", t)
        image = np.asarray(Image.open(io.BytesIO(plot.screenshot())).convert("L"), dtype=int)
        scale = image.shape[1] / width
        x = 56 + t / 6.0 * (width - 68)
        rows = slice(int(30 * scale), int(120 * scale))
        darkest = int(np.argmin(image[rows].mean(axis=0)))
        assert abs(darkest / scale - x) < 2.5, (t, darkest / scale, x)


def test_speed_changes_playback(opened):
    page = opened.page
    _pause(page)
    page.select_option(".mt-speed", "10")
    page.evaluate("window.mecatrail.seek(0); window.mecatrail.play()")
    seen = []
    for _ in range(3):
        page.clock.run_for(100)
        seen.append(float(page.get_attribute("#mecatrail", "data-t")))
    page.evaluate("window.mecatrail.pause()")
    # 10x: 3 s of motion in 0.3 s of the page's time (less the starting frame), steadily
    assert 3.0 - 0.4 <= seen[-1] <= 3.0, seen
    assert seen[0] < seen[1] < seen[2] and abs((seen[2] - seen[1]) - 1.0) < 0.2, seen


def test_time_axis_numbers_leave_room_for_its_label(opened):
    """Each plot's time axis labels its ticks where they do not run into ``t [s]`` at its
    right end (the last tick, t = 6 s, sits right under it and goes unlabelled)."""
    for axis in opened.page.evaluate("window.mecatrail.timeAxes()"):
        label, ticks = axis["label"], axis["ticks"]
        assert label["text"] == "t [s]" and label["w"] > 10
        labelled = [t for t in ticks if t["text"] is not None]
        assert len(labelled) >= 4 and ticks[-1]["t"] == 6.0 and ticks[-1]["text"] is None
        for tick in labelled:
            assert tick["x"] + tick["w"] <= label["x"] - 6, (tick, label)
        for a, b in itertools.pairwise(labelled):
            assert a["x"] + a["w"] < b["x"], (a, b)  # nor into each other
    assert opened.errors == []


def test_hitch_limit_marks_the_readout(opened, trajectory):
    page = opened.page
    row = page.locator('.mt-readout tr[data-name="alpha"]')
    for k in (0, 20, 40, 60, 80, 100, 120):
        page.evaluate("t => window.mecatrail.seek(t)", float(trajectory.t[k]))
        over = abs(trajectory["alpha"][k]) > LIMIT
        assert ("mt-over" in (row.get_attribute("class") or "")) == over, k
    assert opened.errors == []


def test_toggling_a_plot(opened):
    page = opened.page
    assert page.locator("canvas.mt-plot").count() == 2  # rad (alpha), rad/s (wheel rates)
    page.locator('.mt-readout tr[data-name="x_C"] input').check()
    assert page.locator('canvas.mt-plot[data-unit="m"]').count() == 1
    assert opened.errors == []


def test_two_viewers_share_a_notebook(browser, trajectory, tmp_path):
    other = simulate("two-mecanum-trailer", t_end=2.0, dt=0.1)
    notebook = tmp_path / "notebook.html"
    notebook.write_text(
        f"<!DOCTYPE html><html><body>{embed(trajectory, height=700)}"
        f"{embed(other, height=700)}</body></html>"
    )
    opened = Opened_frames(browser, notebook.as_uri())
    try:
        first, second = opened.frames
        first.evaluate("window.mecatrail.seek(1.5)")
        second.evaluate("window.mecatrail.seek(0.5)")
        a = first.evaluate("window.mecatrail.state()")
        b = second.evaluate("window.mecatrail.state()")
        assert a["t"] == 1.5 and b["t"] == 0.5
        assert "phi4" in a and "phi4" not in b  # each frame has its own train
        assert abs(b["x_C"] - expected(other, 0.5)["x_C"]) < 1e-9
        assert opened.errors == []
    finally:
        opened.context.close()


class Opened_frames:
    def __init__(self, browser: Browser, url: str) -> None:
        self.context = browser.new_context(offline=True, viewport={"width": 1200, "height": 900})
        page = self.context.new_page()
        self.errors: list[str] = []
        page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: self.errors.append(str(e)))
        page.goto(url)
        self.frames = [f for f in page.frames if f != page.main_frame]
        assert len(self.frames) == 2
        for frame in self.frames:
            frame.wait_for_function("window.mecatrail && window.mecatrail.ready === true")


def test_reference_path_is_drawn(browser, trajectory, tmp_path):
    """A reference path where nothing else is drawn shows as dark dashes along it, and
    the same place is light on a page without it."""
    x, y = np.full(50, 1.25), np.linspace(0.0, 0.5, 50)  # right of every path
    dark = []
    for name, reference in (("plain", None), ("ref", (x, y))):
        path = write_page(trajectory, tmp_path / f"{name}.html", reference=reference)
        opened = Opened(browser, path.as_uri())
        opened.page.evaluate("window.mecatrail.seek(0)")
        shot = _shot(opened.page)
        dpr = opened.page.evaluate("window.devicePixelRatio")
        pixels = [
            opened.page.evaluate("p => window.mecatrail.project(p[0], p[1])", [1.25, float(v)])
            for v in np.linspace(0.05, 0.45, 200)
        ]
        values = [shot[int(py * dpr), int(px * dpr)].sum() for px, py in pixels]
        dark.append(np.mean(np.array(values) < 300))
        assert opened.errors == []
        opened.close()
    assert dark[0] < 0.05 and dark[1] > 0.4, dark


def _colour(page: Page, shot: np.ndarray, dpr: float, x: float, y: float) -> np.ndarray:
    """The screenshot's colour at the world point ``(x, y)``."""
    px, py = page.evaluate("p => window.mecatrail.project(p[0], p[1])", [x, y])
    return shot[int(py * dpr), int(px * dpr), :3]


def test_map_is_drawn(browser, trajectory, tmp_path):
    """A map's obstacle where nothing else is drawn fills its place grey (its hole stays
    white), and the same place is white on a page without the map."""
    import shapely

    from mecatrail.world.maps import WorldMap

    block = shapely.box(1.15, 0.0, 1.35, 0.5).difference(shapely.box(1.2, 0.35, 1.3, 0.45))
    world = WorldMap((block,), ("block",), shapely.box(-2.0, -2.0, 3.0, 3.0))
    found = []
    for name, shown in (("plain", None), ("map", world)):
        path = write_page(trajectory, tmp_path / f"{name}.html", map=shown)
        opened = Opened(browser, path.as_uri())
        opened.page.evaluate("window.mecatrail.seek(0)")
        shot = _shot(opened.page).astype(int)
        dpr = opened.page.evaluate("window.devicePixelRatio")

        found.append(tuple(_colour(opened.page, shot, dpr, 1.25, y) for y in (0.15, 0.40)))
        assert opened.errors == []
        opened.close()
    (plain_inside, _), (inside, hole) = found
    assert plain_inside.min() > 230  # white without the map
    assert 130 < inside.mean() < 190 and np.ptp(inside) < 8  # grey obstacle
    assert hole.min() > 230  # the hole is open


def test_screenshot_for_the_docs(browser, tmp_path):
    """The picture in docs/viewer.md: the paper's four-wheel robot with trailer."""
    traj = simulate("four-mecanum-trailer", t_end=10.0, dt=0.02)
    path = write_page(traj, tmp_path / "docs.html", hitch_limit=1.4)
    opened = Opened(browser, path.as_uri())
    opened.page.evaluate("window.mecatrail.seek(3.2)")
    shot = tmp_path / "viewer.png"
    opened.page.screenshot(path=str(shot), full_page=True)
    assert opened.errors == []
    opened.close()
    image = Image.open(shot)
    assert image.width >= 1000 and len(np.unique(np.asarray(image.convert("L")))) > 20
    if os.environ.get("MECATRAIL_WRITE_DOCS"):
        shutil.copy(shot, DOCS / "viewer.png")
