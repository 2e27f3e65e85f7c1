"""docs/tutorial.md cannot rot silently: its command lines parse, its links resolve.

Every ``$ ...`` line of the tutorial's ``console`` blocks that calls ``nonprehensile``, and
every call quoted in its prose as inline code, is split as a shell would (pipes, ``;``, redirections and a leading ``timeout ...`` aside) and
given to the CLI's parser, with no command run (no planning: the file stays fast). A command
whose shown output is the parser's own refusal (``nonprehensile plan: error: argument ...``)
must still be refused, with status 2; every other one must be accepted. Every relative link
(pictures, docs, their ``#anchors``) must name a file of the repository and a heading in it.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import pytest

from nonprehensile.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
TUTORIAL = ROOT / "docs" / "tutorial.md"
TEXT = TUTORIAL.read_text(encoding="utf-8")

# the commands the tutorial must walk through (issue 11, item 5)
WALKED = ("plan", "replay", "execute", "joints", "robustness", "experiment sweep",
          "experiment summary", "experiment planners", "plot", "animate", "report")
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
