"""A pytest plugin that counts the hostile corpus's cases by outcome class.

Run ``PYTHONPATH=tests/hostile python -m pytest -q -p classify tests/hostile``. Each failing
case is classed by the exception that ended it: ``hang`` (no answer within the case's time
limit, :func:`corpus.within`), ``silent wrong answer`` (an assertion failed, or a documented
refusal did not come), ``other named error`` (a GraspoptError, but not the documented one) or
``raw crash`` (any other exception, or a module that does not even import). The counts are
printed at the end of the run.
"""

from __future__ import annotations

from collections import Counter

_COUNTS: Counter[str] = Counter()
KINDS = ("passed", "raw crash", "silent wrong answer", "hang", "other named error", "skipped")


def _kind(report) -> str:  # noqa: ANN001
    crash = getattr(report.longrepr, "reprcrash", None)
    message = crash.message if crash is not None else str(report.longrepr)
    if message.startswith("Failed: hang"):
        return "hang"
    if message.startswith("AssertionError") or "DID NOT RAISE" in message:
        return "silent wrong answer"
    if message.startswith("graspopt.errors."):
        return "other named error"
    return "raw crash"


def pytest_runtest_logreport(report) -> None:  # noqa: ANN001, D103
    if report.when == "call" or (report.when == "setup" and not report.passed):
        _COUNTS["passed" if report.passed else "skipped" if report.skipped else _kind(report)] += 1


def pytest_collectreport(report) -> None:  # noqa: ANN001, D103
    if report.failed:
        _COUNTS["raw crash"] += 1


def pytest_terminal_summary(terminalreporter) -> None:  # noqa: ANN001, D103
    terminalreporter.write_line(f"hostile corpus: {sum(_COUNTS.values())} cases")
    for kind in KINDS:
        terminalreporter.write_line(f"  {kind}: {_COUNTS.get(kind, 0)}")
