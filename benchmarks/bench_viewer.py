"""Benchmark of the viewer page (issue 13): size, time to write, time to interactive.

A 60 s run at 100 Hz (6,001 samples) of a three-trailer train (22 coordinates). Each figure
is measured beside a baseline in the same run, and the ratio is reported:

* **write**: ``write_page`` (warm: second and later calls, best of 5) against writing the
  same samples as JSON with ``Trajectory.to_json`` (the plain data dump);
* **interactive**: in Debian's headless Chromium through Playwright, from navigation start
  to the moment the viewer has drawn its first frame and set ``window.mecatrail.ready``
  (``readyAt``, the page's own ``performance.now()``), against a page that holds the same
  data blob and only decodes it (the least any viewer must do); median of 5 loads;
* **size** of the page against the size of the JSON dump;
* with ``--gif``: ``mecatrail animate``'s GIF of 201 frames of the same run, for scale.

Run::

    .venv/bin/python benchmarks/bench_viewer.py [--gif]
"""

from __future__ import annotations

import argparse
import base64
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from mecatrail.bench.timing import best
from mecatrail.model import parts
from mecatrail.present.viewer import write_page
from mecatrail.simulation.simulator import simulate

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


def three_trailers():
    """The README's three-trailer train behind a four-wheel Mecanum robot."""
    robot = parts.four_mecanum(roller_angle="delta")
    values = {"R_C": 0.06, "rho": 0.2, "l_C": 0.18, "delta": 0.5236, "b_C": 0.3}
    for k in (1, 2, 3):
        values |= {f"l_S{k}": 0.1, f"R_S{k}": 0.04, f"b_S{k}": 0.25}
    values |= {"b_T2": 0.12, "b_T3": 0.1}
    return parts.train(robot, parts.trailers(3), values, "three-trailers")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gif", action="store_true", help="also time the GIF of animate")
    args = parser.parse_args()
    train = three_trailers()
    start = time.perf_counter()
    trajectory = simulate(
        train,
        {"phi1_dot": "4 + 2*sin(0.3*t)", "phi2_dot": "6*cos(0.2*t)", "phi3_dot": 5},
        initial={"alpha1": 0.3},
        t_end=60.0,
        dt=0.01,
    )
    print(f"simulate: {time.perf_counter() - start:.1f} s, {trajectory.t.size} samples, "
          f"{len(trajectory.coordinates)} coordinates")  # fmt: skip
    out = Path(tempfile.mkdtemp(prefix="bench-viewer-"))
    page = out / "page.html"
    write_page(trajectory, page)  # cold: imports, first geometry
    t_page = best(lambda: write_page(trajectory, page), 5)
    t_json = best(lambda: trajectory.to_json(out / "dump.json"), 5)
    size_page = page.stat().st_size
    size_json = (out / "dump.json").stat().st_size
    print(f"write page (warm, best of 5): {t_page:.3f} s; to_json baseline {t_json:.3f} s; "
          f"ratio {t_page / t_json:.2f}")  # fmt: skip
    print(f"page size: {size_page / 1e6:.2f} MB; JSON dump {size_json / 1e6:.2f} MB; "
          f"ratio {size_page / size_json:.2f}")  # fmt: skip

    blob = base64.b64encode(np.ascontiguousarray(trajectory.table().T).tobytes()).decode()
    baseline = out / "baseline.html"
    baseline.write_text(
        "<!DOCTYPE html><html><body><div id=r></div><script>"
        f'var b = atob("{blob}"), u = new Uint8Array(b.length);'
        "for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);"
        "var f = new Float64Array(u.buffer);"
        "window.mecatrail = {ready: true, readyAt: performance.now()};"
        "</script></body></html>"
    )
    from playwright.sync_api import sync_playwright

    loads: dict[str, list[float]] = {"page": [], "baseline": []}
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
        context = browser.new_context(offline=True, viewport={"width": 1200, "height": 950})
        for _ in range(5):
            for name, path in (("page", page), ("baseline", baseline)):
                tab = context.new_page()
                tab.goto(path.as_uri())
                tab.wait_for_function("window.mecatrail && window.mecatrail.ready === true")
                loads[name].append(tab.evaluate("window.mecatrail.readyAt") / 1000)
                tab.close()
        version = browser.version
        browser.close()
    ready = statistics.median(loads["page"])
    base = statistics.median(loads["baseline"])
    print(f"interactive in Chromium {version} (median of 5): {ready:.3f} s; "
          f"decode-only baseline {base:.3f} s; ratio {ready / base:.2f}")  # fmt: skip
    if args.gif:
        from mecatrail.present.animation import animate

        start = time.perf_counter()
        animate(trajectory, out / "run.gif", max_frames=201, fps=20, speed=60 / 10)
        t_gif = time.perf_counter() - start
        print(f"GIF of 201 frames (animate): {t_gif:.1f} s; page/GIF {t_page / t_gif:.4f}")


if __name__ == "__main__":
    main()
