"""One self-contained HTML page of a plan, an execution or a simulation (summary, animation,
timeline, plots) or of a study's results store (its summary, plots and runs).

:func:`build_report` reads a plan file (``plan --out``, single- or multi-mode) or an execution
file (``execute --out DIR``'s ``execution.json``) or a simulation file (``simulate --out``:
its summary and its animation, the object drawn as its own outline) and returns a :class:`Report` whose ``html``
needs nothing but a browser: the pictures are PNG data URIs, the style and the script are
inline, nothing is fetched.  The page holds

* the summary: the task, the planner and seed, the status, the mode sequence, the times and
  the contact margins (:func:`nonprehensile.planning.margins.plan_margins`; an execution's plan
  in the execution's world), and the outcome;
* the animation (:mod:`nonprehensile.viz.animation`) as frames, shown one at a time under a
  time slider (``<input type="range" id="slider">``) with a play/pause button (``#play``);
  the image ``#frame`` carries the frame's index in ``data-index``;
* the mode timeline, an inline SVG whose cursor follows the slider;
* the plots: the states, the palm inputs and the contact forces against the cone limits
  (:mod:`nonprehensile.viz.time_plots`), the paths by mode (a multi-mode plan), the tree (a
  plan file that holds one).

A results store (``experiment ... --results FILE.sqlite``) gets, for each of its studies,
the definition, the summary and the plots (:mod:`nonprehensile.studies`, from the stored rows
alone) and the table of its runs (:func:`build_study_report`).

The page stays a few MB: at most ``max_frames`` frames, drawn at ``dpi`` and stored with a
64-colour palette.

Examples
--------
>>> import json, os, tempfile
>>> from nonprehensile.planning.registry import plan
>>> d = tempfile.mkdtemp(); f = os.path.join(d, "plan.json")
>>> with open(f, "w") as fh:
...     json.dump(plan("grasp-8.2", seed=0, keep_tree=False).to_json_dict(), fh)
>>> rep = build_report(f, max_frames=5)
>>> rep.kind, rep.n_frames, rep.html.startswith("<!DOCTYPE html>"), "http" in rep.html.split("<body")[1]
('plan', 5, True, False)
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Report", "build_report", "build_study_report", "figure_png", "png_data_uri", "REPORT_MAX_FRAMES", "REPORT_DPI"]

#: frames in a report's animation, at most (each ~15-30 kB)
REPORT_MAX_FRAMES = 90
#: frames per second of motion time in a report, by default: as many as the frames allow, within these
MIN_FPS, MAX_FPS = 30.0, 240.0
#: the page plays at most this many frames per second of wall time (slow motion beyond)
PLAY_FPS = 30.0
#: resolution of the report's pictures
REPORT_DPI = 80


@dataclass(frozen=True)
class Report:
    """A built report: the page, its kind (``"plan"``, ``"hybrid plan"``, ``"execution"``),
    its title, the number of animation frames and the frames' times."""

    html: str
    kind: str
    title: str
    n_frames: int
    frame_times: tuple[float, ...]


def png_data_uri(png: bytes, *, colors: int | None = 64) -> str:
    """A ``data:image/png;base64,...`` URI of ``png``, re-encoded with a ``colors``-colour
    palette (``None``: as given) to keep the page small.

    Examples
    --------
    >>> import io
    >>> from PIL import Image
    >>> buf = io.BytesIO(); Image.new("RGB", (4, 4), "red").save(buf, format="PNG")
    >>> png_data_uri(buf.getvalue())[:22]
    'data:image/png;base64,'
    """
    if colors is not None:
        from PIL import Image

        img = Image.open(io.BytesIO(png)).convert("RGB").quantize(colors=colors, dither=Image.Dither.NONE)
        buf = io.BytesIO()
        img.save(buf, format="PNG", compress_level=9)
        png = buf.getvalue()
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii")


