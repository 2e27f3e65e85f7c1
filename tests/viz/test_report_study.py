"""The report of a results store (viz/report.py, build_study_report): each study's definition,
summary, plots and runs, from the store alone, on one self-contained page."""

from __future__ import annotations

import html.parser
import sqlite3

import pytest

from nonprehensile.viz.report import build_report, build_study_report


@pytest.fixture(scope="module")
def store_file(tmp_path_factory):
    from nonprehensile.experiments.rrt_vs_rgrrt import comparison_study
    from nonprehensile.studies import ResultsStore, run_study

    path = tmp_path_factory.mktemp("study") / "study.sqlite"
    with ResultsStore(path) as store:
        run_study(comparison_study(3, 200), store, workers=0, progress=False)
    return path


class _Tags(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))


def test_a_store_gets_its_summary_plots_and_runs(store_file):
    from nonprehensile.studies import ResultsStore, summary_lines

    rep = build_report(store_file)  # found by its SQLite header, whatever its name
    assert rep.kind == "study" and rep.n_frames == 0 and rep.title == "Studies in study.sqlite"
    with ResultsStore(store_file, readonly=True) as store:
        entry = store.study()
        rows = store.rows()
        lines = summary_lines(entry, rows)
    import html as html_mod

    for line in lines:
        assert html_mod.escape(line) in rep.html
    parser = _Tags()
    parser.feed(rep.html)
    imgs = [a["src"] for t, a in parser.tags if t == "img"]
    assert len(imgs) == 1 and imgs[0].startswith("data:image/png;base64,")
    # kind, runs stored, made by and the definition's 5 entries; the runs' header and rows
    assert sum(1 for t, _ in parser.tags if t == "tr") == 3 + len(entry["definition"]) + 1 + len(rows)
    assert len(rows) == 6 and all(r["key"] in rep.html for r in rows)
    assert "<link" not in rep.html and "<script" not in rep.html
    assert build_study_report(store_file).html == rep.html  # a function of the store


def test_a_file_that_is_not_a_store_is_refused_in_one_line(store_file, tmp_path):
    other = tmp_path / "other.sqlite"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    with pytest.raises(ValueError, match=r"other.sqlite: not a nonprehensile results store \(tables: t\)"):
        build_report(other)
    with pytest.raises(ValueError, match=r"--plan is only for an execution file \(this is a results store\)"):
        build_report(store_file, plan_path=store_file)
