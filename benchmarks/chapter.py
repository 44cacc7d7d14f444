"""The source chapter's own figures (Tables 5.1-5.3, Figure 5.6), for side-by-side reports.

Copied from the source chapter (docs/algorithm.md), section 5.5: n = 200 contacts,
friction arctan(1120/6351) ~ 10.001 degrees, objects (a)-(i) of its Figure 3.4. NSC-AF is
the chapter's name for FINDFG; "modified" is its version without Case (b).
"""

from __future__ import annotations

from .report import Table

__all__ = ["TABLE_5_1", "TABLE_5_2", "TABLE_5_3", "FIG_5_6_CROSSOVER", "chapter_tables"]

# object: (NSC-AF seconds, running time ratio % of NSC, BM, LLC, GJK, Liu, ZW)
TABLE_5_1_TESTERS = ("nsc", "bm", "llc", "gjk", "liu", "zw")
TABLE_5_1 = {
    "(a)": (1.72, 46.89, 84.06, 131.65, 442.12, 1369.87, 3022.28),
    "(b)": (1.41, 58.37, 94.47, 106.38, 443.12, 1740.99, 2340.35),
    "(c)": (1.71, 53.69, 90.81, 118.27, 472.42, 1486.42, 3087.47),
    "(d)": (1.40, 64.91, 90.44, 125.18, 495.44, 1754.49, 2394.29),
    "(e)": (1.39, 66.50, 87.03, 135.45, 486.82, 1777.16, 2383.21),
    "(f)": (1.38, 67.01, 88.61, 130.75, 477.37, 1843.15, 2352.57),
    "(g)": (1.41, 64.20, 92.97, 126.28, 494.53, 1747.73, 2448.15),
    "(h)": (1.53, 55.83, 94.95, 130.41, 514.42, 1611.99, 3033.36),
    "(i)": (1.50, 57.12, 82.09, 125.37, 480.76, 1632.76, 2853.06),
    "avg": (1.49, 59.39, 89.49, 125.52, 478.55, 1662.73, 2657.20),
}
# object: (original seconds, modified seconds, ratio %); Case (b) exclusive: "-" (none) for all
TABLE_5_2 = {
    "(a)": (1.719, 1.339, 77.89),
    "(b)": (1.410, 1.041, 73.83),
    "(c)": (1.708, 1.349, 78.98),
    "(d)": (1.402, 1.057, 75.39),
    "(e)": (1.388, 1.046, 75.36),
    "(f)": (1.379, 1.041, 75.49),
    "(g)": (1.408, 1.062, 75.43),
    "(h)": (1.526, 1.128, 73.92),
    "(i)": (1.502, 1.123, 74.77),
    "avg": (1.494, 1.132, 75.67),
}
# object: (solutions reported with repeats, unique, ratio % = unique / total)
TABLE_5_3 = {
    "(a)": (2001341, 538395, 26.90),
    "(b)": (523700, 137598, 26.27),
    "(c)": (1725166, 463537, 26.87),
    "(d)": (509383, 146353, 28.73),
    "(e)": (499764, 140013, 28.02),
    "(f)": (446864, 122081, 27.32),
    "(g)": (568683, 163627, 28.77),
    "(h)": (891927, 369807, 41.46),
    "(i)": (744453, 315531, 42.38),
}
# Figure 5.6: object (d), n = 50..1500 step 50, modified NSC-AF against NSC
FIG_5_6_CROSSOVER = 220


def chapter_tables() -> list[Table]:
    """The chapter's three tables as report tables (no CSV records: nothing measured)."""
    t1 = Table(
        "seed_table5_1",
        "Seed Table 5.1 (its figures): NSC-AF time and each tester's time as % of it",
        ["Object", "NSC-AF (s)", *(f"{t.upper()} %" for t in TABLE_5_1_TESTERS)],
        [[k, f"{v[0]:.2f}", *(f"{x:,.2f}" for x in v[1:])] for k, v in TABLE_5_1.items()],
    )
    t2 = Table(
        "seed_table5_2",
        "Seed Table 5.2 (its figures): with (original) and without (modified) Case (b)",
        ["Object", "original (s)", "modified (s)", "ratio %", "Case (b) exclusive"],
        [[k, f"{a:.3f}", f"{b:.3f}", f"{r:.2f}", "-"] for k, (a, b, r) in TABLE_5_2.items()],
    )
    t3 = Table(
        "seed_table5_3",
        "Seed Table 5.3 (its figures): solutions reported with repeats and unique",
        ["Object", "total", "unique", "ratio %"],
        [[k, f"{a:,}", f"{b:,}", f"{r:.2f}"] for k, (a, b, r) in TABLE_5_3.items()],
    )
    return [t1, t2, t3]
