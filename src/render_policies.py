"""Pictures of what was learned: a short GIF of the best committed policy of each problem and algorithm.

Tables and curves say how well a policy scored, not what it does: this side stage (not part of the main job)
shows it. For every (problem, algorithm) with runs in data/ (by default of the shipped profiles: claims at the
paper's 5M samples, medium and quick), it picks the run whose best-so-far policy scored highest when re-tested
at the end of its run (run.json ``best_policy_retest_mean``; ties go to the run with more samples, then the lower
seed) and lets that policy (the ``best_*`` arrays of its policy.npz, prefix stripped) play one deterministic
(mean-action) episode in the problem's own env, seeded with the run's re-test seed: the episode is the first of
the run's re-test. Each GIF shows the algorithm, the return of the episode it shows, the run's re-test mean and
the run it came from, drawn under the frames and stored as JSON in the GIF's comment;
paper/figures/policies/README.md, rebuilt from the comments of every GIF in the folder, gives the same captions.

Rendering is headless. Box2D and classic-control problems draw themselves through gymnasium's ``rgb_array``
mode (pygame on an off-screen surface); the pybullet pendulums through pybullet's CPU TinyRenderer
(``getCameraImage`` with ``ER_TINY_RENDERER``) from a fixed side-on camera, so no OpenGL context is needed.
The env is problems.make_env's, with the wrappers training used. The episode is played twice, once without
rendering and once with, and the two returns must be equal: rendering must not change the episode. Both
renderers and the GIF writer are deterministic, so the same data gives the same GIF bytes.

    python src/render_policies.py                                    # all 24 GIFs and the index
    python src/render_policies.py --problems lunar_lander --algorithms pdrac,ppo_linear --max-frames 100
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")   # before gymnasium's renderers import pygame:
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")          # no window, no audio device, no greeting
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from algorithms.agents import frozen_policy
from algorithms.names import ALGORITHM_NAMES, PROBLEM_NAMES, ChoiceError, parse_names
from algorithms.problems import Problem, action_box, get_problem, make_env
from analysis.runs_table import DATA, Run, load_runs_reporting, no_runs_message
from runs.experiment import play_episode
from runs.folders import RunFolderError, read_policies
from runs.paths import REPO_ROOT
from runs.profiles import PROFILES

OUT = REPO_ROOT / "paper" / "figures" / "policies"
SHIPPED_PROFILES = ("claims", "medium", "quick")
"""The profiles of Table II's committed runs (data/README.md), the paper's 5M budget first; other profiles' runs
compete only if asked for."""
REPORTED_PROFILES = [name for name, profile in PROFILES.items() if profile.reported]
"""Profiles of Table II's runs (runs_table.is_table_run); a control profile's runs are not a cell's."""
FRAME_MS = 50
"""How long each frame shows (20 frames a second, whatever the env's own rate: the caption counts steps)."""
LAST_FRAME_MS = 1500
"""The episode's last frame is held, so that how it ended can be seen."""
PALETTE_COLOURS = 64
"""Colours of the one palette all of a GIF's frames share (no flicker between frames, small files)."""
BULLET_CAMERA = {"cameraTargetPosition": [0.0, 0.0, 0.3], "distance": 2.2, "yaw": 0.0, "pitch": -8.0,
                 "roll": 0.0, "upAxisIndex": 2}
"""Side-on view of the pendulums' rail (x in [-1, 1]) and poles (hanging at the start of Swingup, up to 1.2 m)."""
BULLET_ASPECT = 4 / 3
BULLET_FAR_PLANE = 4.0
"""Metres from the camera beyond which nothing is drawn: the poles are about 2.2 m away, the Inverted Double
Pendulum's checkered floor (3 m below its rail) at least 5 m, so it is left out, as the other two have none."""
MIN_WIDTH = 240
"""The narrowest GIF whose caption still fits in a legible font."""
MIN_FONT_SIZE = 8
CAPTION_BACKGROUND, CAPTION_TEXT = (32, 32, 32), (235, 235, 235)


