"""``python -m avsim.viz episode``: one episode of an agent, as a top-down trajectory map (PNG) and
an animated GIF of first-person frames with the binaural spectrogram beside them."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

import avsim
from avsim.frames import top_down_map


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Registers this subcommand's options."""
    parser.add_argument("--agent", choices=("oracle", "random"), default="oracle")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--preset", default="replica", choices=("replica", "mp3d"))
    parser.add_argument("--split", default="val", choices=("train", "val", "test"))
    parser.add_argument("--max-steps", type=int, default=150)
    parser.add_argument("--size", type=int, default=192, help="frame size in pixels")
    parser.add_argument("--out", type=Path, required=True)


def spectrogram_image(spectrogram: np.ndarray, height: int) -> np.ndarray:
    """Both ears' (65, T) log spectrograms stacked (left on top), as a heat-map image."""
    from matplotlib import colormaps

    stacked = np.concatenate([spectrogram[::-1, :, 0], spectrogram[::-1, :, 1]], axis=0)
    # The values are log1p magnitudes spanning many decades: show them in dB over an 80 dB range.
    decibels = 20 * np.log10(np.maximum(stacked, 1e-12))
    scaled = np.clip((decibels - decibels.max() + 80.0) / 80.0, 0.0, 1.0)
    heat = colormaps["magma"](scaled)[..., :3]
    image = Image.fromarray((heat * 255).astype(np.uint8)).resize((height // 2, height), Image.NEAREST)
    return np.asarray(image)


def run(args: argparse.Namespace) -> None:
    args.out.mkdir(parents=True, exist_ok=True)
    env = avsim.AudioGoalEnv(
        preset=args.preset,
        split=args.split,
        sensors=("depth", "rgb", "spectrogram"),
        width=args.size,
        height=args.size,
        max_steps=args.max_steps,
        oracle_actions=True,
        seed=args.seed,
    )
    rng = np.random.default_rng(args.seed)
    obs, info = env.reset(seed=args.seed)
    frames = []
    names = avsim.spaces.ACTION_NAMES
    done, step, action = False, 0, None
    while True:
        view = np.concatenate([obs["rgb"], spectrogram_image(obs["spectrogram"], args.size)], axis=1)
        caption = Image.fromarray(view)
        label = f"step {step}  d={info['distance_to_goal']:.1f} m"
        if action is not None:
            label += f"  {names[action]}"
        ImageDraw.Draw(caption).text((4, 4), label, fill=(255, 255, 0))
        frames.append(caption)
        if done:
            break
        action = int(info["oracle_action"]) if args.agent == "oracle" else int(rng.integers(0, 4))
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        step += 1
    episode = info["episode"]
    positions, trajectory, goal = env.map_data()
    world_map = top_down_map(positions, trajectory, goal, size=512)
    Image.fromarray(world_map).save(args.out / "trajectory.png")
    frames[0].save(args.out / "episode.gif", save_all=True, append_images=frames[1:], duration=250, loop=0)
    env.close()
    print(
        f"{args.agent} agent: success={episode['success']} spl={episode['spl']:.2f} sna={episode['sna']:.2f} "
        f"steps={episode['l']} → {args.out / 'trajectory.png'}, {args.out / 'episode.gif'}"
    )
