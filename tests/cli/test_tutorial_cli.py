"""docs/tutorial.md cannot rot silently: its command lines parse, its links resolve, and the
commands of its section "Bring your own object" run and print what it shows.

Every ``$ ...`` line of the tutorial's ``console`` blocks that calls ``nonprehensile``, and
every call quoted in its prose as inline code, is split as a shell would (pipes, ``;``, redirections and a leading ``timeout ...`` aside) and
given to the CLI's parser, with no command run (no planning: the file stays fast). A command
whose shown output is the parser's own refusal (``nonprehensile plan: error: argument ...``)
must still be refused, with status 2; every other one must be accepted. Every relative link
(pictures, docs, their ``#anchors``) must name a file of the repository and a heading in it.

The section "Bring your own object" is small (simulations, one small plan, a few GIFs), so its
shell lines are also run, in order, in a fresh folder (``nonprehensile`` and ``python`` this
interpreter, ``$REPO`` the repository), and each one's output compared with the lines shown
under it: times masked, ``...`` standing for any lines, and ``echo $?`` the status shown.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from nonprehensile.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "docs" / "tutorial.md"
TEXT = TUTORIAL.read_text(encoding="utf-8")

# the commands the tutorial must walk through (issue 11, item 5; simulate: issue 20's own object)
WALKED = ("plan", "replay", "execute", "joints", "robustness", "experiment sweep",
          "experiment summary", "experiment planners", "plot", "animate", "report", "simulate")
_SEPARATORS = {"|", "||", "&&", ";", "&"}
_REDIRECT = re.compile(r"^\d*(>>?|<)(&\d+)?$")      # >, >>, <, 2>, 2>&1 (spaced from its file)
_REDIRECT_GLUED = re.compile(r"^\d*(>>?|<)\S+$")   # >file, 2>&1, 2>/dev/null


@dataclass(frozen=True)
class Command:
    """One ``nonprehensile`` call of the tutorial: its arguments and the output shown for it."""

    line: str
    argv: tuple[str, ...]
    shown: str


def _console_blocks(text: str) -> list[str]:
    return re.findall(r"^```console\n(.*?)^```", text, flags=re.S | re.M)


def _calls(line: str) -> list[tuple[str, ...]]:
    """The argument lists of the ``nonprehensile`` calls on one shell line."""
    calls, segment = [], []
    for token in shlex.split(line, comments=True) + [";"]:
        if token in _SEPARATORS:
            calls.append(segment)
            segment = []
        else:
            segment.append(token)
    found = []
    for segment in calls:
        names = [i for i, t in enumerate(segment) if Path(t).name == "nonprehensile"]
        if not names:
            continue
        args, skip = [], False
        for token in segment[names[0] + 1:]:
            if skip:
                skip = False
            elif _REDIRECT.match(token) and not token.endswith(("&1", "&2")):
                skip = True                                  # the redirection's file follows
            elif _REDIRECT.match(token) or _REDIRECT_GLUED.match(token):
                continue
            else:
                args.append(token)
        found.append(tuple(args))
    return found


def tutorial_commands(text: str = TEXT) -> list[Command]:
    commands = []
    for block in _console_blocks(text):
        lines = block.splitlines()
        for i, line in enumerate(lines):
            if not line.startswith("$ "):
                continue
            shown = []
            for following in lines[i + 1:]:
                if following.startswith("$ "):
                    break
                shown.append(following)
            for argv in _calls(line[2:]):
                commands.append(Command(line[2:], argv, "\n".join(shown)))
    # commands quoted in the prose: `nonprehensile ...` (one span, on one line)
    prose = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    for span in re.findall(r"`((?:\.venv/bin/)?nonprehensile [^`\n]+)`", prose):
        commands.extend(Command(span, argv, "") for argv in _calls(span))
    return commands


COMMANDS = tutorial_commands()


def _refused_by_parser(command: Command) -> bool:
    # argparse's own message: "nonprehensile SUB: error: argument --opt: ..." (a command's
    # refusals of files and values read "nonprehensile: error: FIELD: ...")
    return re.search(r"^nonprehensile [\w-]+( [\w-]+)?: error: argument ", command.shown, re.M) is not None


def test_the_tutorial_has_the_commands_it_walks_through():
    assert len(COMMANDS) >= 30
    called = {" ".join(c.argv[:2]) for c in COMMANDS} | {c.argv[0] for c in COMMANDS if c.argv}
    assert [w for w in WALKED if w not in called] == []


@pytest.mark.parametrize("command", COMMANDS, ids=[c.line[:80] for c in COMMANDS])
def test_every_command_is_accepted_by_the_parser(command, capsys):
    parser = build_parser()
    if _refused_by_parser(command):
        with pytest.raises(SystemExit) as exc:
            parser.parse_args(list(command.argv))
        assert exc.value.code == 2
        # the tutorial shows the parser's line as it is
        assert capsys.readouterr().err.strip().splitlines()[-1] in command.shown
        return
    if "--help" in command.argv or "-h" in command.argv:
        with pytest.raises(SystemExit) as exc:
            parser.parse_args(list(command.argv))
        assert exc.value.code == 0, command.line
        return
    try:
        args = parser.parse_args(list(command.argv))
    except SystemExit as exc:  # argparse prints its one line to stderr and exits 2
        pytest.fail(f"refused ({exc.code}): {command.line}\n{capsys.readouterr().err}")
    assert args.command == command.argv[0] and callable(args.func)


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    text = heading.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(markdown: str) -> set[str]:
    body = re.sub(r"^```.*?^```", "", markdown, flags=re.S | re.M)
    return {_slug(m) for m in re.findall(r"^#{1,6} (.+)$", body, flags=re.M)}


LINKS = sorted(set(re.findall(r"\]\(([^)\s]+)\)", TEXT)))


def test_the_tutorial_links_something():
    local = [link for link in LINKS if not re.match(r"^[a-z]+://", link)]
    assert any(link.endswith(".png") for link in local) and any(".md" in link for link in local)


@pytest.mark.parametrize("link", [link for link in LINKS if not re.match(r"^[a-z]+://", link)])
def test_every_linked_file_exists(link):
    path, _, anchor = link.partition("#")
    target = (TUTORIAL.parent / path).resolve() if path else TUTORIAL
    assert target.is_file(), f"{link}: no such file"
    assert ROOT in target.parents, f"{link}: outside the repository"
    if target.suffix == ".png":
        assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{link}: not a PNG"
        assert target.stat().st_size < 200_000, f"{link}: keep the docs' pictures small"
    if anchor:
        assert anchor in _anchors(target.read_text(encoding="utf-8")), f"{link}: no such heading"


def test_the_splitter_reads_shell_lines_as_a_shell_does():
    # a test of the reader itself: pipes, redirections, timeout and comments
    assert _calls("timeout -s INT 10 nonprehensile plan a.yaml --out p.json > log 2>&1") == [
        ("plan", "a.yaml", "--out", "p.json")]
    assert _calls("nonprehensile plan x --json | head -3; echo $?") == [("plan", "x", "--json")]
    assert _calls(".venv/bin/nonprehensile modes   # the graph") == [("modes",)]
    assert _calls("sed 's/a/b/' f > g") == []
    refused = Command("plan x --max-samples 0", ("plan", "x", "--max-samples", "0"),
                      "nonprehensile plan: error: argument --max-samples: must be between 1 and 5,000,000 (got 0)")
    assert _refused_by_parser(refused)
    assert not _refused_by_parser(Command("plan b.yaml", ("plan", "b.yaml"),
                                          "nonprehensile: error: goal.x: outside the workspace (0.7 > 0.15)"))
    assert _slug("Margins and palm limits (`planning/palm/limits.py`)") == "margins-and-palm-limits-planningpalmlimitspy"


# ------------------------------------------------------------------ the section that is run

OWN_OBJECT = "## 6. Bring your own object"
_TIMES = [(re.compile(r"\d+(\.\d+)? ms\b"), "<t> ms"),
          # the compile note shows only when the kernels' cache is cold
          (re.compile(r"in \d+\.\d+ s( \(\+ \d+\.\d+ s compiling kernels\))?"), "in <t> s")]


def _section(text: str, heading: str) -> str:
    start = text.index(heading)
    end = text.find("\n## ", start + len(heading))
    return text[start:] if end < 0 else text[start:end]


def _shell_steps(section: str) -> list[tuple[str, list[str]]]:
    """(shell text, shown lines) of each ``$`` line of the section's console blocks; a line
    opening a here-document (``<<'EOF'``) takes its body as it stands."""
    steps = []
    for block in _console_blocks(section):
        lines = block.splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            i += 1
            if not line.startswith("$ "):
                continue
            command = [line[2:]]
            if "<<'EOF'" in line:
                while lines[i] != "EOF":
                    command.append(lines[i])
                    i += 1
                command.append(lines[i])
                i += 1
            shown = []
            while i < len(lines) and not lines[i].startswith("$ "):
                shown.append(lines[i])
                i += 1
            steps.append(("\n".join(command), shown))
    return steps


def _masked(line: str) -> str:
    for pattern, mask in _TIMES:
        line = pattern.sub(mask, line)
    return line


def _matches(shown: list[str], printed: list[str]) -> bool:
    """Whether the printed lines are the shown ones, ``...`` standing for any lines."""
    if not shown:
        return not printed
    if shown[0] == "...":
        return any(_matches(shown[1:], printed[k:]) for k in range(len(printed) + 1))
    return bool(printed) and _masked(shown[0]) == _masked(printed[0]) and _matches(shown[1:], printed[1:])


def test_the_own_object_section_is_read_as_shell_steps():
    steps = _shell_steps(_section(TEXT, OWN_OBJECT))
    heredoc = [c for c, _ in steps if "<<'EOF'" in c]
    assert heredoc and all(c.endswith("\nEOF") for c in heredoc) and any("polygon:" in c for c in heredoc)
    assert sum(c.startswith("nonprehensile ") for c, _ in steps) >= 10
    assert _matches(["a", "...", "z"], ["a", "b", "c", "z"]) and not _matches(["a", "z"], ["a", "b", "z"])
    assert _matches(["x in 1.0 ms"], ["x in 22.5 ms"])
    assert _matches(["in 0.2 s (+ 0.2 s compiling kernels); d"], ["in 0.06 s; d"])


@pytest.mark.slow
def test_the_own_object_section_runs_and_prints_what_it_shows(tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for name, run in (("nonprehensile", f'exec "{sys.executable}" -m nonprehensile "$@"'),
                      ("python", f'exec "{sys.executable}" "$@"')):
        (bin_dir / name).write_text(f"#!/bin/sh\n{run}\n")
        (bin_dir / name).chmod(0o755)
    work = tmp_path / "work"
    work.mkdir()
    import nonprehensile

    # the commands run the package this test imports (whatever PYTHONPATH, relative or not, found it)
    source = str(Path(nonprehensile.__file__).resolve().parents[1])
    path = os.pathsep.join([source] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}", "REPO": str(ROOT), "PYTHONPATH": path}
    env.pop("NONPREHENSILE_DEBUG", None)  # the user's one-line errors, as the tutorial shows them
    status = 0
    for command, shown in _shell_steps(_section(TEXT, OWN_OBJECT)):
        if command == "echo $?":
            assert shown == [str(status)], command
            continue
        proc = subprocess.run(["bash", "-c", command], cwd=work, env=env, capture_output=True, text=True,
                              timeout=600)
        status = proc.returncode
        printed = (proc.stdout + proc.stderr).splitlines()
        assert _matches(shown, printed), (f"$ {command}\nshown:\n" + "\n".join(shown)
                                          + "\nprinted:\n" + "\n".join(printed))
        if not any(line.startswith("nonprehensile: error:") for line in shown):
            assert status == 0, f"$ {command}: status {status}\n{proc.stderr}"
    # the section's commands make the picture it shows (docs/hexagon-roll.png): a frame of that size
    from PIL import Image

    kept_path = TUTORIAL.parent / "hexagon-roll.png"
    with Image.open(work / "hexagon-roll.png") as made, Image.open(kept_path) as kept:
        assert made.format == kept.format == "PNG" and made.size == kept.size
