"""What a run records of the machine and code that made it (run.json): the git commit and whether the tree was
clean, the CPU and numpy's SIMD levels, OpenBLAS's kernel, and the pinned packages' versions."""
from __future__ import annotations

import functools
import platform
import subprocess
from pathlib import Path

import numpy as np

from runs.paths import REPO_ROOT

VERSIONED_PACKAGES = ("numpy", "scipy", "gymnasium", "Box2D", "pybullet", "pybullet_envs_gymnasium", "mujoco",
                      "torch")


CODE_PATHS = ("src", "environment.txt")
"""What a run's bits depend on besides its spec: the code and the pinned packages. A run's ``git_dirty`` and a
rerun ledger row's ``-dirty`` say whether these differed from the commit (data/ and paper/ change as a campaign runs:
its paused checkpoints, its progress page)."""


def git_state(paths: tuple[str, ...] = ()) -> tuple[str, bool | None]:
    """(commit, whether tracked files differ from it: every file, or only those below ``paths``) of this checkout;
    ("unknown", None) outside git."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=REPO_ROOT, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", *paths], cwd=REPO_ROOT,
                               capture_output=True, text=True, check=True).stdout.strip() != ""
        return commit, dirty
    except (OSError, subprocess.CalledProcessError):
        return "unknown", None


def cpu_simd_features() -> list[str]:
    """The SIMD levels numpy dispatches to on this CPU beyond its baseline (X86_V3 = AVX2, X86_V4 = AVX-512, ...)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return [feature for feature in __cpu_dispatch__ if __cpu_features__.get(feature)]


def cpu_description() -> str:
    """The CPU's model name and numpy's SIMD levels on it, e.g. ``AMD EPYC; X86_V3``: which kind of machine ran."""
    model = platform.processor() or "unknown"
    try:
        names = [line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                 if line.startswith("model name")]
        model = names[0] if names else model
    except OSError:
        pass
    return f"{model}; {' '.join(cpu_simd_features()) or 'baseline SIMD only'}"


BLAS_CORENAME_FUNCTIONS = ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename", "openblas_get_corename64_",
                           "openblas_get_corename")
"""The names under which numpy's bundled OpenBLAS (or a system one) reports the kernel it chose."""


@functools.cache
def blas_core() -> str:
    """The OpenBLAS kernel numpy's BLAS calls run on in this process (e.g. ``Haswell``, ``SkylakeX``), as the
    library reports it; ``unknown`` if numpy's BLAS is not an OpenBLAS that says. OpenBLAS picks the kernel from
    the CPU when it loads (OPENBLAS_CORETYPE overrides it; so one answer per process), and kernels sum in
    different orders: ARS's update
    (np.tensordot) is the one learner step that goes through it (paper/errata.md E21)."""
    import ctypes

    numpy_dir = Path(np.__file__).resolve().parent
    libraries = sorted([*(numpy_dir.parent / "numpy.libs").glob("*openblas*"),      # Linux wheels
                        *(numpy_dir / ".dylibs").glob("*openblas*")])               # macOS wheels
    for library in libraries:
        try:
            handle = ctypes.CDLL(str(library))
        except OSError:
            continue
        for name in BLAS_CORENAME_FUNCTIONS:
            function = getattr(handle, name, None)
            if function is not None:
                function.restype = ctypes.c_char_p
                return function().decode().strip() or "unknown"
    return "unknown"


def package_versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version
    versions = {"python": platform.python_version()}
    for name in VERSIONED_PACKAGES:
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            versions[name] = "not installed"
    return versions
