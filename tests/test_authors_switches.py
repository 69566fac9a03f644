"""The authors' switches one at a time at 5M (src/authors_switches.py): which switches apply where, and the
two readings of each (against the authors' PD-RAC, and whether it closes the gap to the paper's value)."""

import numpy as np
import pytest

import authors_switches as sw
from analysis.runs_table import read_paper_table2
from synthetic_runs import retested_runs


def test_a_switch_applies_only_where_the_presets_differ_and_stands_alone():
    ip, idp = "inverted_pendulum", "inverted_double_pendulum"
    normaliser = next(s for s in sw.SWITCHES if s.fields == ("reward_normalisation",))
    assert sw.switch_overrides(idp, normaliser) == {"reward_normalisation": False}
    assert sw.switch_overrides(ip, normaliser) is None               # the authors' normaliser is off on IP
    off_by_one = next(s for s in sw.SWITCHES if s.fields == ("window_off_by_one",))
    assert sw.switch_overrides(idp, off_by_one) == {"window_off_by_one": False}
    assert sw.switch_overrides(idp, off_by_one, reverse=True) is None  # needs the windowed rule
    cells = sw.switch_cells([0, 1])
    assert len(cells) == len(sw.SWITCHES) * 2 - 1 and all(len(specs) == 2 for specs in cells.values())
    spec = cells[idp, sw.TERMINAL_MASK][0]
    assert (spec.preset, spec.overrides, spec.steps, spec.profile) == ("authors", {"terminal_mask": True},
                                                                         5_000_000, "claims")
    reverse = sw.switch_cells([0], reverse=True)
    assert reverse[idp, sw.TERMINAL_MASK][0].preset == "paper"
    assert reverse[idp, sw.TERMINAL_MASK][0].overrides == {"terminal_mask": False}


def test_each_switch_is_read_against_the_authors_pdrac_and_against_the_papers_value():
    rng = np.random.default_rng(0)
    idp, ip = "inverted_double_pendulum", "inverted_pendulum"
    loaded = {(idp, "reference"): retested_runs(3700 + 50 * rng.standard_normal(5)),
              (idp, sw.TERMINAL_MASK): retested_runs(9280 + 20 * rng.standard_normal(5)),     # closes the gap
              (idp, "sigma e^0.05 -> 1"): retested_runs(3700 + 50 * rng.standard_normal(5)),  # changes nothing
              (ip, "reference"): retested_runs([1000, 400, 1000, 150, 600]),
              (ip, sw.TERMINAL_MASK): retested_runs([1000.0] * 5),                             # every run at the cap
              (ip, "sigma e^0.05 -> 1"): retested_runs([1000, 300, 200, 1000, 500])}
    rows = {(r["problem"], r["switch"]): r for r in sw.comparisons(loaded, read_paper_table2())}
    mask, sigma = rows[idp, sw.TERMINAL_MASK], rows[idp, "sigma e^0.05 -> 1"]
    assert (mask["status"], mask["paper_status"]) == ("ahead", "reproduced")
    assert (sigma["status"], sigma["paper_status"]) == ("equivalent", "lower")
    assert mask["family"]["size"] == 2 and mask["p_holm"] >= mask["p"]
    assert rows[ip, sw.TERMINAL_MASK]["paper_status"] == "reproduced"                 # the zero-spread rule
    assert rows[ip, sw.TERMINAL_MASK]["paper_test"] == "zero-spread rank test"
    assert rows[ip, "sigma e^0.05 -> 1"]["paper_status"] in ("lower", "undecided")
    page = sw.build(loaded, list(rows.values()), read_paper_table2(), [0, 1, 2, 3, 4], False, "cmd")
    assert f"| {sw.TERMINAL_MASK} | 5 | " in page and "| higher | **closes it** |" in page
    assert "| equivalent | no |" in page


def test_the_table_of_no_runs_yet_says_so_and_bad_seeds_are_refused(tmp_path, capsys):
    out = tmp_path / "paper"
    assert sw.main(["--no-train", "--data", str(tmp_path / "none"), "--out-dir", str(out), "--seeds", "0-1"]) == 0
    page = (out / "tables" / "authors_switches.md").read_text()
    assert page.count("not run yet") == len(sw.SWITCHES) * 2 - 1
    with pytest.raises(SystemExit):
        sw.main(["--seeds", "x", "--no-train"])
    assert "seed" in capsys.readouterr().err
