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
