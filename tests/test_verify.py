"""src/verify.py: a shipped run rerun from its spec is identical to the byte; a tampered shipped file is found,
named with its first differing row or array, and the exit code says so; bad input is one line."""
import json

import numpy as np
import pytest

import verify
from runs.batch import main as sweep_main

ARGS = ["--problem", "inverted_pendulum", "--algo", "pdrac", "--seeds", "0-1", "--steps", "1500", "--eval-every",
        "500", "--eval-episodes", "1", "--best-retest-episodes", "2", "--workers", "1", "--quiet"]


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """Two tiny runs, as a sweep ships them."""
    root = tmp_path_factory.mktemp("shipped")
    assert sweep_main([*ARGS, "--out", str(root)]) == 0
    return root / "custom" / "inverted_pendulum" / "pdrac-paper"


def test_an_untouched_run_is_identical_and_a_cell_is_every_seed(shipped, capsys):
    assert verify.main([str(shipped / "seed0"), "--quiet", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("verifying 1 run: ") and f"{shipped / 'seed0'}: identical" in out
    assert "x the pace recorded for it, so about" in out                 # the projection, scaled to this machine
    assert "1 of 1 runs identical to the shipped files" in out
    root = shipped.parent.parent.parent
    assert verify.main(["--cell", "custom/inverted_pendulum/pdrac-paper", "--data", str(root), "--quiet"]) == 0
    assert "2 of 2 runs identical" in capsys.readouterr().out


def test_a_tampered_curve_policy_or_result_is_named(shipped, tmp_path, capsys):
    import shutil

    copies = []
    for i in range(3):
        copy = tmp_path / f"copy{i}" / "custom" / "inverted_pendulum" / "pdrac-paper" / "seed1"
        shutil.copytree(shipped / "seed1", copy)
        copies.append(copy)
    curve = copies[0] / "curve.csv"
    rows = curve.read_text().splitlines()
    rows[2] = rows[2].replace(",", ",9", 1)                     # the second test's row edited
    curve.write_text("\n".join(rows) + "\n")
    with np.load(copies[1] / "policy.npz") as saved:
        arrays = {k: saved[k] for k in saved.files}
    arrays["W"] = arrays["W"] + 1.0
    np.savez(copies[1] / "policy.npz", **arrays)
    meta = json.loads((copies[2] / "run.json").read_text())
    meta["final_performance"] += 1.0
    (copies[2] / "run.json").write_text(json.dumps(meta))
    assert verify.main([*map(str, copies), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert f"{copies[0]}: DIFFERS: curve.csv differs first at row 2" in out
    assert f"{copies[1]}: DIFFERS: policy.npz differs first in W" in out
    assert f"{copies[2]}: DIFFERS: run.json's final_performance differs" in out
    assert "0 of 3 runs identical to the shipped files" in out


def test_bad_input_is_one_line(tmp_path, capsys):
    assert verify.main([str(tmp_path)]) == 1
    assert f"{tmp_path} is not a complete run folder (no run.json)" in capsys.readouterr().err
    assert verify.main(["--cell", "claims/nowhere/pdrac-paper", "--data", str(tmp_path)]) == 1
    assert "no complete run of cell 'claims/nowhere/pdrac-paper'" in capsys.readouterr().err
    (tmp_path / "run.json").write_text("{}")
    assert verify.main([str(tmp_path)]) == 1
    assert "no readable spec" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        verify.main(["--workers", "0"])


def test_the_default_sample_names_committed_runs():
    from analysis.runs_table import DATA

    assert all((DATA / "results" / name / "run.json").exists() for name in verify.DEFAULT_SAMPLE)


def test_the_blas_kernel_of_every_segment_is_recorded_and_an_ars_run_of_another_kernel_reruns_on_it(shipped, tmp_path,
                                                                                                     capsys):
    """run.json's blas_cores names the OpenBLAS kernel of each segment. A PD-RAC run (compiled: no BLAS) recorded on
    another kernel is rerun here as it is; an ARS run is rerun in a child with OPENBLAS_CORETYPE set, or, if this
    OpenBLAS lacks that kernel, on its default with a note."""
    import shutil

    from runs.folders import blas_core

    here = blas_core()
    assert json.loads((shipped / "seed0" / "run.json").read_text())["blas_cores"] == [here]
    other = "Sandybridge" if here.lower() != "sandybridge" else "Haswell"

    def relabelled(source, name):
        copy = tmp_path / name / "seed0"
        shutil.copytree(source, copy)
        meta = json.loads((copy / "run.json").read_text())
        (copy / "run.json").write_text(json.dumps({**meta, "blas_cores": [other]}))
        return copy

    pdrac = relabelled(shipped / "seed0", "pdrac")
    assert verify.main([str(pdrac), "--quiet", "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert f"{pdrac}: identical" in out and "rerunning" not in out
    ars_root = tmp_path / "ars-shipped"
    ars_args = [a if a != "pdrac" else "ars" for a in ARGS][:5] + ["0"] + ARGS[6:]
    assert sweep_main([*ars_args, "--out", str(ars_root)]) == 0
    ars = relabelled(ars_root / "custom" / "inverted_pendulum" / "ars-paper" / "seed0", "ars")
    code = verify.main([str(ars), "--quiet", "--workers", "1"])
    out = capsys.readouterr().out
    if verify.kernel_available(other):
        assert f"made on the BLAS kernel {other} on that kernel (OPENBLAS_CORETYPE={other}" in out
    else:
        assert f"made on the BLAS kernel {other}, which this machine's OpenBLAS does not run" in out
    assert code == 0 and f"{ars}: identical" in out         # InvertedPendulum's shapes do not show the kernel


def test_a_difference_says_what_the_blas_kernel_could_owe_it(tmp_path):
    def folder(name, **meta):
        path = tmp_path / name
        path.mkdir()
        spec = {"problem": "lunar_lander", "algo": "ars", "preset": "paper", "seed": 0, "steps": 1000}
        (path / "run.json").write_text(json.dumps({"spec": spec, **meta}))
        return path

    mixed = folder("mixed", blas_cores=["Haswell", "SkylakeX"])
    old = folder("old", cpu="Intel(R) Xeon(R) Processor; X86_V3 X86_V4")
    partly = folder("partly", blas_cores=["unrecorded", "SkylakeX"])
    same = folder("same", blas_cores=["SkylakeX"])
    assert "segments ran on the BLAS kernels Haswell, SkylakeX: one rerun cannot match them" in \
        verify.kernel_note(mixed, "SkylakeX")
    assert "made on Intel(R) Xeon(R) Processor with an unrecorded BLAS kernel, rerun on SkylakeX" in \
        verify.kernel_note(old, "SkylakeX")
    assert "the earlier ones are not recorded" in verify.kernel_note(partly, "SkylakeX")
    assert verify.kernel_note(same, "SkylakeX") == ""
    local, pinned = verify.by_kernel([mixed, old, same], "Haswell")
    assert local == [mixed, old] and pinned == {"SkylakeX": [same]}
    assert verify.by_kernel([same], "skylakex") == ([same], {})          # kernel names compared without case
