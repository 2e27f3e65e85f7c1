"""Running the CLI in this process, as the tests of several folders do."""

from __future__ import annotations

from nonprehensile.cli import main


def run_main(argv, capsys) -> tuple[int, str, str]:
    """``nonprehensile ARGV...`` in process: (exit status, stdout, stderr)."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's own errors
        code = exc.code
    cap = capsys.readouterr()
    return code, cap.out, cap.err
