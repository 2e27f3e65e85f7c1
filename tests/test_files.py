"""nonprehensile.files: every way a user file can be wrong is one line naming the file, and no
YAML document can make the reader hang or blow up memory."""

from __future__ import annotations

import os

import numpy as np
import pytest
import yaml

import nonprehensile.files as files
from nonprehensile.files import as_count, as_number, one_line_text, read_json, read_text, read_yaml, refuse_nulls

LOADERS = [pytest.param(yaml.SafeLoader, id="python")]
if getattr(yaml, "CSafeLoader", None) is not None:
    LOADERS.append(pytest.param(yaml.CSafeLoader, id="libyaml"))


@pytest.fixture(params=LOADERS)
def loader(request, monkeypatch):
    """Run the YAML tests with the pure-Python parser and with libyaml (when present)."""
    monkeypatch.setattr(files, "_YAML_LOADER", request.param)
    return request.param


def one_line_error(func, *args, **kwargs) -> str:
    with pytest.raises(ValueError) as exc:
        func(*args, **kwargs)
    msg = str(exc.value)
    assert "\n" not in msg, msg
    return msg


# ------------------------------------------------------------------------------ read_text
def test_missing_file(tmp_path):
    assert one_line_error(read_text, tmp_path / "nope.yaml") == f"{tmp_path / 'nope.yaml'}: no such file"


def test_directory(tmp_path):
    assert one_line_error(read_yaml, tmp_path) == f"{tmp_path}: not a regular file"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    assert one_line_error(read_yaml, fifo).endswith("not a regular file")


def test_not_utf8(tmp_path):
    f = tmp_path / "latin.yaml"
    f.write_bytes(b"name: caf\xe9\n")
    assert one_line_error(read_yaml, f) == f"{f}: not UTF-8 text (byte 9)"


def test_too_large(tmp_path, monkeypatch):
    f = tmp_path / "big.yaml"
    f.write_text("a: 1\n" * 30)  # 150 bytes
    assert read_text(f, max_bytes=150).count("\n") == 30  # exactly at the cap: read
    assert one_line_error(read_text, f, max_bytes=149) == f"{f}: larger than 149 bytes"
    monkeypatch.setattr(files, "MAX_YAML_BYTES", 2**20)
    f.write_text("x" * (2**20 + 1))
    assert one_line_error(read_yaml, f) == f"{f}: larger than 1 MiB"


def test_yaml_cap_is_below_the_json_cap():
    # YAML parsing is slow; a plan (JSON) may legitimately be much larger than a task.
    assert files.MAX_YAML_BYTES < files.MAX_FILE_BYTES


def test_nul_byte_in_the_name(tmp_path):
    msg = one_line_error(read_text, str(tmp_path / "a\x00b.yaml"))
    assert msg.startswith(str(tmp_path))


# ------------------------------------------------------------------------------ read_yaml
def test_malformed_names_file_and_line(tmp_path, loader):
    f = tmp_path / "bad.yaml"
    f.write_text("name: x\ngoal: [1,\n")
    msg = one_line_error(read_yaml, f)
    assert msg.startswith(f"{f}: malformed YAML (line 3")


def test_control_characters(tmp_path, loader):
    f = tmp_path / "ctl.yaml"
    f.write_text("\x00\x01")
    assert one_line_error(read_yaml, f) == f"{f}: malformed YAML (character U+0000 not allowed, at position 0)"


def test_unsafe_tags_are_refused(tmp_path, loader):
    f = tmp_path / "tag.yaml"
    f.write_text("name: !!python/object/apply:os.system ['true']\n")
    assert "malformed YAML (line 1" in one_line_error(read_yaml, f)


@pytest.mark.parametrize("depth, ok", [(files.MAX_YAML_DEPTH, True), (files.MAX_YAML_DEPTH + 1, False),
                                       (100_000, False)])
def test_deep_nesting(tmp_path, loader, depth, ok):
    f = tmp_path / "deep.yaml"
    f.write_text("[" * depth + "]" * depth + "\n")
    if ok:
        value = read_yaml(f)
        for _ in range(depth - 1):
            value = value[0]
        assert value == []
    else:
        msg = one_line_error(read_yaml, f)
        assert msg.startswith(f"{f}: ") and ("nested too deeply" in msg or "nesting depth" in msg)


def test_billion_laughs_is_refused(tmp_path, loader):
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi"):
        lines.append(f"{name}: &{name} [" + ",".join([f"*{prev}"] * 9) + "]")
    f = tmp_path / "lol.yaml"
    f.write_text("\n".join(lines) + "\n")  # 9^9 ~ 3.9e8 strings once expanded
    msg = one_line_error(read_yaml, f)
    assert msg.startswith(f"{f}: too many YAML nodes once aliases are expanded")


def test_alias_budget_counts_expanded_nodes(tmp_path, loader, monkeypatch):
    monkeypatch.setattr(files, "MAX_YAML_NODES", 50)
    f = tmp_path / "alias.yaml"
    # root mapping 1 + key 1 + anchored list (1 + 10) = 13; each alias adds 11
    f.write_text("a: &x [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\nb: [*x, *x, *x]\n")  # 13 + 1 + 1 + 33 = 48
    assert read_yaml(f)["b"][2] == list(range(10))
    f.write_text("a: &x [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\nb: [*x, *x, *x]\nc: 1\n")  # + 2 = 50
    assert read_yaml(f)["c"] == 1
    f.write_text("a: &x [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\nb: [*x, *x, *x, 1]\nc: 1\n")  # 51
    assert "too many YAML nodes" in one_line_error(read_yaml, f)


