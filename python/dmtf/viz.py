"""``python -m dmtf.viz episode --checkpoint PATH``: one episode of a trained policy as the GIF and
trajectory map of ``python -m avsim.viz episode`` (same frames, same floor plan), with, for DMTF
variants, a panel per step: the target queries' cross-attention share on audio vs visual tokens.

Example::

    python -m dmtf.viz episode --checkpoint runs/cpu-default/checkpoint.pt --out out/agent --seed 3
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import torch
from PIL import Image, ImageDraw, ImageFont

import avsim
from avsim.viz.episode import draw_trajectory, play_episode, save_gif
from dmtf import config as config_mod
from dmtf.checkpoint import USER_ERRORS, load_checkpoint
from dmtf.envs import env_kwargs
from dmtf.evaluate import checkpoint_agent_factory
from dmtf.figures import KIND_STYLE, is_dmtf
from dmtf.models.dmtf import AUDIO, GOAL, VISUAL, AttentionRecord


def attention_panel(record: AttentionRecord, height: int) -> np.ndarray:
    """A (height, height // 2, 3) uint8 bar of one step's cross-attention shares (mean over the
    target queries): audio on top, then visual and point goal, each labelled with its percentage."""
    width = height // 2
    shares = record.shares()[0].mean(dim=0).tolist()  # (3,) audio, visual, goal
    panel = Image.new("RGB", (width, height), (20, 20, 24))
    draw = ImageDraw.Draw(panel)
    font = ImageFont.load_default(max(8, height // 16))
    draw.text((3, 2), "attention", fill=(230, 230, 230), font=font)
    top, bottom = height // 8, height - 2
    y = float(top)
    for kind in (AUDIO, VISUAL, GOAL):
        if shares[kind] <= 0:
            continue
        label, color = KIND_STYLE[kind]
        y1 = y + shares[kind] * (bottom - top)
        draw.rectangle((4, y, width - 5, y1), fill=color)
        text = f"{label[:6]}\n{100 * shares[kind]:.0f}%"
        if y1 - y > 2.2 * font.size:  # only where the text fits inside its own bar
            draw.text(
                (7, y + 2), text, fill=(255, 255, 255), font=font, stroke_width=1, stroke_fill=(0, 0, 0)
            )
        y = y1
    return np.asarray(panel)


def _policy_actions(agent, sensors: tuple[str, ...]):
    """An avsim.viz action source over a :class:`dmtf.agents.PolicyAgent` (a batch of one env)."""
    first = [True]

    def act(obs: dict[str, np.ndarray], info: dict[str, Any]) -> int:
        batch = {k: np.asarray(obs[k])[None] for k in sensors}  # only what the policy was trained on
        action = agent.act(batch, info, np.array(first))
        first[0] = False
        return int(action[0])

    return act


def episode(args: argparse.Namespace) -> int:
    """Plays, draws and writes ``episode.gif`` and ``trajectory.png`` into ``args.out``."""
    ck = load_checkpoint(args.checkpoint)
    cfg = config_mod.from_dict(ck["config"])
    config_mod.apply_overrides(cfg, args.set)
    if args.max_steps:
        cfg.env.kwargs["max_steps"] = args.max_steps
    cfg.train.seed = args.seed
    config_mod.validate(cfg)
    if not cfg.env.id.startswith("avsim/"):
        raise ValueError(
            f"dmtf.viz draws avsim episodes; this config's env.id is {cfg.env.id!r} (--set env.id=...)"
        )
    agent = checkpoint_agent_factory(
        ck, cfg, device=torch.device("cpu"), path=args.checkpoint, deterministic=args.greedy, seed=args.seed
    )()
    kwargs = env_kwargs(cfg, split=args.split)
    kwargs.pop("autoreset_mode")  # a single env ends its episode itself
    # The frames show RGB and the spectrogram whatever the policy observes; it gets its own sensors.
    sensors = agent.policy.sensors
    kwargs["sensors"] = list(dict.fromkeys([*config_mod.check_env(cfg.env)["sensors"], "rgb", "spectrogram"]))
    env = gymnasium.make(cfg.env.id, disable_env_checker=True, **kwargs).unwrapped
    assert isinstance(env, avsim.AudioGoalEnv)
    act = _policy_actions(agent, sensors)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        if is_dmtf(agent):
            with agent.policy.fusion.recording() as records:
                recording = play_episode(
                    env, act, seed=args.seed, size=args.size, panel=lambda h: attention_panel(records[-1], h)
                )
        else:
            print(f"note: {cfg.model.variant} has no target queries: the GIF shows no attention panel")
            recording = play_episode(env, act, seed=args.seed, size=args.size)
    finally:
        env.close()
    title = f"{cfg.model.variant} ({Path(args.checkpoint).name}), {args.split} split"
    trajectory = draw_trajectory(recording, args.out / "trajectory.png", title)
    gif = save_gif(recording.frames, args.out / "episode.gif")
    ep = recording.episode
    print(
        f"{cfg.model.variant}: success={ep['success']} spl={ep['spl']:.2f} steps={int(ep['l'])} "
        f"frames={len(recording.frames)} → {trajectory}, {gif}"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m dmtf.viz", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    ep = sub.add_parser(
        "episode",
        help="one episode of a checkpoint's policy: GIF and trajectory map",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    ep.add_argument("--checkpoint", required=True, help="a dmtf checkpoint (its config, then --set)")
    ep.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="dotted override")
    ep.add_argument("--out", type=Path, default=Path("out/agent"), help="output folder")
    ep.add_argument("--seed", type=int, default=0, help="episode and action-sampling seed")
    ep.add_argument("--split", default="val", choices=("train", "val", "test"))
    ep.add_argument("--max-steps", type=int, default=0, help="episode step limit (0: the config's)")
    ep.add_argument("--size", type=int, default=192, help="frame size in pixels")
    ep.add_argument("--greedy", action="store_true", help="argmax actions instead of sampling")
    args = parser.parse_args(argv)
    try:
        return episode(args)
    except USER_ERRORS as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
