"""The evaluation's pictures: trajectory maps on the floor plan (the paper's Fig. 3), the audio-vs-
visual attention share over an episode (Fig. 5) and the encoders' self-attention per layer (Fig. 6).

Trajectory maps draw the traces :func:`dmtf.evaluate.run_episodes` records, one figure per scene,
on the floor plan of :mod:`avsim.viz.floorplan`. The attention figures replay one episode of a DMTF
policy with :meth:`dmtf.models.dmtf.DMTFFusion.recording` on; other policies have no target
queries or encoders, so for them :func:`attention_figures` says so and draws nothing.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from dmtf.agents import PolicyAgent
from dmtf.config import Config
from dmtf.envs import make_vector_env
from dmtf.models.dmtf import AUDIO, GOAL, VISUAL, AttentionRecord, DMTFFusion

KIND_STYLE = {AUDIO: ("audio", "#e8731a"), VISUAL: ("visual", "#2a6fb5"), GOAL: ("point goal", "#4d9a3a")}
"""Each token kind's label and colour in the attention figures."""


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    """Writes ``fig`` as a PNG (cropped to what is drawn) and frees it."""
    fig.savefig(path, dpi=100, bbox_inches="tight")
    _pyplot().close(fig)
    return path


def plot_trajectories(traces: list[dict[str, Any]], stem: Path, title: str) -> list[Path]:
    """One PNG per scene (:func:`trajectory_figure`) of the traces that moved at all.

    Traces are ``{"positions": (L, 3) m, "goal": (3,) m or None, "scene": name or None,
    "success": bool or None}``; files are ``STEM_trajectories_SCENE.png`` (``STEM_trajectories.png``
    for traces of unknown scenes, drawn without a plan).
    """
    by_scene: dict[str | None, list[tuple[int, dict[str, Any]]]] = {}
    for k, trace in enumerate(traces):
        if len(trace["positions"]) > 0:
            by_scene.setdefault(trace.get("scene"), []).append((k, trace))
    return [
        _save(
            trajectory_figure(name, group, title),
            stem.with_name(f"{stem.name}_trajectories{'_' + name if name else ''}.png"),
        )
        for name, group in by_scene.items()
    ]


def trajectory_figure(scene_name: str | None, traces: list[tuple[int, dict[str, Any]]], title: str):
    """Fig. 3: the (episode id, trace) pairs of one scene on its floor plan: per episode its start,
    goal and path in one colour, with a key beside the map (the markers, then per episode its id
    and whether it succeeded)."""
    from matplotlib.lines import Line2D

    from avsim.viz.floorplan import draw_floor_plan, draw_path, figure_size, marker_handles, scene_from_name

    plt = _pyplot()
    scene = scene_from_name(scene_name) if scene_name else None
    fig, ax = plt.subplots(figsize=figure_size(scene, 8.0) if scene is not None else (6.0, 6.0))
    if scene is not None:
        draw_floor_plan(ax, scene)
    else:
        ax.set_aspect("equal")
        ax.invert_yaxis()  # z down, as on the floor plans
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
    colors = plt.get_cmap("tab10").colors
    handles = marker_handles()
    for k, trace in traces:
        color = colors[k % len(colors)]
        positions = np.asarray(trace["positions"], dtype=np.float64)
        goal = None if trace["goal"] is None else np.asarray(trace["goal"])[[0, 2]]
        draw_path(ax, positions[:, [0, 2]], goal, color)
        outcome = {True: "success", False: "failure"}.get(trace.get("success"), "unfinished")
        handles.append(Line2D([], [], color=color, linewidth=2, label=f"episode {k}: {outcome}"))
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    ax.set_title(f"{title}\n{scene_name or 'scene unknown'}: trajectories", fontsize=10)
    return fig


@dataclass
class AttentionEpisode:
    """One episode of a DMTF policy with its attention recorded at every step."""

    records: list[AttentionRecord]
    """Step t's attention (batch of one), t = 0 … steps − 1."""
    observations: list[dict[str, np.ndarray]]
    """Step t's observation (what the records attended to)."""
    success: bool


def is_dmtf(agent: Any) -> bool:
    """Whether ``agent`` is a policy with DMTF fusion (target queries and per-modality encoders)."""
    return isinstance(agent, PolicyAgent) and isinstance(agent.policy.fusion, DMTFFusion)


def record_episode(agent: PolicyAgent, env, seed: int, max_steps: int = 500) -> AttentionEpisode:
    """Plays env 0's first episode (of a SAME_STEP vector env of one) with ``agent``, recording."""
    fusion: DMTFFusion = agent.policy.fusion
    obs, infos = env.reset(seed=seed)
    starts = np.ones(env.num_envs, bool)
    observations, success = [], False
    with fusion.recording() as records:
        for _ in range(max_steps):
            observations.append({k: np.array(v[0]) for k, v in obs.items()})
            obs, _, terminated, truncated, infos = env.step(agent.act(obs, infos, starts))
            starts = np.asarray(terminated) | np.asarray(truncated)
            if starts[0]:
                success = bool(infos["final_info"]["episode"]["success"][0])
                break
    return AttentionEpisode(records, observations, success)


def plot_attention_shares(episode: AttentionEpisode, path: Path, title: str) -> Path:
    """Writes :func:`attention_shares_figure` to ``path`` (PNG)."""
    return _save(attention_shares_figure(episode, title), path)


