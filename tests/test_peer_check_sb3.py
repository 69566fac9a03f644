"""src/peer_check_sb3.py (side experiment): PPO-Linear against stable-baselines3's PPO still runs end to end
(a tiny budget; the real run takes minutes)."""
import tempfile

import peer_check_sb3


def test_peer_check_runs_both_implementations(tmp_path, monkeypatch):
    out, temp = tmp_path / "peer.md", tmp_path / "temp"
    temp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(temp))          # where SB3's default logger makes its folders
    assert peer_check_sb3.main(["--steps", "2048", "--eval-every", "1024", "--seeds", "0", "--out", str(out)]) == 0
    assert "| 0 |" in out.read_text() and "speed ratio" in out.read_text()
    assert not list(temp.glob("SB3-*")), "SB3 left a logger folder in the temp folder"
