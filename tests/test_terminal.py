"""The command line as a person at a terminal and a shell pipeline meet it (issue 15)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
EXAMPLE2 = str(CASES / "example2-frictional-spiral.yaml")


def many_planes(path: Path, count: int) -> Path:
    documents = [f"track: {{plane: {{slope_deg: {20 + index % 60}, height: 100}}}}\nfriction: {{mu: 0.3}}\n"
                 for index in range(count)]  # fmt: skip
    path.write_text("---\n".join(documents))
    return path


@pytest.mark.parametrize("output_format", ["jsonl", "csv", "table"])
def test_a_reader_that_stops_early_ends_the_run_quietly(tmp_path, output_format):
    """``runout simulate many.yaml | head -1``: exit 0, nothing on standard error.

    The reader closes the pipe before the first write, so every write meets a broken pipe
    whatever the pipe's buffer size.
    """
    cases = many_planes(tmp_path / "many.yaml", 50)
    command = [sys.executable, "-m", "runout", "simulate", str(cases), "--method", "exact", "--format", output_format]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 0
    assert stderr == ""


def test_a_reader_that_stops_early_after_an_error_line_gets_status_1(tmp_path):
    """An invalid case told of on standard error before the reader stopped: the status says so
    (it was 0, and a script reading it missed the error it had been shown)."""
    cases = many_planes(tmp_path / "many.yaml", 50)
    cases.write_text(cases.read_text() + "---\ntrack: {plane: {slope_deg: 95, height: 100}}\nfriction: {mu: 0.3}\n")
    command = [sys.executable, "-m", "runout", "simulate", str(cases), "--format", "jsonl"]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    process.stdout.close()
    stderr = process.stderr.read().decode()
    assert process.wait(timeout=60) == 1
    assert stderr.startswith("error: ") and "document 51: track.plane.slope_deg" in stderr


def test_debug_is_accepted_after_the_subcommand(monkeypatch):
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--format", "jsonl", "--debug"])
    assert result.exit_code == 0, result.output

    def broken(*args, **kwargs):
        raise RuntimeError("a bug")

    monkeypatch.setattr("runout.cli.simulate.simulate_iter", broken)
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--format", "jsonl", "--debug"])
    assert isinstance(result.exception, RuntimeError)  # the traceback, not the one-line summary
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--format", "jsonl"])
    assert result.exit_code == 1
    assert result.stderr == "error: internal error (RuntimeError: a bug); rerun with --debug and report it\n"


def in_terminal(arguments, columns: int = 80, streams=("stdout",), typed: bytes = b"") -> str:
    """What ``runout ARGUMENTS`` shows on a terminal ``columns`` wide (a pseudo-terminal), without
    colour codes; ``streams`` go to the terminal (the others to the null device), ``typed`` is typed on it."""
    import fcntl
    import os
    import pty
    import re
    import struct
    import termios

    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack("HHHH", 50, columns, 0, 0))
    environment = {**os.environ, "COLUMNS": str(columns), "TERM": "xterm"}
    ends = {name: follower if name in streams else subprocess.DEVNULL for name in ("stdin", "stdout", "stderr")}
    process = subprocess.Popen([sys.executable, "-m", "runout", *arguments], env=environment, **ends)
    os.close(follower)
    os.write(leader, typed)
    chunks = []
    while True:
        try:
            chunk = os.read(leader, 65536)
        except OSError:  # the terminal closes with the process
            break
        if not chunk:
            break
        chunks.append(chunk)
    os.close(leader)
    assert process.wait(timeout=60) == 0
    text = b"".join(chunks).decode().replace("\r\n", "\n")
    return re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", text)


def simulated(*arguments):
    result = CliRunner().invoke(main, ["simulate", *arguments, "--format", "json"])
    return json.loads(result.stdout)


#: The bundled cases on analytic tracks (the surveyed profiles take longer and add nothing here).
BUNDLED = sorted(str(path) for path in CASES.glob("*.yaml") if not path.name.startswith("profile-"))


def test_the_table_fits_80_columns_with_what_matters_and_no_number_cut():
    shown = in_terminal(["simulate", *BUNDLED], 80)
    lines = shown.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "…" not in shown
    for header in ("case", "motion", "v_foot", "s_flat", "N/(W cosβ)", "H/L"):
        assert header in shown, header
    tokens = shown.split()
    for record in simulated(*BUNDLED):
        if record.get("model") == "flow":  # in a table of its own (tests/test_flow_cases.py)
            assert record["motion"] in shown
            continue
        for key in ("v_foot", "s_flat", "peak_amplification", "H_over_L"):
            if record[key] is not None:
                assert f"{record[key]:.4g}" in tokens, (record["name"], key)
        assert record["motion"] in shown


def test_a_wider_terminal_shows_more_columns_with_every_number_whole():
    shown = in_terminal(["simulate", *BUNDLED], 150)
    assert max(len(line) for line in shown.splitlines()) <= 150
    assert "…" not in shown
    for header in ("µ", "travel", "t_foot", "v_max"):
        assert header in shown, header
    tokens = shown.split()
    for record in simulated(*BUNDLED):  # numbers never wrap: each whole on its row
        if record.get("model") == "flow":
            continue
        for key in ("L", "t_foot", "v_max"):
            if record[key] is not None:
                assert f"{record[key]:.4g}" in tokens, (record["name"], key)


def test_wide_shows_every_column_on_a_narrow_terminal():
    shown = in_terminal(["simulate", *BUNDLED, "--wide"], 80)
    assert "sphere regime" in shown and "v_max" in shown
    assert "…" not in shown


def test_sweep_table_fits_80_columns():
    arguments = ["sweep-mu", str(CASES / "figure-6-1-release-at-top.yaml"), "--mu", "0.1,0.5,3"]
    shown = in_terminal(arguments, 80)
    assert max(len(line) for line in shown.splitlines()) <= 80
    assert "…" not in shown
    for header in ("case", "µ", "motion", "H/L", "H/L − µ"):
        assert header in shown, header
    assert "N/W" in in_terminal(arguments, 150)  # the peak N/W beside N/(W cos β), 3 at a vertical start


def test_progress_on_a_terminal_counts_the_cases_against_their_total(tmp_path):
    cases = many_planes(tmp_path / "many.yaml", 12)
    shown = in_terminal(["simulate", str(cases), "--format", "jsonl"], streams=("stderr",))
    assert "simulating" in shown
    assert "12/12" in shown


def test_figures_on_a_terminal_show_their_progress_and_each_file_above_the_bar(tmp_path):
    cases = many_planes(tmp_path / "one.yaml", 1)
    shown = in_terminal(["simulate", str(cases), "--plot", str(tmp_path / "f.svg"), "--dt", "1", "--format", "jsonl"],
                        streams=("stderr",))  # fmt: skip
    assert "drawing figures" in shown and "0/1" in shown
    pieces = [piece for line in shown.split("\n") for piece in line.split("\r")]  # what each redraw writes
    assert f"wrote {tmp_path / 'f.svg'}" in pieces  # a line of its own, not run into the bar


def test_standard_input_on_a_terminal_says_what_it_waits_for():
    typed = b"track: {plane: {slope_deg: 35, height: 100}}\nfriction: {mu: 0.4}\n\x04"
    shown = in_terminal(["simulate", "-", "--format", "jsonl"], streams=("stdin", "stderr"), typed=typed)
    assert "reading cases from standard input; end with Ctrl-D" in shown


@pytest.mark.parametrize("output_format, first", [("csv", "name,source,"), ("jsonl", '{"name": ')])
def test_rows_written_to_the_terminal_start_on_a_line_of_their_own_not_on_the_progress_bar(tmp_path, output_format,
                                                                                           first):  # fmt: skip
    """Standard output and standard error on one terminal: the bar is cleared before the first row."""
    cases = many_planes(tmp_path / "two.yaml", 2)
    shown = in_terminal(["simulate", str(cases), "--format", output_format], streams=("stdout", "stderr"))
    pieces = [piece for line in shown.split("\n") for piece in line.split("\r")]  # what each redraw writes
    rows = [piece for piece in pieces if first in piece]  # the CSV header, or the two JSON lines
    assert len(rows) == {"csv": 1, "jsonl": 2}[output_format]
    assert all(row.startswith(first) for row in rows), rows
    assert not any("left" in piece and first in piece for piece in pieces)


def test_sweep_rows_on_the_terminal_start_on_a_line_of_their_own():
    arguments = ["sweep", EXAMPLE2, "--param", "friction.mu", "--values", "0.2,0.3", "--format", "csv"]
    shown = in_terminal(arguments, streams=("stdout", "stderr"))
    pieces = [piece for line in shown.split("\n") for piece in line.split("\r")]
    (header,) = [piece for piece in pieces if "param,value," in piece]
    assert header.startswith("param,value,name,motion,")
