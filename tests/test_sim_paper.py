"""The paper's Tables 2, 3 and 4 in sim/paper.py against the cells of the paper's text, parsed here."""

import re

import pytest

from admitgym.sim.paper import FIGURES, PAPER, TABLES, UNITS

# Tables 2 and 3 side by side, cells as the paper prints them: signal, Table 2 cN and cP, Table 3 cN and cP.
TABLES_2_3 = """\
q [rad]	2.53×10^{-3}	6.91×10^{-4}	1.65×10^{-4}	1.20×10^{-4}
v [rad/s]	2.17×10^{-2}	0.18×10^{-2}	4.88×10^{-3}	1.66×10^{-3}
a [rad/s ²]	2.32	0.19	0.60	0.19
j [rad/s ³]	2.99×10^2	1.00×10^2	1.55×10^2	0.96×10^2
\\hat{f}_c [Nm]	7.21	0.81	1.95	0.75
"""
# Table 4 as the paper prints it: joint, controller cN, controller cP.
TABLE_4 = """\
Joint 0	2.48 Nm	0.70 Nm
Joint 1	2.30 Nm	0.93 Nm
Joint 2	0.86 Nm	0.35 Nm
Joint 3	0.17 Nm	0.08 Nm
Joint 4	0.11 Nm	0.06 Nm
Joint 5	0.06 Nm	0.04 Nm
"""
#: The paper's row labels to the keys of PAPER and their units.
SIGNALS = {"q": ("q", "rad"), "v": ("v", "rad/s"), "a": ("a", "rad/s ²"), "j": ("j", "rad/s ³"),
           "\\hat{f}_c": ("f_c", "Nm")}  # fmt: skip


def number(text):
    """'2.53×10^{-3}', '2.99×10^2', '0.60' or '0.70 Nm' as a float."""
    m = re.fullmatch(r"([0-9.]+)(?:×10\^(?:\{(-?\d+)\}|(\d+)))?(?: Nm)?", text.strip())
    assert m, text
    exponent = m.group(2) or m.group(3) or "0"
    return float(m.group(1)) * 10.0 ** int(exponent)


def rows(table):
    return [line.split("\t") for line in table.splitlines()]


def test_the_parser_reads_the_papers_notation():
    assert number("2.53×10^{-3}") == pytest.approx(0.00253)
    assert number("2.99×10^2") == pytest.approx(299.0) and number("0.70 Nm") == 0.70


@pytest.mark.parametrize(("scenario", "column"), [("hand", 1), ("contact", 3)])
def test_tables_2_and_3_match_the_paper(scenario, column):
    seen = set()
    for row in rows(TABLES_2_3):
        label, cn, cp = row[0], row[column], row[column + 1]
        name, unit = label.split(" [")
        key, want_unit = SIGNALS[name]
        assert unit == want_unit + "]"
        assert UNITS[key] == want_unit.replace(" ²", "^2").replace(" ³", "^3")
        assert PAPER[scenario]["cN"][key] == pytest.approx(number(cn), rel=1e-12)
        assert PAPER[scenario]["cP"][key] == pytest.approx(number(cp), rel=1e-12)
        seen.add(key)
    assert seen == set(PAPER[scenario]["cN"]) == set(PAPER[scenario]["cP"])  # nothing added nor left out


def test_table_4_matches_the_paper_joint_by_joint():
    parsed = rows(TABLE_4)
    assert [r[0] for r in parsed] == [f"Joint {j}" for j in range(6)]
    assert PAPER["circle"]["cN"]["f_c_hp"] == pytest.approx([number(r[1]) for r in parsed], rel=1e-12)
    assert PAPER["circle"]["cP"]["f_c_hp"] == pytest.approx([number(r[2]) for r in parsed], rel=1e-12)
    assert set(PAPER["circle"]["cN"]) == set(PAPER["circle"]["cP"]) == {"f_c_hp"}


def test_every_figure_is_smaller_with_cp_as_the_paper_concludes():
    for scenario, by in PAPER.items():
        for key, cn in by["cN"].items():
            cp = by["cP"][key]
            pairs = zip(cn, cp) if isinstance(cn, list) else [(cn, cp)]
            assert all(0 < b < a for a, b in pairs), (scenario, key)


def test_each_scenario_names_its_table_and_figure():
    # Table 2 / Fig. 8: Experiment I (hand); Table 3 / Fig. 9: II (contact); Table 4 / Fig. 10: III (circle)
    assert TABLES == {"hand": "Table 2", "contact": "Table 3", "circle": "Table 4"}
    assert FIGURES == {"hand": "Fig. 8", "contact": "Fig. 9", "circle": "Fig. 10"}
    assert set(PAPER) == set(TABLES) == set(FIGURES)