def attention_shares_figure(episode: AttentionEpisode, title: str):
    """Fig. 5: per step, the share of the target queries' cross-attention on audio and on visual
    (and point-goal) tokens: the mean over queries as thick lines, each query as a thin one."""
    from matplotlib.ticker import MaxNLocator

    plt = _pyplot()
    shares = torch.stack([r.shares()[0] for r in episode.records]).numpy()  # (steps, queries, 3)
    steps = np.arange(len(shares))
    fig, ax = plt.subplots(figsize=(7.0, 3.4))
    kinds = [AUDIO, VISUAL] + ([GOAL] if shares[..., GOAL].max() > 0 else [])
    for kind in kinds:
        label, color = KIND_STYLE[kind]
        if shares.shape[1] > 1:
            ax.plot(steps, shares[:, :, kind], color=color, linewidth=0.6, alpha=0.35)
        ax.plot(steps, shares[:, :, kind].mean(axis=1), color=color, linewidth=2.2, label=f"{label} tokens")
    if shares.shape[1] > 1:
        ax.plot([], [], color="grey", linewidth=0.6, alpha=0.6, label=f"single queries ({shares.shape[1]})")
    ax.set_xlim(0, max(1, len(steps) - 1))
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylim(0, 1)
    ax.set_xlabel("step")
    ax.set_ylabel("share of cross-attention")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9)
    outcome = "success" if episode.success else "failure"
    ax.set_title(f"{title}\nattention on audio vs visual tokens over one episode ({outcome})", fontsize=10)
    return fig


def _observation_image(key: str, obs: np.ndarray) -> tuple[np.ndarray, str]:
    """What a modality's patches were cut from, as an image, and how to colour it."""
    if key == "spectrogram":
        return obs[::-1, :, 0], "magma"  # the left ear, low frequencies at the bottom
    if key == "depth":
        return obs[..., 0], "magma_r"
    return obs, ""


def plot_encoder_attention(
    episode: AttentionEpisode, path: Path, title: str, step: int | None = None
) -> Path:
    """Writes :func:`encoder_attention_figure` to ``path`` (PNG)."""
    return _save(encoder_attention_figure(episode, title, step), path)


def encoder_attention_figure(episode: AttentionEpisode, title: str, step: int | None = None):
    """Fig. 6: one row per encoded modality: the observation at ``step`` (default: the middle
    step), then each ENSA layer's self-attention (tokens × tokens, mean over heads; row i is what
    patch i attends to, patches in row-major order), one colour scale and bar per row."""
    from matplotlib.ticker import MaxNLocator

    plt = _pyplot()
    step = len(episode.records) // 2 if step is None else step
    record, obs = episode.records[step], episode.observations[step]
    keys = list(record.encoder)
    layers = max(record.encoder[k].shape[1] for k in keys)
    fig, axes = plt.subplots(
        len(keys),
        layers + 1,
        figsize=(3.0 * (layers + 1) + 0.8, 2.9 * len(keys)),
        squeeze=False,
        layout="constrained",
    )
    for row, key in zip(axes, keys, strict=True):
        maps = record.encoder[key][0].numpy()  # (layers, tokens, tokens)
        image, cmap = _observation_image(key, obs[key])
        row[0].imshow(image, cmap=cmap or None, aspect="auto")
        row[0].set_title(f"{key} (input{', left ear' if key == 'spectrogram' else ''})", fontsize=9)
        row[0].set_xticks([])
        row[0].set_yticks([])
        for ax in row[1 + maps.shape[0] :]:
            ax.set_axis_off()
        shown = None
        for layer, ax in enumerate(row[1 : 1 + maps.shape[0]]):
            shown = ax.imshow(maps[layer], cmap="viridis", vmin=0.0, vmax=float(maps.max()))
            ax.set_title(f"{key}: layer {layer + 1}", fontsize=9)
            ax.set_xlabel("attended patch", fontsize=8)
            ax.set_ylabel("query patch", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        fig.colorbar(shown, ax=list(row[1:]), fraction=0.046, pad=0.04).set_label(
            "attention weight", fontsize=8
        )
    fig.suptitle(f"{title}\nENSA self-attention at step {step} of {len(episode.records)}", fontsize=10)
    return fig


def attention_figures(
    cfg: Config, make_agent, *, split: str, sounds: str | None, stem: Path, title: str, seed: int = 0
) -> list[Path]:
    """Fig. 5 (``STEM_attention.png``) and, with encoders, Fig. 6 (``STEM_encoder_attention.png``)
    from one recorded episode of ``make_agent()``'s policy; [] (with a note) for non-DMTF policies
    and silently for baseline agents, which have no attention at all."""
    agent = make_agent()
    if not is_dmtf(agent):
        if isinstance(agent, PolicyAgent):
            print(
                f"note: the attention figures (Fig. 5, 6) apply to DMTF variants only, "
                f"not {cfg.model.variant}"
            )
        return []
    env = make_vector_env(cfg, num_envs=1, split=split, sounds=sounds)
    try:
        episode = record_episode(agent, env, seed)
    finally:
        env.close()
    written = [plot_attention_shares(episode, stem.with_name(stem.name + "_attention.png"), title)]
    if episode.records[0].encoder:  # w/o ENSA has no encoder attention to draw
        written.append(
            plot_encoder_attention(episode, stem.with_name(stem.name + "_encoder_attention.png"), title)
        )
    return written
