"""The one JSON text of a value, as the studies compare and keep it: what makes two study
definitions the same (:class:`~nonprehensile.studies.study.Study`), a run's key
(:attr:`~nonprehensile.studies.study.RunSpec.key`) and the store's columns
(:class:`~nonprehensile.studies.store.ResultsStore`).  The lowest module of the studies: it
imports none of the others."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

__all__ = ["canonical_json"]


def _finite_or_none(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, Mapping):
        return {k: _finite_or_none(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite_or_none(x) for x in v]
    return v


def canonical_json(obj: Any) -> str:
    """The one JSON text of ``obj``: sorted keys, no spaces, NaN/inf as null (what the store
    compares and keeps).

    Examples
    --------
    >>> canonical_json({"b": 1.5, "a": [1, float("nan")]})
    '{"a":[1,null],"b":1.5}'
    """
    return json.dumps(_finite_or_none(obj), sort_keys=True, separators=(",", ":"), allow_nan=False)
