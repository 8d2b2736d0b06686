"""PyFoam's log analysis (the parser pyFoamPlotWatcher and pyFoamPlotRunner use), as a library,
on rarefoam's run log and, for comparison, on dsmcFoam's.

PyFoam takes the time of each step from a line `Time = <t>` (its timeRegExp
`^(Time =|Iteration:) ([^s]+)s?$`) and the run time from `ExecutionTime = <cpu> s  ClockTime =
<wall> s` (`^ExecutionTime = (.+) s .ClockTime = (.+) s$`), as OpenFOAM's solvers print them.
rarefoam frames each progress report (every 2 s of wall time, at write times and at the end)
with these two lines, so PyFoam follows a run at the times the log reports.
"""
import re

import pytest
from PyFoam.LogAnalysis.BoundingLogAnalyzer import BoundingLogAnalyzer

TIME = re.compile(r"^Time = ([-+0-9.eE]+)$")
EXEC = re.compile(r"^ExecutionTime = ([-+0-9.eE]+) s  ClockTime = ([-+0-9.eE]+) s$")


def analyse(log):
    a = BoundingLogAnalyzer(doTimelines=True, doFiles=False)
    with open(log) as fh:
        a.analyze(fh)
    ex = a.getAnalyzer("Execution")
    times = ex.lines.getTimes() if ex.lines else []
    return a, times


def openfoam_lines(log):
    lines = open(log).read().splitlines()
    return ([float(m.group(1)) for m in map(TIME.match, lines) if m],
            [float(m.group(1)) for m in map(EXEC.match, lines) if m])


def test_dsmcfoam_log(fsp_pair):
    """The control: PyFoam reads every step of dsmcFoam's log (20 steps) and its end time."""
    _, theirs = fsp_pair
    a, times = analyse(f"{theirs}/log.dsmcFoam")
    assert float(a.getTime()) == pytest.approx(2e-5)
    assert len(times) == 20


def test_our_log_parses_as_it_is(flat_plate):
    """What PyFoam gets from rarefoam's log today: it reads the log without error, and finds as
    many execution-time entries as the log has OpenFOAM `ExecutionTime` lines, each
    at a time the log printed as `Time = <t>`."""
    log = f"{flat_plate}/log.run"
    steps, execs = openfoam_lines(log)
    a, times = analyse(log)
    assert len(times) == len(execs)
    assert all(any(abs(t - s) <= 1e-12 * max(1, abs(s)) for s in steps) for t in times)
    assert "End:" in open(log).read()


def test_our_log_has_the_openfoam_lines(flat_plate):
    """PyFoam follows a rarefoam run as it follows dsmcFoam's: the end time (1e-4 s) and a run
    time per reported step."""
    a, times = analyse(f"{flat_plate}/log.run")
    assert float(a.getTime() or "nan") == pytest.approx(1e-4)
    assert len(times) >= 2