# ----------------------------------------------------------------------------- which policy
def best_runs(runs: list[Run], problems, algorithms, profiles) -> dict[tuple[str, str], Run]:
    """Per (problem, algorithm) among the given ones, the run of the given profiles whose best-so-far policy
    re-tested best.

    Ties (e.g. every InvertedPendulum run re-tests at 1000) go to the run with more samples, then the lower seed,
    then preset and profile by name, so the choice does not depend on the order runs were found in. Runs without
    a re-test are left out. The result is in Table II's order (problems, then algorithms).
    """
    ranked = sorted((r for r in runs if r.key.problem in problems and r.key.algo in algorithms
                     and r.key.profile in profiles and not math.isnan(r.best_policy_retest)),
                    key=lambda r: (-r.best_policy_retest, -r.steps, r.meta["spec"]["seed"], r.key.preset,
                                   r.key.profile))
    chosen: dict[tuple[str, str], Run] = {}
    for run in ranked:
        chosen.setdefault(run.key[:2], run)
    return dict(sorted(chosen.items(), key=lambda item: table_order(*item[0])))


def table_order(problem: str, algorithm: str) -> tuple[int, int]:
    """Where (problem, algorithm) comes in Table II: problems by column, then algorithms by row."""
    return list(PROBLEM_NAMES).index(problem), list(ALGORITHM_NAMES).index(algorithm)


# ----------------------------------------------------------------------------- playing and rendering
def frame_steps(length: int, max_frames: int) -> list[int]:
    """The states drawn of an episode of ``length`` steps: every k-th from the reset (state 0) and the last one
    (state ``length``), with k the smallest stride that keeps them within ``max_frames`` (>= 2)."""
    stride = max(1, math.ceil(length / (max_frames - 1)))
    return [*range(0, length, stride), length]


def gym_frame(env, width: int) -> Image.Image:
    """The env's own ``rgb_array`` drawing, scaled to ``width`` pixels."""
    pixels = env.unwrapped.render()
    height = round(width * pixels.shape[0] / pixels.shape[1])
    return Image.fromarray(pixels).resize((width, height), Image.Resampling.LANCZOS)


def bullet_frame(env, width: int) -> Image.Image:
    """The pybullet scene from BULLET_CAMERA, drawn by the CPU TinyRenderer at ``width`` pixels.

    The envs' own ``rgb_array`` mode works headless too (it asks for the OpenGL renderer, which a DIRECT
    connection answers with the TinyRenderer), but from a camera 3 m away looking down at 30 degrees; asking for
    the TinyRenderer here says which renderer draws, and the camera and far plane are ours.
    """
    import pybullet

    client = env.unwrapped._p
    height = round(width / BULLET_ASPECT)
    view = client.computeViewMatrixFromYawPitchRoll(**BULLET_CAMERA)
    projection = client.computeProjectionMatrixFOV(fov=60, aspect=BULLET_ASPECT, nearVal=0.1,
                                                 farVal=BULLET_FAR_PLANE)
    _, _, rgba, _, _ = client.getCameraImage(width, height, viewMatrix=view, projectionMatrix=projection,
                                             renderer=pybullet.ER_TINY_RENDERER)
    return Image.fromarray(np.reshape(np.asarray(rgba, dtype=np.uint8), (height, width, 4))[:, :, :3])


def rendered_episode(problem: Problem, parameters: dict, learner: str, seed: int,
                     draw_at: list[int] | None = None, width: int = 320) -> tuple[float, int, list[Image.Image]]:
    """(return, length, frames) of one deterministic episode of the policy from a fresh env reset with ``seed``,
    played by a test's loop (experiment.play_episode). With ``draw_at`` the states of those step numbers are
    drawn (``width`` pixels wide); without it nothing is rendered (a Box2D env is not even told to render)."""
    env = make_env(problem)
    draw = bullet_frame if problem.family == "bullet" else gym_frame
    if draw_at is not None and problem.family != "bullet":
        # What gymnasium.make(..., render_mode=) sets, on make_env's env. LunarLander then also makes exhaust
        # particles (Box2D bodies that collide with the ground only) and fades them per drawn frame, so with
        # frames skipped they linger longer than on screen; the equal-returns check covers them.
        env.unwrapped.render_mode = "rgb_array"
    box = action_box(env)
    policy = frozen_policy(parameters, box.low, box.high, learner)
    wanted = set(draw_at or ())
    frames: list[Image.Image] = []

    def draw_wanted(length: int) -> None:
        if length in wanted:
            frames.append(draw(env, width))

    episode = play_episode(env, policy.deterministic_action, seed, after_step=draw_wanted)
    env.close()
    return episode.total, len(episode.rewards), frames


