"""A sweep's runs on Ray (``--backend ray``): a local Ray instance, or a cluster whose head ``--address`` names and
whose every node mounts --out at the same path (checked before any run). The runs are runs.batch.compute, as on
the local pool; the driver records each one (runs.batch.record)."""
from __future__ import annotations

import os
import secrets
import shutil
import socket
import sys
import tempfile
import traceback
from collections.abc import Callable
from pathlib import Path

from runs.batch import CHECKPOINT, ONE_THREAD, Sweep, compute
from runs.experiment import RunSpec
from runs.folders import run_folder


def check_ray_address(address: str) -> None:
    """Fail fast, with a clear message, if a Ray head is not reachable at host:port."""
    host, _, port = address.replace("ray://", "").rpartition(":")
    try:
        with socket.create_connection((host or "127.0.0.1", int(port)), timeout=3):
            pass
    except (OSError, ValueError) as err:
        raise ConnectionError(f"cannot reach a Ray cluster at {address!r} ({err}); start one with "
                              "'ray start --head' or omit --address for a local Ray instance") from None


def _write_token(path: str, token: str) -> None:
    """On a worker: write ``token`` into ``path`` (check_shared_out's probe)."""
    Path(path).write_text(token)


def check_shared_out(out: Path, writers: dict[str, Callable[[str, str], None]]) -> None:
    """ConnectionError (one line) unless a file each node's worker writes under ``out`` appears on the driver:
    workers write checkpoints and the driver the results into the same folders, so on a cluster --out must be
    one folder every node shares. ``writers``: node name -> write(path, token), running _write_token there."""
    for node, write in writers.items():
        token = secrets.token_hex(8)
        probe = Path(out).resolve() / f".shared-out-probe-{token}"
        try:
            write(str(probe), token)
            seen = probe.exists() and probe.read_text() == token
        except Exception:                              # the folder is not there on that node: not shared
            seen = False
        finally:
            probe.unlink(missing_ok=True)
        if not seen:
            raise ConnectionError(f"--out {out} is not shared with the Ray worker on node {node} (a file it wrote "
                                  "there does not appear here): give a folder every node mounts at the same path")


def run_ray(due: list[RunSpec], sweep: Sweep) -> None:
    """The due runs as Ray tasks (one CPU each) on a local Ray instance or the cluster at ``sweep.address``; each
    finished run recorded by the driver (Sweep.record), into --out, which every node must share."""
    import ray

    out, address = Path(sweep.out).resolve(), sweep.address  # a worker's paths must not depend on its working folder
    temp = None
    if address:
        check_ray_address(address)
        ray.init(address=address, log_to_driver=False)
    else:
        # A local instance: its session files in a short-lived temp dir (Unix socket paths must stay
        # short), and its auth token in the environment rather than in ~/.ray.
        temp = tempfile.mkdtemp(prefix="pdrac-ray-")
        os.environ.setdefault("RAY_AUTH_TOKEN", secrets.token_hex(32))
        ray.init(num_cpus=sweep.workers, include_dashboard=False, log_to_driver=False, _temp_dir=temp)
    try:
        src = str(Path(__file__).resolve().parents[1])     # src/: the scripts' folder, above the wings
        env_vars = {"PYTHONPATH": os.pathsep.join([src, *sys.path]), **ONE_THREAD}
        if address:                                    # a cluster: every node's workers must see the driver's --out
            from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

            writer = ray.remote(num_cpus=0, runtime_env={"env_vars": env_vars})(_write_token)
            nodes = [n for n in ray.nodes() if n.get("Alive")]  # type: ignore[no-untyped-call]  # ray leaves it untyped
            check_shared_out(out, {n.get("NodeManagerAddress", n["NodeID"]): (   # mypy cannot infer this lambda
                lambda path, token, node=n["NodeID"]: ray.get(writer.options(  # type: ignore[misc]
                    scheduling_strategy=NodeAffinitySchedulingStrategy(node_id=node, soft=False)).remote(path, token)))
                for n in nodes})
        remote = ray.remote(num_cpus=1, runtime_env={"env_vars": env_vars})(compute)
        refs = {remote.remote(  # type: ignore[call-arg]  # ray's overloads type compute's 3 required arguments only
            spec, str(run_folder(out, spec) / CHECKPOINT), sweep.checkpoint_every, None, sweep.deadline): spec
            for spec in due}
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            spec = refs[done[0]]
            try:
                computed = ray.get(done[0])
            except Exception:
                computed = (None, traceback.format_exc(), 0.0)
            sweep.on_progress((spec.problem, spec.algo, spec.preset, spec.seed), spec.steps)
            sweep.record(spec, computed)
    finally:
        ray.shutdown()
        if temp is not None:
            shutil.rmtree(temp, ignore_errors=True)
