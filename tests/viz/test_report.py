"""The HTML report (viz/report.py): one self-contained page with the summary, the frames under
a slider, the mode timeline and the plots; small; nothing fetched."""

from __future__ import annotations

import base64
import html.parser
import io
import json

import pytest

from nonprehensile.viz.report import build_report, png_data_uri


@pytest.fixture(scope="module")
def plan_files(tmp_path_factory):
    from nonprehensile.output import write_json
    from nonprehensile.planning.hybrid.planner import plan_hybrid
    from nonprehensile.planning.registry import plan

    d = tmp_path_factory.mktemp("plans")
    write_json(d / "grasp.json", plan("grasp-8.2", seed=0, keep_tree=True).to_json_dict(include_tree=True))
    write_json(d / "hybrid.json", plan_hybrid("grasp-roll-8.3", seed=0).to_json_dict())
    return d


class _Page(html.parser.HTMLParser):
    """Every tag's attributes, and the scripts' text."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict]] = []
        self.scripts: list[tuple[dict, str]] = []
        self._in_script: dict | None = None

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag == "script":
            self._in_script = dict(attrs)

    def handle_data(self, data):
        if self._in_script is not None:
            self.scripts.append((self._in_script, data))

    def handle_endtag(self, tag):
        if tag == "script":
            self._in_script = None


def _parse(text: str) -> _Page:
    page = _Page()
    page.feed(text)
    return page


@pytest.fixture(scope="module")
def hybrid_report(plan_files):
    return build_report(plan_files / "hybrid.json")  # the defaults


def test_the_page_is_self_contained_and_holds_every_part(hybrid_report):
    rep = hybrid_report
    page = _parse(rep.html)
    tags = [t for t, _ in page.tags]
    # nothing to fetch: no link, no external script or frame, every picture a data URI
    assert "link" not in tags and "iframe" not in tags
    assert all("src" not in a for t, a in page.tags if t == "script")
    srcs = [a["src"] for t, a in page.tags if t == "img"]
    assert srcs and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert "http://" not in rep.html and "https://" not in rep.html.replace("http://www.w3.org", "")
    # the slider, the play button, the frame, the timeline with its cursor
    attrs = {a.get("id"): (t, a) for t, a in page.tags if a.get("id")}
    assert attrs["slider"][0] == "input" and attrs["slider"][1]["type"] == "range"
    assert attrs["slider"][1]["max"] == str(rep.n_frames - 1)
    assert attrs["play"][0] == "button" and attrs["frame"][0] == "img" and "cursor" in attrs
    data = json.loads(next(text for a, text in page.scripts if a.get("id") == "frames-data"))
    assert len(data["frames"]) == len(data["times"]) == rep.n_frames == 90
    assert len(set(data["frames"])) == 90  # every frame differs: the block moves
    assert data["times"] == list(rep.frame_times)
    # the summary
    for text in ("grasp-roll-8.3", "FF -&gt; FN", "separation_B", "smallest normal force", "open-loop replay",
                 "success"):
        assert text in rep.html, text
    # the plots: states, inputs, forces (viz.time_plots) and the paths by mode
    captions = [a["alt"] for t, a in page.tags if t == "img" and "plot" in a.get("class", "")]
    assert [c.split(":")[0] for c in captions] == ["States", "Palm inputs", "Contact forces", "Paths"]


def test_a_plan_with_a_tree_gets_its_tree(plan_files):
    rep = build_report(plan_files / "grasp.json", max_frames=3, dpi=40)
    assert rep.kind == "plan" and "The planning tree and the path" in rep.html
    assert "grasp (FF)" in rep.html and "largest |f| / (mu N)" in rep.html


def test_the_default_page_stays_small_and_plays_a_short_plan_slowly(hybrid_report):
    rep = hybrid_report
    # 90 frames over the plan's 1.12 s (89 / 1.12 s per second of plan time), played 30 a second
    assert rep.n_frames == 90 and rep.frame_times[-1] == pytest.approx(1.12)
    assert "79.5 per second of the motion; play shows 30 a second (0.378 x real time)" in rep.html
    assert len(rep.html.encode()) < 3_000_000


def test_frames_are_palette_pngs():
    from PIL import Image

    buf = io.BytesIO()
    Image.new("RGB", (8, 8), (10, 200, 30)).save(buf, format="PNG")
    uri = png_data_uri(buf.getvalue())
    img = Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1])))
    assert img.mode == "P" and img.convert("RGB").getpixel((3, 3)) == (10, 200, 30)


def test_a_file_that_is_neither_is_refused_in_one_line(tmp_path):
    f = tmp_path / "x.json"
    f.write_text('{"format": "gcode"}')
    with pytest.raises(ValueError, match=r"x.json: format: unknown plan format 'gcode'"):
        build_report(f)


def test_a_plan_without_steps_gets_its_summary_and_no_animation(tmp_path):
    from nonprehensile.output import write_json
    from nonprehensile.planning.registry import plan
    from nonprehensile.viz.animation import NothingToAnimate, load_motion

    f = tmp_path / "empty.json"
    write_json(f, plan("grasp-8.2", seed=0, max_samples=5, keep_tree=False).to_json_dict())
    with pytest.raises(NothingToAnimate, match=r"empty.json: path: the plan has no steps \(nothing to animate\)"):
        load_motion(f)
    rep = build_report(f)
    assert rep.n_frames == 0 and "The plan has no steps" in rep.html and 'type="range"' not in rep.html
    assert "<th>success</th><td>no</td>" in rep.html and "<th>status</th><td>approximate</td>" in rep.html


def test_an_execution_gets_its_outcome_and_its_plans_margins_in_its_world(plan_files, tmp_path):
    from nonprehensile.control.execute import execute
    from nonprehensile.model import Params
    from nonprehensile.output import write_json
    from nonprehensile.planning.plan_file import load_plan

    plan = load_plan(plan_files / "hybrid.json")
    world = Params(**{**plan.params.model_dump(), "mu": 1.2})
    run = execute(plan, world=world, camera=None, hold_s=0.2, seed=0)
    (tmp_path / "run").mkdir()
    write_json(tmp_path / "run" / "execution.json",
               {"plan": str(plan_files / "hybrid.json"), **run.summary(), "camera": None,
                "world": {"mu": 1.2, "m": world.m, "mu_scale": 0.8, "m_scale": 1.0},
                "trajectory": run.to_json_dict()["trajectory"]})
    rep = build_report(tmp_path / "run" / "execution.json", max_frames=3, dpi=30)
    assert rep.kind == "execution" and rep.n_frames == 3
    assert "<th>camera</th><td>none (the controller sees the true state)</td>" in rep.html
    assert "FF -&gt; FN (planned FF -&gt; FN)" in rep.html
    assert "<th>world</th><td>mu 1.200 (x0.800)" in rep.html
    assert "largest |f| / (mu N) (in the execution&#x27;s world)</th>" in rep.html and "of 1.2)" in rep.html
    held = "yes" if run.mode_sequence_held else "no"
    assert f"<th>success (the planned mode sequence held)</th><td>{held}</td>" in rep.html
