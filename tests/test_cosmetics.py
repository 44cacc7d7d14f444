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
