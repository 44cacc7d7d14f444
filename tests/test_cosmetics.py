"""What a user reads in the terminal: no reStructuredText markup, no float noise."""

from __future__ import annotations

from fcgrasp._cli import main


def test_plugins_prints_descriptions_without_rst_markup(capsys) -> None:
    """A description taken from a docstring (bruteforce's names its ``tester``) reads
    'the registered tester' in the listing, not 'the registered ``tester``'."""
    assert main(["plugins"]) == 0
    out = capsys.readouterr().out
    line = next(x for x in out.splitlines() if x.strip().startswith("bruteforce "))
    assert "registered tester" in line
    assert "``" not in out


def test_the_run_summary_writes_large_counts_with_thousands_separators(tmp_path, capsys) -> None:
    """K and C(n,3) read as the docs write them (167,802), not as 167802."""
    cfg = tmp_path / "c.yaml"
    cfg.write_text("contacts: {count: 20}\nrank: {top: 2}\n")
    assert main(["run", str(cfg), "--out", str(tmp_path / "c.mcap")]) == 0
    first = capsys.readouterr().out.splitlines()[0]
    assert first.startswith("run c: n = 20 contacts, K = ") and first.endswith("C(n,3) = 1,140")


def test_bench_reports_write_memory_with_separators_and_no_zero_nanoseconds() -> None:
    """'1,332 MiB' as the docs write it (was '1332 MiB'); an exact stage that never ran
    took '0 s' (was '0 ns', a figure that looks measured)."""
    from fcgrasp_bench.harness import fmt_mib, fmt_seconds

    assert fmt_mib(1332 * 2**20) == "1,332 MiB" and fmt_mib(333.4 * 2**20) == "333 MiB"
    assert fmt_seconds(0.0) == "0 s"
    assert [fmt_seconds(s) for s in (4e-7, 2e-5, 0.1462, 6.754)] == [
        "400 ns",
        "20 us",
        "146.2 ms",
        "6.75 s",
    ]