# ----------------------------------------------------------------------------- captions and the GIF
def caption_lines(meta: dict, step: int) -> list[tuple[str, str]]:
    """The caption under a frame, as (left, right) text per line."""
    return [(f"{ALGORITHM_NAMES[meta['algorithm']]} on {PROBLEM_NAMES[meta['problem']]}",
             f"step {step}/{meta['episode_length']}"),
            (f"return {meta['episode_return']:.1f} in this episode; re-test mean {meta['retest_mean']:.1f}", ""),
            (f"best policy of seed {meta['seed']}, {meta['preset']} preset, {meta['profile']}, "
             f"{short_count(meta['samples'])} samples", "")]


def short_count(n: int) -> str:
    """170000 -> 170k, 5000000 -> 5M (the caption's width is tight; the index gives the full number)."""
    for size, suffix in ((1_000_000, "M"), (1_000, "k")):
        if n >= size:
            return f"{n / size:.4g}{suffix}"
    return str(n)


def fitting_font(lines: list[tuple[str, str]], width: int) -> ImageFont.FreeTypeFont:
    """Pillow's built-in font at the largest size (at most width / 28, at least MIN_FONT_SIZE) at which every line
    fits ``width``."""
    for size in range(max(MIN_FONT_SIZE, width // 28), MIN_FONT_SIZE, -1):
        font = sized_font(size)
        if all(font.getlength(left + "  " + right) + 8 <= width for left, right in lines):
            return font
    return sized_font(MIN_FONT_SIZE)


def sized_font(size: int) -> ImageFont.FreeTypeFont:
    """Pillow's built-in font at ``size`` (RuntimeError where Pillow lacks FreeType, which sized fonts need)."""
    font = ImageFont.load_default(size=size)
    if not isinstance(font, ImageFont.FreeTypeFont):
        raise RuntimeError("Pillow has no FreeType here: the captions need its sized fonts")
    return font


def captioned(frame: Image.Image, meta: dict, step: int,
              font: ImageFont.FreeTypeFont) -> Image.Image:
    """The frame with its caption in a dark band below it."""
    lines = caption_lines(meta, step)
    line_height = int(font.size) + 3
    out = Image.new("RGB", (frame.width, frame.height + len(lines) * line_height + 4), CAPTION_BACKGROUND)
    out.paste(frame, (0, 0))
    draw = ImageDraw.Draw(out)
    for i, (left, right) in enumerate(lines):
        y = frame.height + 3 + i * line_height
        draw.text((4, y), left, font=font, fill=CAPTION_TEXT)
        if right:
            draw.text((frame.width - 4, y), right, font=font, fill=CAPTION_TEXT, anchor="ra")
    return out


def write_gif(frames: list[Image.Image], path: Path, comment: str) -> None:
    """Frames as one looping GIF with a palette shared by all frames (taken from up to 16 of them)."""
    sample = frames[:: max(1, len(frames) // 16)]
    montage = Image.new("RGB", (frames[0].width, frames[0].height * len(sample)))
    for i, frame in enumerate(sample):
        montage.paste(frame, (0, i * frame.height))
    palette = montage.quantize(colors=PALETTE_COLOURS, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    indexed = [frame.quantize(palette=palette, dither=Image.Dither.NONE) for frame in frames]
    path.parent.mkdir(parents=True, exist_ok=True)
    indexed[0].save(path, save_all=True, append_images=indexed[1:], loop=0, optimize=False, comment=comment,
                    duration=[FRAME_MS] * (len(frames) - 1) + [LAST_FRAME_MS])


def gif_name(problem: str, algorithm: str) -> str:
    """The GIF file of (problem, algorithm) in the output folder."""
    return f"{problem}-{algorithm}.gif"


def render_best_policy(run: Run, data_root: Path, out: Path, max_frames: int, width: int) -> dict:
    """Play and draw the run's best-so-far policy (see the module docstring); write its GIF; return its caption
    data (what the GIF's comment holds)."""
    problem_name, algorithm, preset, profile, samples = run.key
    problem = get_problem(problem_name)
    parameters = read_policies(run.folder / "policy.npz")["best"]
    learner = run.meta["config"].get("learner", "compiled")
    seed = int(run.meta["seeds"]["retest_env"])
    episode_return, length, _ = rendered_episode(problem, parameters, learner, seed)
    steps = frame_steps(length, max_frames)
    drawn_return, drawn_length, frames = rendered_episode(problem, parameters, learner, seed, steps, width)
    if (drawn_return, drawn_length) != (episode_return, length):
        raise RuntimeError(f"{run.folder}: rendering changed the episode (return {drawn_return!r} in {drawn_length} "
                           f"steps, {episode_return!r} in {length} without rendering)")
    folder = run.folder.resolve()
    meta = {"problem": problem_name, "algorithm": algorithm, "preset": preset, "profile": profile,
            "samples": samples, "seed": run.seed,
            "run": str(folder.relative_to(data_root.resolve()) if folder.is_relative_to(data_root.resolve())
                       else folder),
            "episode_seed": seed, "episode_return": episode_return, "episode_length": length,
            "retest_mean": run.best_policy_retest, "retest_std": float(run.meta["best_policy_retest_std"]),
            "retest_episodes": int(run.meta["best_policy_retest_episodes"]),
            "renderer": "pybullet TinyRenderer" if problem.family == "bullet" else "gymnasium rgb_array (pygame)",
            "frames": len(frames)}
    font = fitting_font(caption_lines(meta, length), width)      # the last step's caption is the widest
    write_gif([captioned(f, meta, step, font) for f, step in zip(frames, steps, strict=True)],
              out / gif_name(problem_name, algorithm), json.dumps(meta, sort_keys=True))
    return meta


# ----------------------------------------------------------------------------- the index
def read_caption(path: Path) -> dict | None:
    """The caption data a GIF of this script carries in its comment (None for any other GIF)."""
    try:
        with Image.open(path) as gif:
            meta = json.loads(gif.info.get("comment", b"").decode())
    except (OSError, ValueError):
        return None
    return meta if isinstance(meta, dict) and {"problem", "algorithm"} <= meta.keys() else None


def index_markdown(captions: list[dict]) -> str:
    """README.md of the GIF folder: one table per problem, a GIF and its caption per algorithm."""
    lines = ["# What was learned: the best committed policy of each problem and algorithm", "",
             "Generated by `python src/render_policies.py` (do not edit). For each problem and algorithm, the run "
             f"of the shipped profiles ({', '.join(SHIPPED_PROFILES)}, unless `--profiles` said otherwise; each "
             "caption names its run's budget) whose best-so-far "
             "policy scored highest when re-tested at the end of its run (run.json `best_policy_retest_mean`, over "
             "fresh episodes; ties go to the run with more samples, then the lower seed) is chosen, and that "
             "best-so-far policy (the `best_*` arrays of its policy.npz) plays one deterministic (mean-action) "
             "episode from the run's re-test seed: the first episode of its re-test. *return* is that episode's "
             "return (raw env reward), so it can differ from the re-test mean. Every k-th step is drawn (and the "
             "last), at 20 frames a second; the caption counts the steps.", "",
             "Box2D and classic-control problems are drawn by gymnasium's `rgb_array` mode (pygame, off-screen), "
             "the pybullet pendulums by pybullet's CPU TinyRenderer from a fixed side-on camera. The episode is "
             "played once without rendering and once with, and the two returns are checked to be equal.", ""]
    captions = sorted(captions, key=lambda m: table_order(m["problem"], m["algorithm"]))
    for problem in PROBLEM_NAMES:
        cells = [m for m in captions if m["problem"] == problem]
        if not cells:
            continue
        lines += [f"## {PROBLEM_NAMES[problem]}", "",
                  "| " + " | ".join(ALGORITHM_NAMES[m["algorithm"]] for m in cells) + " |",
                  "|" + "---|" * len(cells),
                  "| " + " | ".join(f"![{ALGORITHM_NAMES[m['algorithm']]} on {PROBLEM_NAMES[problem]}]"
                                    f"({gif_name(problem, m['algorithm'])})" for m in cells) + " |",
                  "| " + " | ".join(
                      f"return **{m['episode_return']:.1f}** ({m['episode_length']} steps); re-test "
                      f"{m['retest_mean']:.1f} ± {m['retest_std']:.1f} over {m['retest_episodes']} episodes; "
                      f"{m['preset']} preset, {m['profile']} profile, {m['samples']:,} samples, seed {m['seed']} "
                      f"(`{m['run']}`)" for m in cells) + " |", ""]
    return "\n".join(lines)


def write_index(out: Path) -> Path:
    """Rebuild README.md from every GIF of this script in ``out`` (also those of earlier, filtered calls)."""
    captions = [m for m in map(read_caption, sorted(out.glob("*.gif"))) if m is not None]
    path = out / "README.md"
    path.write_text(index_markdown(captions))
    return path


# ----------------------------------------------------------------------------- command line
def integer_at_least(minimum: int):
    """An argparse type: an integer >= ``minimum``."""
    def integer(text: str) -> int:
        value = int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {value}")
        return value
    return integer


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=DATA / "results",
                        help="folder searched for run folders (default: data/results)")
    parser.add_argument("--skip-bad-runs", action="store_true",
                        help="go on without run folders that fail their checks, listing them, instead of stopping")
    parser.add_argument("--out", type=Path, default=OUT,
                        help="folder of the GIFs and their README.md index (default: paper/figures/policies)")
    parser.add_argument("--problems", default=",".join(PROBLEM_NAMES),
                        help=f"comma-separated problems (default: all): {', '.join(PROBLEM_NAMES)}")
    parser.add_argument("--algorithms", default=",".join(ALGORITHM_NAMES),
                        help=f"comma-separated algorithms (default: all): {', '.join(ALGORITHM_NAMES)}")
    parser.add_argument("--profiles", default=",".join(SHIPPED_PROFILES),
                        help=f"comma-separated profiles whose runs compete (default: {','.join(SHIPPED_PROFILES)}, "
                             f"the committed runs): {', '.join(REPORTED_PROFILES)}")
    parser.add_argument("--max-frames", type=integer_at_least(2), default=150,
                        help="frames per GIF at most: every k-th step of the episode is drawn, and its last one "
                             "(default: 150)")
    parser.add_argument("--width", type=integer_at_least(MIN_WIDTH), default=320,
                        help=f"GIF width in pixels, at least {MIN_WIDTH} (default: 320)")
    args = parser.parse_args(argv)
    try:
        problems = parse_names("problem", args.problems, PROBLEM_NAMES)
        algorithms = parse_names("algorithm", args.algorithms, ALGORITHM_NAMES)
        profiles = parse_names("profile", args.profiles, REPORTED_PROFILES)
    except ChoiceError as err:
        parser.error(str(err))
    chosen = best_runs(load_runs_reporting(args.data, skip_bad=args.skip_bad_runs), problems, algorithms, profiles)
    if not chosen:
        print(no_runs_message(args.data), file=sys.stderr)
        return 1
    missing = [f"{p}/{a}" for p in problems for a in algorithms if (p, a) not in chosen]
    if missing:
        print(f"no re-tested {'/'.join(profiles)} runs under {args.data} for: {', '.join(missing)}",
              file=sys.stderr)
    for i, run in enumerate(chosen.values(), 1):
        start = time.perf_counter()
        try:
            meta = render_best_policy(run, args.data, args.out, args.max_frames, args.width)
        except RunFolderError as err:
            print(f"error: {err}", file=sys.stderr)
            return 1
        path = args.out / gif_name(meta["problem"], meta["algorithm"])
        print(f"[{i}/{len(chosen)}] {path}: {meta['run']} (re-test mean {meta['retest_mean']:.1f}), episode "
              f"return {meta['episode_return']:.1f} in {meta['episode_length']} steps, {meta['frames']} frames, "
              f"{path.stat().st_size / 1024:.0f} KB, {time.perf_counter() - start:.1f} s", flush=True)
    print(f"wrote {write_index(args.out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
