"""The report page in a real browser: headless Chromium (Debian's ``chromium``, driven by
Playwright's sync API) loads the page, the slider is moved, and the displayed frame changes:
its ``<img>`` source, its index, the time shown, the timeline's cursor and the pixels of the
screenshot of the player. The screenshots are kept as test artefacts: under
``$NONPREHENSILE_TEST_ARTIFACTS`` when it names a folder, else under the test's ``tmp_path``
(the path is printed; ``pytest -s`` shows it).

Skipped, saying why, where no Chromium binary is found (``chromium``, ``chromium-browser``,
``/usr/bin/chromium``; ``$CHROMIUM`` names another) or Playwright is not installed.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from nonprehensile.viz.report import build_report

pytestmark = pytest.mark.slow  # see `make check`: the quick tier leaves these out


def _chromium() -> str | None:
    given = os.environ.get("CHROMIUM")
    if given:
        return given if os.access(given, os.X_OK) else None
    for name in ("chromium", "chromium-browser", "/usr/bin/chromium"):
        found = shutil.which(name)
        if found:
            return found
    return None


@pytest.fixture(scope="module")
def browser():
    exe = _chromium()
    if exe is None:
        pytest.skip("no Chromium binary found (install Debian's chromium: apt-get install chromium; "
                    "or set CHROMIUM=/path/to/chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with sync_api.sync_playwright() as pw:
        try:
            b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"], headless=True)
        except Exception as exc:  # a binary Playwright cannot drive: say so, do not fail the suite
            pytest.skip(f"Playwright could not start {exe}: {str(exc).splitlines()[0]}")
        yield b
        b.close()


@pytest.fixture
def artefacts(tmp_path) -> Path:
    where = os.environ.get("NONPREHENSILE_TEST_ARTIFACTS")
    folder = Path(where) / "report_browser" if where else tmp_path / "artefacts"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.fixture(scope="module")
def page_file(tmp_path_factory):
    from nonprehensile.output import write_json, write_text
    from nonprehensile.planning.hybrid.planner import plan_hybrid

    d = tmp_path_factory.mktemp("report")
    write_json(d / "hybrid.json", plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    rep = build_report(d / "hybrid.json", max_frames=12, dpi=50)
    write_text(d / "report.html", rep.html)
    return d / "report.html", rep


def _move_slider(page, index: int) -> None:
    # as a user's drag ends: the value set, then the events a range input fires
    page.eval_on_selector("#slider", """(el, i) => {
        el.value = String(i);
        el.dispatchEvent(new Event('input', {bubbles: true}));
        el.dispatchEvent(new Event('change', {bubbles: true}));
    }""", index)


def _pixels(png: bytes):
    from PIL import Image

    return Image.open(io.BytesIO(png)).convert("RGB")


def test_the_frame_changes_as_the_slider_moves(browser, page_file, artefacts):
    from PIL import ImageChops

    path, rep = page_file
    page = browser.new_page(viewport={"width": 1000, "height": 1200})
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    requests: list[str] = []
    page.on("request", lambda req: requests.append(req.url))
    page.goto(path.resolve().as_uri())
    page.wait_for_selector("#frame")
    assert page.title() == rep.title

    player = page.locator("#player")
    first_src = page.get_attribute("#frame", "src")
    assert page.get_attribute("#frame", "data-index") == "0"
    assert page.text_content("#time").startswith(f"t = {rep.frame_times[0]:.3f} s (1/12)")
    shot0 = player.screenshot(path=str(artefacts / "slider_0.png"))

    last = rep.n_frames - 1
    _move_slider(page, last)
    assert page.get_attribute("#frame", "data-index") == str(last)
    assert page.get_attribute("#frame", "src") != first_src
    assert page.text_content("#time").startswith(f"t = {rep.frame_times[last]:.3f} s (12/12)")
    assert float(page.get_attribute("#cursor", "x1")) == pytest.approx(1000.0)
    shot1 = player.screenshot(path=str(artefacts / "slider_last.png"))
    diff = np.asarray(ImageChops.difference(_pixels(shot0), _pixels(shot1)))
    changed = int(np.count_nonzero(diff.max(axis=2) > 40))
    assert changed > 500, changed  # the block, palm, forces and text moved on the screen

    # the keyboard moves it too: one step left from the end
    page.focus("#slider")
    page.keyboard.press("ArrowLeft")
    assert page.get_attribute("#frame", "data-index") == str(last - 1)

    # play runs through the frames to the end and stops there
    _move_slider(page, 0)
    page.click("#play")
    page.wait_for_function(f"document.getElementById('frame').dataset.index === '{last}'", timeout=10_000)
    page.wait_for_function("document.getElementById('play').textContent === 'play'", timeout=5_000)
    page.screenshot(path=str(artefacts / "report_page.png"), full_page=True)
    print(f"\nreport browser screenshots: {artefacts}")
    assert errors == []
    assert all(u.startswith(("file:", "data:")) for u in requests), requests  # nothing from the network
    page.close()
