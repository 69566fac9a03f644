"""src/peer_check_sb3.py (side experiment): PPO-Linear against stable-baselines3's PPO still runs end to end
(a tiny budget; the real run takes minutes)."""
import peer_check_sb3


def test_peer_check_runs_both_implementations(tmp_path):
    out = tmp_path / "peer.md"
    assert peer_check_sb3.main(["--steps", "2048", "--eval-every", "1024", "--seeds", "0", "--out", str(out)]) == 0
    assert "| 0 |" in out.read_text() and "speed ratio" in out.read_text()