def test_anchors_and_merge_keys_still_work(tmp_path, loader):
    f = tmp_path / "merge.yaml"
    f.write_text("base: &b {x: 1.0, y: 2.0}\nstart:\n  <<: *b\n  x: 3.0\ngoal: *b\n")
    assert read_yaml(f) == {"base": {"x": 1.0, "y": 2.0}, "start": {"x": 3.0, "y": 2.0},
                            "goal": {"x": 1.0, "y": 2.0}}


def test_recursive_alias_is_refused(tmp_path, loader):
    f = tmp_path / "cycle.yaml"
    f.write_text("a: &x {b: [*x]}\n")
    assert one_line_error(read_yaml, f) == f"{f}: recursive YAML alias *x (line 1)"


def test_duplicate_keys_are_refused(tmp_path, loader):
    f = tmp_path / "dup.yaml"
    f.write_text("goal: {x: 0.1}\nmax_samples: 3\ngoal: {x: 0.2}\n")
    assert one_line_error(read_yaml, f) == f"{f}: duplicate key 'goal' (line 3)"
    f.write_text("start: {x: 0.1, x: 0.2}\n")
    assert one_line_error(read_yaml, f) == f"{f}: duplicate key 'x' (line 1)"
    f.write_text("- {x: 1}\n- {x: 1}\n")  # the same key in two mappings is fine
    assert read_yaml(f) == [{"x": 1}, {"x": 1}]


def test_several_documents_are_refused(tmp_path, loader):
    f = tmp_path / "two.yaml"
    f.write_text("a: 1\n---\nb: 2\n")
    assert one_line_error(read_yaml, f).startswith(f"{f}: malformed YAML (line 2")


def test_read_json_unchanged(tmp_path):
    f = tmp_path / "plan.json"
    f.write_text('{"dt": Infinity}')
    assert one_line_error(read_json, f) == f"{f}: dt: non-finite number Infinity, not valid JSON (line 1, column 8)"
    f.write_text('{"dt": 0.01, "path": [1, 2]}')
    assert read_json(f) == {"dt": 0.01, "path": [1, 2]}


# --------------------------------------------------------------------- field vocabulary
@pytest.mark.parametrize("value, message", [
    (float("nan"), "must be finite (got nan)"), (float("inf"), "must be finite (got inf)"),
    ("1e400", "must be finite (got inf)"), (10**400, "must be finite (got an integer beyond the float range)"),
    (True, "must be a number (got True)"), (None, "must be a number (got None)"), ("abc", "must be a number (got 'abc')"),
    ("nan", "must be a number (got 'nan')"), ([1.0], "must be a number (got [1.0])"), ("0x10", "must be a number (got '0x10')"),
])
def test_as_number_refuses(value, message):
    assert one_line_error(as_number, value) == message


def test_as_number_accepts_numbers_and_yaml11_exponents():
    assert as_number(2) == 2.0 and as_number(np.float32(0.5)) == 0.5 and as_number(np.int64(3)) == 3.0
    # YAML 1.1 reads 1e4 (no dot) as a string: it still means ten thousand
    assert yaml.safe_load("v: 1e4")["v"] == "1e4" and as_number("1e4") == 1e4 and as_number("-2.5E-3") == -0.0025
    assert as_number(5.0, 0.0, 5.0) == 5.0
    assert one_line_error(as_number, 5.0, 0.0, 4.0) == "must be <= 4 (got 5)"
    assert one_line_error(as_number, 0.0, 0.0, 4.0, low_open=True) == "must be > 0 (got 0)"
    assert one_line_error(as_number, -1e-300, 0.0) == "must be >= 0 (got -1e-300)"


@pytest.mark.parametrize("value, message", [
    (1.5, "must be a whole number (got 1.5)"), (True, "must be a whole number (got True)"),
    (0, "must be in [1, 100] (got 0)"), ("1e12", "must be in [1, 100] (got 1,000,000,000,000)"),
    (10**40, "must be in [1, 100]"), (float("nan"), "must be finite (got nan)"), ("ten", "must be a number (got 'ten')"),
])
def test_as_count_refuses(value, message):
    assert one_line_error(as_count, value, 1, 100) == message


def test_as_count_accepts():
    assert as_count(7, 1, 100) == 7 and as_count(7.0, 1, 100) == 7 and as_count("1e2", 1, 100) == 100
    assert as_count(np.int32(5), 1, 100) == 5


def test_refuse_nulls_and_text():
    assert refuse_nulls({"a": 0, "b": []}) == {"a": 0, "b": []}
    assert one_line_error(refuse_nulls, {"a": 1, "goal": None}).startswith("goal: empty value (null)")
    assert one_line_error(one_line_text, "a\nb", 10) == "must be one line of printable text"
    assert one_line_error(one_line_text, "x" * 11, 10) == "longer than 10 characters"
    assert one_line_error(one_line_text, 3, 10) == "must be text (got int)"
    assert one_line_text("tip-over", 10) == "tip-over"
