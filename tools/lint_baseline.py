"""Lint (ruff) and type check (mypy) of src/ against a baseline of today's findings.

Both tools are configured in pyproject.toml. A finding is named without its line number,
``file:code:message``, so that edits which only move code around do not break the baseline; the
baseline files (tools/ruff-baseline.txt, tools/mypy-baseline.txt) hold one such key a line with
its count. A check fails when a key occurs more often than the baseline allows and prints the new
occurrences with their line numbers; fewer occurrences (a finding fixed) pass, and the summary
says the baseline can be tightened.

    .venv/bin/python tools/lint_baseline.py            # check both, exit 1 on a new finding
    .venv/bin/python tools/lint_baseline.py --record   # re-record both baselines from today's code
    .venv/bin/python tools/lint_baseline.py --only ruff

tests/test_lint.py runs the same check in the suite.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = "src/nonprehensile"
BASELINES = {
    "ruff": ROOT / "tools" / "ruff-baseline.txt",
    "mypy": ROOT / "tools" / "mypy-baseline.txt",
}
HEADER = (
    "# {tool} findings on {src} accepted as of today: `count<TAB>file:code:message` (no line numbers).\n"
    "# Re-record with `.venv/bin/python tools/lint_baseline.py --record`; tests/test_lint.py fails on any\n"
    "# finding beyond these counts.\n"
)


@dataclass(frozen=True)
class Finding:
    file: str  # relative to the repository root, '/'-separated
    line: int
    code: str
    message: str

    @property
    def key(self) -> str:
        return f"{self.file}:{self.code}:{normalise(self.code, self.message)}"

    def __str__(self) -> str:
        return f"{self.file}:{self.line}: {self.code}: {self.message}"


class ToolError(RuntimeError):
    """The tool itself failed (not installed, bad configuration, crash): not a list of findings."""


def normalise(code: str, message: str) -> str:
    """A finding's message without the numbers that change when unrelated code moves."""
    message = re.sub(r"\bline \d+\b", "line N", message)
    if code == "E501":  # 'Line too long (125 > 120)': the length changes with every edit of the line
        message = re.sub(r"\s*\(\d+ > \d+\)", "", message)
    return " ".join(message.split())


def _relative(path: str) -> str:
    p = Path(path)
    if p.is_absolute():
        try:
            p = p.relative_to(ROOT)
        except ValueError:
            pass
    return p.as_posix()


def run_ruff(src: str = SRC) -> list[Finding]:
    cmd = [sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "json", "--exit-zero", src]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    if proc.returncode != 0:
        raise ToolError(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}{proc.stdout}")
    try:
        items = json.loads(proc.stdout)
    except json.JSONDecodeError as exc:
        raise ToolError(f"ruff gave no JSON ({exc}):\n{proc.stdout[:2000]}{proc.stderr[:2000]}") from exc
    return sorted(
        (
            Finding(_relative(it["filename"]), int(it["location"]["row"]), it.get("code") or "syntax", it["message"])
            for it in items
        ),
        key=lambda f: (f.file, f.line, f.code, f.message),
    )


_MYPY_LINE = re.compile(
    r"^(?P<file>[^:\n]+\.pyi?):(?P<line>\d+)(?::\d+)?: error: (?P<msg>.*?)(?:  \[(?P<code>[a-z0-9-]+)\])?$"
)


def run_mypy(src: str = SRC) -> list[Finding]:
    cmd = [
        sys.executable, "-m", "mypy",
        "--config-file", str(ROOT / "pyproject.toml"),
        "--no-color-output", "--no-error-summary", "--hide-error-context", "--no-pretty",
        "--show-error-codes", "--show-absolute-path",
        src,
    ]  # fmt: skip
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    # 0: clean, 1: findings, 2 (or anything else): mypy could not run
    if proc.returncode not in (0, 1):
        raise ToolError(f"{' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}{proc.stdout}")
    findings = []
    for line in proc.stdout.splitlines():
        m = _MYPY_LINE.match(line)
        if m:
            findings.append(Finding(_relative(m["file"]), int(m["line"]), m["code"] or "error", m["msg"]))
        elif ": error:" in line:
            raise ToolError(f"unparsed mypy line: {line!r}")
    if proc.returncode == 1 and not findings:
        raise ToolError(f"mypy exited 1 with no finding read:\n{proc.stderr}{proc.stdout}")
    return sorted(findings, key=lambda f: (f.file, f.line, f.code, f.message))


RUNNERS = {"ruff": run_ruff, "mypy": run_mypy}


def read_baseline(path: Path) -> Counter[str]:
    counts: Counter[str] = Counter()
    if not path.exists():
        return counts
    for raw in path.read_text(encoding="utf-8").splitlines():
        if not raw.strip() or raw.startswith("#"):
            continue
        count, _, key = raw.partition("\t")
        counts[key] += int(count)
    return counts


def write_baseline(tool: str, findings: list[Finding], path: Path | None = None) -> Path:
    path = path or BASELINES[tool]
    counts = Counter(f.key for f in findings)
    lines = [f"{n}\t{key}" for key, n in sorted(counts.items())]
    path.write_text(HEADER.format(tool=tool, src=SRC) + "".join(line + "\n" for line in lines), encoding="utf-8")
    return path


def new_findings(findings: list[Finding], baseline: Counter[str]) -> list[Finding]:
    """The findings beyond the baseline's count for their key. Where a key has more occurrences
    than allowed, all its occurrences are returned (which one is 'new' cannot be told without
    line numbers)."""
    counts = Counter(f.key for f in findings)
    over = {key for key, n in counts.items() if n > baseline.get(key, 0)}
    return [f for f in findings if f.key in over]


def fixed_keys(findings: list[Finding], baseline: Counter[str]) -> dict[str, int]:
    """Baseline keys that now occur less often than recorded: {key: how many fewer}."""
    counts = Counter(f.key for f in findings)
    return {key: n - counts.get(key, 0) for key, n in baseline.items() if n > counts.get(key, 0)}


def report(tool: str, findings: list[Finding], baseline: Counter[str]) -> tuple[bool, str]:
    new = new_findings(findings, baseline)
    fixed = fixed_keys(findings, baseline)
    counts = Counter(f.key for f in findings)
    lines = [f"{tool}: {len(findings)} findings, baseline {sum(baseline.values())}"]
    if new:
        lines.append(f"{tool}: findings not in the baseline ({BASELINES[tool].relative_to(ROOT)}):")
        for key in sorted({f.key for f in new}):
            lines.append(f"  {key}  (now {counts[key]}, baseline allows {baseline.get(key, 0)}):")
            lines.extend(f"    {f}" for f in new if f.key == key)
    if fixed:
        lines.append(
            f"{tool}: {sum(fixed.values())} baseline findings are gone; tighten the baseline with "
            "`.venv/bin/python tools/lint_baseline.py --record`"
        )
    return not new, "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--record", action="store_true", help="write today's findings as the baselines")
    ap.add_argument("--only", choices=sorted(RUNNERS), help="run one tool only")
    args = ap.parse_args(argv)
    ok = True
    for tool in [args.only] if args.only else sorted(RUNNERS):
        findings = RUNNERS[tool]()
        if args.record:
            path = write_baseline(tool, findings)
            print(f"{tool}: {len(findings)} findings recorded in {path.relative_to(ROOT)}")
            continue
        passed, text = report(tool, findings, read_baseline(BASELINES[tool]))
        print(text)
        ok &= passed
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
