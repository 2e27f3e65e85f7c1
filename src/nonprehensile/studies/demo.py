"""A tiny study that needs no planner (examples, doctests, tests of the runner and the store).

Its run function squares the run's seed; its summary counts the runs and sums the squares, so
that a test can tell a complete, duplicate-free store from any other at a glance.

Examples
--------
>>> from nonprehensile.studies.demo import demo_study, summary_from_rows
>>> s = demo_study(3)
>>> s.kind, [r.key for r in s.runs]
('demo', ['demo:t:-:0', 'demo:t:-:1', 'demo:t:-:2'])
>>> rows = [{"seed": k, "status": "ok", "metrics": {"square": k * k}, "version": "0.1.0"} for k in range(3)]
>>> summary_from_rows({"definition": s.definition}, rows)
{'task': 'demo', 'runs': 3, 'seeds': [0, 1, 2], 'sum_of_squares': 5, 'versions': ['0.1.0']}
"""

from __future__ import annotations

from typing import Any

from nonprehensile.studies.study import RunSpec, Study

__all__ = ["demo_study", "demo_run", "summary_from_rows", "summary_text", "plot_from_rows"]


def demo_run(context: Any, spec: RunSpec) -> dict[str, Any]:
    """The demo's run function: the seed's square."""
    return {"status": "ok", "metrics": {"square": spec.seed ** 2}, "time_s": 0.0, "compile_s": 0.0}


def demo_study(n: int) -> Study:
    """The demo study over seeds ``0 ... n - 1`` (kind ``demo``, name ``demo``)."""
    return Study("demo", "demo", {"task": "demo", "param": "seed"},
                 tuple(RunSpec("demo", "t", None, k) for k in range(n)), demo_run)


def summary_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Runs, their seeds and the sum of their squares, from the stored rows."""
    return {"task": entry["definition"]["task"], "runs": len(rows), "seeds": sorted(int(r["seed"]) for r in rows),
            "sum_of_squares": int(sum(r["metrics"]["square"] for r in rows)),
            "versions": sorted({r["version"] for r in rows})}


def summary_text(entry: dict[str, Any], s: dict[str, Any]) -> list[str]:
    """One line: the runs and the sum of their squares.

    Examples
    --------
    >>> summary_text({}, {"task": "demo", "runs": 3, "seeds": [0, 1, 2], "sum_of_squares": 5})
    ['demo: 3 runs (seeds 0-2), sum of the squares 5']
    """
    seeds = s["seeds"]
    span = f" (seeds {seeds[0]}-{seeds[-1]})" if seeds else ""
    return [f"{s['task']}: {s['runs']} runs{span}, sum of the squares {s['sum_of_squares']}"]


def plot_from_rows(entry: dict[str, Any], rows: list[dict[str, Any]]) -> Any:
    """Each run's square against its seed."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    pts = sorted((int(r["seed"]), r["metrics"]["square"]) for r in rows)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o")
    ax.set_xlabel("seed")
    ax.set_ylabel("square")
    ax.set_title(f"demo study ({len(pts)} runs)")
    fig.tight_layout()
    return fig
