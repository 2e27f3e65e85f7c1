"""Studies at scale: independent runs on ``dask.distributed`` with a resumable SQLite store.

A study (:class:`Study`) is a list of frozen run descriptions (:class:`RunSpec`) and a pure,
module-level run function; :func:`run_study` runs the ones its :class:`ResultsStore` does not
hold yet on a local cluster of this machine's cores, or on a running cluster
(``scheduler="tcp://HOST:PORT"``), writing each finished run at once.  The store alone gives
the rows (:meth:`ResultsStore.rows`), the study's kind (:meth:`ResultsStore.study`) and its
summary (:meth:`ResultsStore.summary`), by the study kind's functions (:class:`StudyKind`;
the built-in kinds, :mod:`.kinds`, are registered on import, :func:`register_kind` adds one).
``docs/studies.md`` has the commands and the HPC recipe.

Examples
--------
>>> import os, tempfile
>>> from nonprehensile.studies import ResultsStore, run_study
>>> from nonprehensile.studies.demo import demo_study
>>> with ResultsStore(os.path.join(tempfile.mkdtemp(), "demo.sqlite")) as store:
...     run = run_study(demo_study(4), store, workers=0, progress=False)
...     run.done, store.study("demo")["kind"], len(store.rows("demo"))
(4, 'demo', 4)
"""

from nonprehensile.studies import kinds as kinds  # registers the built-in study kinds
from nonprehensile.studies.runner import StudyRun, default_chunk, run_study
from nonprehensile.studies.store import ResultsStore, canonical_json
from nonprehensile.studies.study import (
    KINDS,
    RunSpec,
    Study,
    StudyKind,
    plot_study,
    register_kind,
    summarize,
    summary_lines,
)

__all__ = ["ResultsStore", "RunSpec", "Study", "StudyKind", "StudyRun", "KINDS", "register_kind", "run_study",
           "default_chunk", "summarize", "summary_lines", "plot_study", "canonical_json"]
