"""Every page the tables stage writes is its committed file: each control experiment's page, its data and its figure,
and Table II, regenerated here from the committed run folders (``--no-train``) into a temporary folder, compare to
the byte with paper/tables/ and paper/figures/. So a test pins a page by regenerating it, not by quoting its
sentences; the values behind the sentences are tested where they are computed (verdicts.json, runs.csv)."""
import filecmp

import pytest

from conftest import REPO_ROOT

PAPER = REPO_ROOT / "paper"
PAGES = {
    "matched_control": ([], ["tables/matched_control.md", "tables/matched_control.json",
                             "figures/matched_control.png"]),
    "matched_control --profile claims": (["--profile", "claims"],
                                         ["tables/matched_control_claims.md", "tables/matched_control_claims.json",
                                          "figures/matched_control_claims.png"]),
    "rho_k_sweep": ([], ["tables/rho_k.md", "tables/rho_k.json", "figures/rho_k.png"]),
    "authors_switches": ([], ["tables/authors_switches.md", "tables/authors_switches.json"]),
    "authors_switches --reverse": (["--reverse"], ["tables/authors_switches_reverse.md",
                                                   "tables/authors_switches_reverse.json"]),
    "mujoco_control": ([], ["tables/mujoco_control.md", "tables/mujoco_control.json",
                            "figures/mujoco_control.png"]),
    "code_history": ([], ["tables/code_history.md", "tables/code_history.json", "figures/code_history.png"]),
}
"""Script (and flags) -> the committed files it writes under paper/."""
READS = {"mujoco_control": ["tables/matched_control_claims.json"]}
"""Script -> what it reads of another page's data in its output folder (the tables stage writes that first)."""


@pytest.mark.parametrize("command", list(PAGES))
def test_each_control_page_regenerates_to_its_committed_bytes(command, tmp_path, capsys):
    import importlib

    import matplotlib
    matplotlib.use("Agg")
    script = importlib.import_module(command.split()[0])
    flags, files = PAGES[command]
    for name in READS.get(command, []):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_bytes((PAPER / name).read_bytes())
    assert script.main([*flags, "--no-train", "--quiet", "--out-dir", str(tmp_path)]) == 0
    capsys.readouterr()
    for name in files:
        assert filecmp.cmp(tmp_path / name, PAPER / name, shallow=False), \
            f"paper/{name} is not what `python src/{command.split()[0]}.py {' '.join(flags)} --no-train` writes now"


def test_table2_regenerates_to_its_committed_bytes(tmp_path, capsys):
    import table2

    assert table2.main(["--out-dir", str(tmp_path)]) == 0
    capsys.readouterr()
    for name in ("table2.md", "table2.tex"):
        assert (tmp_path / name).read_text() == (PAPER / "tables" / name).read_text(), f"paper/tables/{name} is stale"
