"""Help texts (description, help and default for every option, exit statuses, built-in tasks)
and the README's command lines, which must run and give what the README shows."""

from __future__ import annotations

import argparse
import re
import shlex
from pathlib import Path

import pytest

from nonprehensile.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def test_every_command_is_registered():
    assert set(subcommands()) == {"demo", "bouncing-ball", "modes", "simulate", "plan", "replay", "experiment",
                                "sequences", "joints", "execute", "robustness", "plot", "animate", "report",
                                "smooth"}


@pytest.mark.parametrize("name", sorted(subcommands()))
def test_help_has_description_help_and_defaults(name, capsys):
    with pytest.raises(SystemExit) as exc:
        main([name, "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    parser = subcommands()[name]
    assert parser.description, name
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{name} {action.dest}: no help text"
        if action.option_strings:
            shown = parser.formatter_class(prog=name)._get_help_string(action)
            assert "(default" in shown, f"{name} {action.option_strings[0]}: no default shown"
    if name != "demo":  # demo.py is not this module's; it keeps its own epilog
        assert "exit status:" in text and "141" in text and "130" in text


def test_top_level_help_lists_exit_statuses(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    for code in ("0 ", "1 ", "2 ", "70 ", "130 ", "141 "):
        assert f"\n  {code}" in text


def test_plan_help_lists_builtin_tasks(capsys):
    from nonprehensile.planning.tasks.single_mode import builtin_task_names

    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = capsys.readouterr().out
    line = next(ln for ln in text.splitlines() if ln.startswith("built-in tasks:"))
    assert line == "built-in tasks: " + ", ".join(builtin_task_names())
    assert "(default: 0)" in text  # --seed


def test_plan_help_lists_multi_mode_tasks_and_their_options(capsys):
    from nonprehensile.planning.tasks.multi_mode import builtin_hybrid_task_names

    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    text = capsys.readouterr().out
    line = next(ln for ln in text.splitlines() if ln.startswith("built-in multi-mode tasks:"))
    assert line == "built-in multi-mode tasks: " + ", ".join(builtin_hybrid_task_names())
    flat = " ".join(text.split())
    assert "(default: rg-rrt; a multi-mode task: its own `planner`)" in flat
    assert "--max-samples caps every segment's tree" in flat and "--nearest is refused" in flat


def test_ball_help_states_the_cap(capsys):
    with pytest.raises(SystemExit):
        main(["bouncing-ball", "--help"])
    assert "--bounces <= 10,000" in capsys.readouterr().out


def readme_commands() -> list[list[str]]:
    cmds = []
    for block in re.findall(r"```bash\n(.*?)```", README, flags=re.S):
        for line in block.splitlines():
            if line.startswith(".venv/bin/nonprehensile "):
                words = shlex.split(line, comments=True)
                cmds.append(words[1:])
    return cmds


def test_readme_has_no_pipe_to_an_option():
    # `modes --json | --dot` read as a shell pipe into a command named --dot.
    for block in re.findall(r"```(?:bash|console)\n(.*?)```", README, flags=re.S):
        assert not re.search(r"\|\s*--", block), block


def test_readme_commands_parse():
    cmds = readme_commands()
    assert len(cmds) >= 12
    parser = build_parser()
    for argv in cmds:
        if argv == ["--version"]:
            continue
        parser.parse_args(argv)


@pytest.mark.slow
def test_readme_commands_run(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "out").mkdir()  # the README's `mkdir -p out`: its examples write there
    ran = 0
    for argv in readme_commands():
        if argv[0] in ("--version", "experiment"):  # the study takes minutes; it parses above
            continue
        argv = [str(ROOT / a) if a.startswith("examples/") else a for a in argv]
        assert main(argv) == 0, argv
        ran += 1
    capsys.readouterr()
    assert ran >= 10
    for name in ("ball.png", "modes.png", "traj.json", "traj.png", "plan.json", "tree.png", "hybrid.json",
                 "hybrid.png"):
        assert (tmp_path / "out" / name).stat().st_size > 0, name
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # nothing written elsewhere


def test_readme_unsolved_example(capsys):
    block = re.search(r"```console\n(.*?)```", README, flags=re.S).group(1).splitlines()
    argv = shlex.split(block[0].removeprefix("$ "))[1:]
    assert main(argv) == int(block[-1])
    got = capsys.readouterr()
    def norm(line: str) -> str:  # timings vary; compiling is shown only when it happened
        return re.sub(r"\d+\.\d+ s", "T", line).replace(" (+ T compiling kernels)", "")

    assert norm(got.out.strip()) == norm(block[1])
    assert got.err.strip() == block[2]