def figure_png(fig: Any, dpi: float = REPORT_DPI) -> bytes:
    """A matplotlib figure as PNG bytes (then closed, if pyplot holds it)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    try:
        import matplotlib.pyplot as plt

        plt.close(fig)
    except Exception:  # pragma: no cover - a figure pyplot does not know
        pass
    return buf.getvalue()


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _num(x: Any, fmt: str = ".4g", unit: str = "") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:{fmt}}{(' ' + unit) if unit else ''}"


# ----------------------------------------------------------------------------- summary

def _margin_rows(plan: Any, params: Any = None) -> list[tuple[str, str]]:
    from nonprehensile.planning.margins import plan_margins

    m = plan_margins(plan, params)
    where = "" if params is None else " (in the execution's world)"
    share = None if m.min_normal_fraction is None else 100 * m.min_normal_fraction
    return [
        (f"smallest normal force{where}", f"{_num(m.min_normal_N, '.3g', 'N')} ({_num(share, '.1f')} % of m g)"),
        (f"largest |f| / (mu N){where}",
         f"{_num(m.max_friction_ratio, '.3f')} (needs mu >= {_num(m.mu_needed, '.3f')} of {m.mu:.3g})"),
        ("points where the model is not consistent", str(m.n_inconsistent)),
    ]


def _plan_rows(plan: Any) -> list[tuple[str, str]]:
    from nonprehensile.planning.plan import as_plan

    plan = as_plan(plan)
    d = plan.diagnostics
    rows = [("task", plan.task or "(none)"), ("planner", f"{plan.planner}, seed {plan.seed}"),
            ("status", str(plan.status.value))]
    if plan.multi_mode:
        rows.append(("mode sequence", " -> ".join(plan.sequence) if plan.sequence else "(not solved)"))
        rows.append(("segments", "; ".join(f"{s.combination} ({s.mode}) {s.path.n_steps} steps, "
                                           f"{s.path.times[-1] - s.path.times[0]:.3f} s, {s.samples} samples"
                                           for s in plan.segments)))
        rows.append(("jumps", "; ".join(f"t = {j.t:.3f} s {j.source} -> {j.target} ({j.guard}"
                                        f"{', impact' if j.impact else ''})" for j in plan.jumps) or "none"))
        dur = sum(s.path.times[-1] - s.path.times[0] for s in plan.segments)
        rows.append(("duration", f"{dur:.3f} s"))
        rows.append(("planning", f"{d.time_s:.3f} s (+ {d.compile_time_s:.1f} s compiling kernels)"))
        if plan.replay is not None:
            rows.append(("open-loop replay", "matched" if plan.replay.ok else f"diverged: {plan.replay.reason}"))
    else:
        (seg,) = plan.segments
        combos = " -> ".join(dict.fromkeys(seg.path.combinations))
        rows.append(("mode", f"{seg.mode} ({combos})"))
        rows.append(("duration", f"{seg.path.times[-1] - seg.path.times[0]:.3f} s, {seg.path.n_steps} steps of "
                                 f"{seg.dt:g} s"))
        rows.append(("planning", f"{d.samples} samples in {d.time_s:.3f} s (+ {d.compile_time_s:.1f} s "
                                 f"compiling kernels); goal distance {d.goal_distance:.4f}"))
    rows.extend(_margin_rows(plan))
    if plan.step_times.size:
        from nonprehensile.planning.cost import plan_cost

        c = plan_cost(plan)
        rows.append((f"cost ({c.objective})", c.summary()))
    rows.append(("success", "yes" if plan.status else "no"))  # both statuses are truthy only when solved
    return rows


def _execution_rows(data: dict, world_params: Any) -> list[tuple[str, str]]:
    plan = data["_plan"]
    world = data.get("world") or {}
    rows = [("plan", f"{data.get('_plan_path')} (task {plan.task or '(none)'})"),
            ("loop", "closed loop" if data.get("feedback") else "open loop"),
            ("world", f"mu {_num(world.get('mu'), '.3f')} (x{_num(world.get('mu_scale'), '.3f')}), "
                      f"m {_num(None if world.get('m') is None else 1e3 * world['m'], '.1f', 'g')} "
                      f"(x{_num(world.get('m_scale'), '.3f')})")]
    draw = data.get("draw")
    if isinstance(draw, dict):
        rows.append(("draw", ", ".join(f"{k} {v}" for k, v in draw.items())))
    cam = data.get("camera")
    try:
        camera = (f"{float(cam['rate_hz']):g} Hz, {1e3 * float(cam['sigma_position_m']):g} mm / "
                  f"{math.degrees(float(cam['sigma_angle_rad'])):g} deg noise, {int(cam['latency_frames'])} "
                  f"frame(s) late")
    except (KeyError, TypeError, ValueError):
        camera = ", ".join(f"{k} {v}" for k, v in cam.items()) if isinstance(cam, dict) else str(cam)
    rows.append(("camera", "none (the controller sees the true state)" if cam is None else camera))
    seq, planned = data.get("mode_sequence") or [], data.get("planned_sequence") or []
    rows.append(("modes", f"{' -> '.join(map(str, seq))} (planned {' -> '.join(map(str, planned))})"))
    for key, label, scale, unit in (("transition_time_s", "transition", 1.0, "s"),
                                    ("balance_time_s", "balanced after the transition", 1.0, "s"),
                                    ("max_tracking_error_m", "largest tracking error", 1e3, "mm"),
                                    ("final_error", "final error", 1e3, "mm")):
        v = data.get(key)
        rows.append((label, _num(None if not isinstance(v, (int, float)) else v * scale, ".3f", unit)))
    rows.extend(_margin_rows(plan, world_params))
    held = data.get("mode_sequence_held")
    rows.append(("success (the planned mode sequence held)", "yes" if held is True else "no"))
    return rows


# ------------------------------------------------------------------------------- plots

def _simulation_rows(data: dict, motion: Any) -> list[tuple[str, str]]:
    p = motion.params
    polygon = p.polygon or {"name": "rectangle"}
    shape = polygon.get("name") or f"{len(p.shape.vertices)} given vertices"
    events = data["trajectory"].get("events") or []
    return [("scenario", str(data.get("scenario", "(none)"))),
            ("object", f"{shape}: {p.shape.n_faces} faces, m {1e3 * p.m:.4g} g, I_o {p.I_o:.4g} kg m^2, mu {p.mu:g}"),
            ("simulated", f"{motion.duration:.3f} s, termination: {data.get('termination', '(not recorded)')}"),
            ("events", f"{len(events)} ({sum(1 for e in events if e.get('impact'))} impacts); "
                       f"faces {', '.join(str(f) for f in dict.fromkeys(motion.faces.tolist()))}"),
            ("final combination", str(motion.combinations[-1]))]


def _plots(source: Any, kind: str, dpi: float, params: Any = None,
           plan_path: Any = None) -> tuple[list[tuple[str, str]], list[str]]:
    """(caption, data URI) of every plot the source has, and the plots that could not be drawn
    (one line each, said on the page). ``source``: the plan, or an execution file's path (with
    ``plan_path``, the plan it ran where given)."""
    from nonprehensile.viz.time_plots import plot_forces, plot_inputs, plot_states, time_series

    out: list[tuple[str, str]] = []
    missing: list[str] = []
    if isinstance(source, str):  # an execution file: read once, with the plan the report shows
        try:
            source = time_series(source, plan_path=plan_path)
        except ValueError as exc:
            return out, [f"{name}: {str(exc).splitlines()[0]}" for name in ("States", "Palm inputs",
                                                                            "Contact forces")]

    def add(caption: str, draw: Any) -> None:
        try:
            fig = draw()
        except ValueError as exc:  # data the plot cannot show (e.g. an execution ending on NaN)
            missing.append(f"{caption.split(':')[0]}: {str(exc).splitlines()[0]}")
            return
        out.append((caption, png_data_uri(figure_png(fig, dpi))))

    add("States: the object's pose and the palm's against time, combinations shaded, jumps marked.",
        lambda: plot_states(source))
    add("Palm inputs: the accelerations held over each step against the sampled box, and the palm's "
        "speeds against the task's limits.", lambda: plot_inputs(source))
    add("Contact forces: the normal forces with the planner's floor, and |f| of the contacts that must "
        "not slip against the cone limit mu N and the planner's mu (1 - e) N.",
        lambda: plot_forces(source, params=params))
    if kind == "hybrid plan":
        from nonprehensile.viz.hybrid_plan import plot_hybrid_plan

        add("Paths: the object's (solid) and the palm's (dashed) by mode, and the object's angle against "
            "time; the jumps marked.", lambda: plot_hybrid_plan(source))
    if kind == "plan" and source.segments[0].tree is not None:
        from nonprehensile.viz.tree import plot_tree

        add("The planning tree and the path (configuration, velocity and angle), with the goal box and "
            "the workspace.", lambda: plot_tree(source))
    return out, missing


# ------------------------------------------------------------------------------- page

def _timeline_svg(motion: Any) -> str:
    from matplotlib.colors import to_hex

    from nonprehensile.model.constants import MODE_OF
    from nonprehensile.viz.animation import _mode_colors

    colors = _mode_colors()
    t0, dur = motion.start, max(motion.duration, 1e-9)

    def x(t: float) -> float:
        return 1000.0 * (t - t0) / dur

    parts = []
    for a, b, comb in motion.runs():
        c = to_hex(colors[MODE_OF[comb]])
        parts.append(f'<rect x="{x(a):.2f}" y="0" width="{max(x(b) - x(a), 0.5):.2f}" height="30" fill="{c}" '
                     f'fill-opacity="0.6"><title>{_e(comb)} ({_e(MODE_OF[comb])}) {a:.3f}-{b:.3f} s</title></rect>')
        if x(b) - x(a) > 60:
            parts.append(f'<text x="{0.5 * (x(a) + x(b)):.2f}" y="20" text-anchor="middle" font-size="13">'
                         f'{_e(comb)} {_e(MODE_OF[comb])}</text>')
    for tj, impact in motion.jumps:
        dash = "" if impact else ' stroke-dasharray="4 3"'
        parts.append(f'<line x1="{x(tj):.2f}" x2="{x(tj):.2f}" y1="0" y2="30" stroke="black"{dash}/>')
    parts.append('<line id="cursor" x1="0" x2="0" y1="0" y2="30" stroke="black" stroke-width="3"/>')
    ticks = np.linspace(t0, motion.end, 6)
    for t in ticks:
        parts.append(f'<text x="{x(t):.2f}" y="46" text-anchor="middle" font-size="12">{t:.2f}</text>')
    return (f'<svg id="timeline" viewBox="-30 0 1060 50" preserveAspectRatio="none" '
            f'data-start="{t0!r}" data-duration="{dur!r}" role="img" aria-label="mode timeline">'
            + "".join(parts) + "</svg>")


_CSS = """
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 980px; color: #222; }
h1 { font-size: 1.35em; margin-bottom: 0.2em; } h2 { font-size: 1.1em; margin-top: 1.6em; }
table.summary { border-collapse: collapse; font-size: 0.92em; }
table.summary th { text-align: left; padding: 2px 14px 2px 0; vertical-align: top; font-weight: 600; }
table.summary td { padding: 2px 0; }
#player { display: inline-block; }
#frame { display: block; border: 1px solid #ccc; width: 640px; max-width: 100%; }
.controls { display: flex; align-items: center; gap: 0.8em; margin: 0.5em 0; }
#slider { flex: 1; } #time { font-family: monospace; min-width: 10em; }
#timeline { width: 100%; height: 50px; display: block; }
figure { margin: 1em 0; } figcaption { font-size: 0.9em; color: #555; }
img.plot { max-width: 100%; border: 1px solid #eee; }
.muted { color: #666; font-size: 0.85em; }
"""

_JS = """
(function () {
  const data = JSON.parse(document.getElementById('frames-data').textContent);
  const frames = data.frames, times = data.times, rate = data.rate;
  const img = document.getElementById('frame'), slider = document.getElementById('slider');
  const label = document.getElementById('time'), play = document.getElementById('play');
  const cursor = document.getElementById('cursor'), svg = document.getElementById('timeline');
  const t0 = parseFloat(svg.dataset.start), dur = parseFloat(svg.dataset.duration);
  let timer = null;
  function show(i) {
    i = Math.max(0, Math.min(frames.length - 1, Math.round(i)));
    img.src = frames[i];
    img.dataset.index = String(i);
    if (String(slider.value) !== String(i)) slider.value = String(i);
    label.textContent = 't = ' + times[i].toFixed(3) + ' s (' + (i + 1) + '/' + frames.length + ')';
    const x = 1000 * (times[i] - t0) / dur;
    cursor.setAttribute('x1', x); cursor.setAttribute('x2', x);
  }
  function stop() { if (timer !== null) { clearInterval(timer); timer = null; } play.textContent = 'play'; }
  function start() {
    if (Number(slider.value) >= frames.length - 1) show(0);
    play.textContent = 'pause';
    timer = setInterval(function () {
      const i = Number(slider.value) + 1;
      if (i >= frames.length) { stop(); return; }
      show(i);
    }, 1000 / rate);
  }
  slider.addEventListener('input', function () { stop(); show(Number(slider.value)); });
  slider.addEventListener('change', function () { show(Number(slider.value)); });
  play.addEventListener('click', function () { if (timer === null) start(); else stop(); });
  show(0);
})();
"""


def _page(title: str, subtitle: str, rows: list[tuple[str, str]], anim_html: str, plots: list[tuple[str, str]],
          missing: list[str], version: str) -> str:
    summary = "".join(f"<tr><th>{_e(k)}</th><td>{_e(v)}</td></tr>" for k, v in rows)
    figs = "".join(f'<figure><img class="plot" alt="{_e(c)}" src="{uri}"><figcaption>{_e(c)}</figcaption></figure>'
                   for c, uri in plots) or '<p class="muted">No plots for this file.</p>'
    figs += "".join(f'<p class="muted">Not drawn: {_e(m)}</p>' for m in missing)
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_e(title)}</title><style>{_CSS}</style></head>\n<body>\n"
            f"<h1>{_e(title)}</h1><p class=\"muted\">{_e(subtitle)}</p>\n"
            f"<h2>Summary</h2><table class=\"summary\">{summary}</table>\n"
            f"{anim_html}\n<h2>Plots</h2>{figs}\n"
            f"<p class=\"muted\">Made by nonprehensile {_e(version)} from the file's data only; "
            f"this page fetches nothing.</p>\n</body></html>\n")


def _animation_html(motion: Any, *, max_frames: int, dpi: float, fps: float) -> tuple[str, tuple[float, ...]]:
    from nonprehensile.viz.animation import Animator, frame_rate, frame_times

    times = frame_times(motion, fps=fps, max_frames=max_frames)
    anim = Animator(motion, dpi=dpi)
    try:
        frames = [png_data_uri(anim.png(float(t))) for t in times]
    finally:
        anim.close()
    rate = frame_rate(motion, fps, max_frames)
    play = min(rate, PLAY_FPS)
    payload = json.dumps({"frames": frames, "times": [float(t) for t in times], "rate": play}).replace("</", "<\\/")
    n = len(frames)
    body = (f"<h2>Animation</h2><div id=\"player\">"
            f"<img id=\"frame\" alt=\"animation frame\" data-index=\"0\" src=\"{frames[0]}\">"
            f"<div class=\"controls\"><button id=\"play\" type=\"button\">play</button>"
            f"<input id=\"slider\" type=\"range\" min=\"0\" max=\"{n - 1}\" step=\"1\" value=\"0\" "
            f"aria-label=\"time\"><span id=\"time\"></span></div></div>"
            f"<h2>Mode timeline</h2>{_timeline_svg(motion)}"
            f"<p class=\"muted\">Colours by mode; a solid line is a jump with an impact, a dashed one a jump "
            f"without; the thick line is the slider's time. {n} frames, {rate:.3g} per second of the motion; "
            f"play shows {play:.3g} a second ({play / rate:.3g} x real time).</p>"
            f"<script type=\"application/json\" id=\"frames-data\">{payload}</script>"
            f"<script>{_JS}</script>")
    return body, tuple(float(t) for t in times)


_SQLITE_MAGIC = b"SQLite format 3\x00"
#: runs listed in a study's table, at most (the summary and the plots use them all)
STUDY_MAX_ROWS = 5000


def _is_sqlite(path: str | os.PathLike[str]) -> bool:
    try:
        with open(path, "rb") as fh:
            return fh.read(len(_SQLITE_MAGIC)) == _SQLITE_MAGIC
    except OSError:
        return False  # the plan reader says why, in one line


def _compact(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, dict):
        return ", ".join(f"{k} {_compact(x)}" for k, x in v.items())
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_compact(x) for x in v) + "]"
    return "" if v is None else str(v)


def _study_section(entry: dict, rows: list[dict], dpi: float) -> str:
    from nonprehensile.studies import plot_study, summary_lines

    head = "".join(f"<tr><th>{_e(k)}</th><td>{_e(_compact(v))}</td></tr>"
                   for k, v in (("kind", entry["kind"]), ("runs stored", entry["runs"]),
                                ("made by", f"nonprehensile {entry['version']}, {entry['created']}"),
                                *sorted(entry["definition"].items())))
    if rows:
        lines = "\n".join(summary_lines(entry, rows))
        fig = f'<figure><img class="plot" alt="the study\'s plots" src="{png_data_uri(figure_png(plot_study(entry, rows), dpi))}">' \
              f"<figcaption>{_e(entry['name'])}: the study's plots, from the stored rows.</figcaption></figure>"
    else:
        lines, fig = "no run stored yet", ""
    cols = ("key", "planner", "seed", "params", "status", "metrics", "time_s", "wall_s", "cpu_s", "worker", "version")
    shown = rows[:STUDY_MAX_ROWS]
    body = "".join("<tr>" + "".join(f"<td>{_e(_compact(r.get(c)))}</td>" for c in cols) + "</tr>" for r in shown)
    more = (f'<p class="muted">The first {len(shown)} of {len(rows)} runs are listed.</p>'
            if len(rows) > len(shown) else "")
    return (f"<h2>Study {_e(entry['name'])}</h2><table class=\"summary\">{head}</table>"
            f"<h3>Summary</h3><pre class=\"lines\">{_e(lines)}</pre>{fig}"
            f"<details><summary>The {len(rows)} stored runs</summary>{more}<table class=\"runs\"><thead><tr>"
            + "".join(f"<th>{_e(c)}</th>" for c in cols) + f"</tr></thead><tbody>{body}</tbody></table></details>")


def build_study_report(path: str | os.PathLike[str], *, dpi: float = REPORT_DPI) -> Report:
    """The report page of a results store (``experiment ... --results FILE.sqlite``): for each
    study in it, its definition, its summary and its plots (:mod:`nonprehensile.studies`, from
    the stored rows alone) and the table of its runs.

    Raises
    ------
    ValueError
        One line naming the file, for a file that is not a results store.
    """
    from nonprehensile.studies import ResultsStore

    with ResultsStore(path, readonly=True) as store:
        studies = store.studies()
        sections = [_study_section(e, store.rows(e["name"]), dpi) for e in studies]
    title = f"Studies in {os.path.basename(os.fspath(path))}"
    names = ", ".join(f"{e['name']} ({e['runs']} runs)" for e in studies) or "none"
    page = _study_page(title, f"results store {os.fspath(path)}: {names}", sections or
                       ['<p class="muted">The store holds no study.</p>'])
    return Report(page, "study", title, 0, ())


def _study_page(title: str, subtitle: str, sections: list[str]) -> str:
    css = _CSS + """
pre.lines { background: #f6f6f6; padding: 0.6em; font-size: 0.85em; overflow-x: auto; }
table.runs { border-collapse: collapse; font-size: 0.78em; margin-top: 0.5em; }
table.runs th, table.runs td { border-bottom: 1px solid #eee; padding: 1px 8px 1px 0; text-align: left; }
"""
    return (f"<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{_e(title)}</title><style>{css}</style></head>\n<body>\n"
            f"<h1>{_e(title)}</h1><p class=\"muted\">{_e(subtitle)}</p>\n" + "\n".join(sections)
            + f"\n<p class=\"muted\">Made by nonprehensile {_e(_version())} from the store alone; this page "
              "fetches nothing.</p>\n</body></html>\n")


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("nonprehensile")
    except Exception:  # pragma: no cover - run from a source tree without metadata
        return "(unknown version)"


def build_report(path: str | os.PathLike[str], *, plan_path: str | os.PathLike[str] | None = None,
                 max_frames: int = REPORT_MAX_FRAMES, dpi: float = REPORT_DPI, fps: float | None = None) -> Report:
    """The report page of a plan file, an execution file, a simulation file (module docstring)
    or a results store (:func:`build_study_report`).

    Parameters
    ----------
    path : path of a plan file, an execution file, a simulation file or a results store (SQLite)
    plan_path : path, optional
        For an execution file: the plan it executed (default: the file its ``plan`` names).
    max_frames : int
        The animation's frames, at most (sampled every ``1 / fps`` s of the motion's time).
    fps : float, optional
        Frames per second of the motion's time; default as many as ``max_frames`` allows,
        between 30 and 240 (a short toss gets slow motion, a long execution 30 per second).
    dpi : float
        Resolution of the frames and plots.

    Raises
    ------
    ValueError
        One line naming the file and the field of a file that cannot be shown.
    """
    from nonprehensile.viz.animation import NothingToAnimate, load_motion

    if _is_sqlite(path):
        if plan_path is not None:
            raise ValueError(f"{os.fspath(path)}: --plan is only for an execution file (this is a results store)")
        return build_study_report(path, dpi=dpi)
    try:
        motion, result = load_motion(path, plan_path=plan_path)
    except NothingToAnimate as exc:  # a plan without a step: its summary alone
        plan = exc.result
        kind = "hybrid plan" if plan.multi_mode else "plan"
        title = f"{plan.task or 'plan'}: {plan.planner}, seed {plan.seed}, {plan.status.value}"
        body = '<h2>Animation</h2><p class="muted">The plan has no steps: nothing to animate or plot.</p>'
        page = _page(title, f"{kind} from {os.fspath(path)}", _plan_rows(plan), body, [], [], _version())
        return Report(page, kind, title, 0, ())
    plots: list[tuple[str, str]]
    missing: list[str]
    if motion.kind == "simulation":
        rows, plots, missing = _simulation_rows(result, motion), [], []
    elif motion.kind == "execution":
        rows = _execution_rows(result, motion.params)
        plots, missing = _plots(os.fspath(path), motion.kind, dpi, params=motion.params,
                                plan_path=result.get("_plan_path"))
    else:
        rows = _plan_rows(result)
        plots, missing = _plots(result, motion.kind, dpi)
    if fps is None:
        fps = float(np.clip((max_frames - 1) / max(motion.duration, 1e-9), MIN_FPS, MAX_FPS))
    anim_html, times = _animation_html(motion, max_frames=max_frames, dpi=dpi, fps=fps)
    ver = _version()
    subtitle = f"{motion.kind} from {os.fspath(path)}, {motion.duration:.3f} s"
    page = _page(motion.title, subtitle, rows, anim_html, plots, missing, ver)
    return Report(page, motion.kind, motion.title, len(times), times)
