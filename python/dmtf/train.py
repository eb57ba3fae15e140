"""python -m dmtf.train: train an audio-visual navigation policy (DMTF or a baseline) with PPO.

The config is built as preset → --config file → --set key=value overrides → the shortcut flags
(--model, --total-steps, --seed, --device, --out), and fully validated before any work starts.
Outputs in --out: checkpoint.pt (atomic, resumable with --resume), tb/ (TensorBoard), summary.json,
learning_curves.png, and eval/ from the final evaluation: eval/comparison.md (the policy next to
the baseline agents on the same episodes) and one folder per agent (report.json, report.md, plots).

Examples:

    python -m dmtf.train --preset cpu-default --out runs/first
    python -m dmtf.train --preset paper-replica --model dmtf-wo-mti --set ppo.lr=1e-4
    torchrun --nproc_per_node=2 -m dmtf.train --distributed --preset cpu-default
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from dmtf import config as config_mod
from dmtf.checkpoint import USER_ERRORS, CheckpointError
from dmtf.config import Config
from dmtf.rundir import unused_dir


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m dmtf.train", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument(
        "--preset",
        default="cpu-default",
        help=f"one of {', '.join(config_mod.PRESETS)} (default: cpu-default)",
    )
    p.add_argument("--config", help="a TOML or JSON file with [env] [model] [ppo] [aids] [train] tables")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="dotted override, e.g. --set ppo.lr=1e-4 (repeatable)",
    )
    from dmtf.models import VARIANTS

    p.add_argument("--model", help=f"policy variant (model.variant): {', '.join(VARIANTS)}")
    p.add_argument("--total-steps", type=int, help="environment frames to train (train.total_steps)")
    p.add_argument("--seed", type=int, help="train.seed")
    p.add_argument("--device", choices=["auto", "cpu", "cuda"], help="train.device")
    p.add_argument("--out", help="output directory (train.out), e.g. runs/NAME")
    p.add_argument("--resume", action="store_true", help="continue from OUT/checkpoint.pt")
    p.add_argument("--distributed", action="store_true", help="DD-PPO under torchrun")
    return p


def build_config(args: argparse.Namespace) -> Config:
    """The validated config for parsed CLI ``args``."""
    cfg = config_mod.preset(args.preset)
    if args.config:
        config_mod.load_file(cfg, args.config)
    config_mod.apply_overrides(cfg, args.set)
    shortcuts = {
        "model.variant": args.model,
        "train.total_steps": args.total_steps,
        "train.seed": args.seed,
        "train.device": args.device,
        "train.out": args.out,
    }
    config_mod.apply_mapping(cfg, _nest({k: v for k, v in shortcuts.items() if v is not None}))
    config_mod.validate(cfg)
    from dmtf.agents import BASELINES
    from dmtf.models import check_variant

    check_variant(cfg.model.variant)

    unknown = [b for b in cfg.train.eval_baselines if b not in BASELINES]
    if unknown:
        raise config_mod.ConfigError(
            f"config key 'train.eval_baselines': unknown agents {unknown}; "
            f"valid agents: {', '.join(BASELINES)}"
        )
    return cfg


def _nest(flat: dict) -> dict:
    out: dict = {}
    for key, value in flat.items():
        section, name = key.split(".")
        out.setdefault(section, {})[name] = value
    return out


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        cfg = build_config(args)
        from dmtf.trainer import CHECKPOINT_NAME, Trainer, ensure_writable, resolve_device

        out = Path(cfg.train.out)
        if not args.resume and (out / CHECKPOINT_NAME).is_file():
            fresh = unused_dir(out, taken=CHECKPOINT_NAME)
            print(f"{out} holds an earlier run (continue it with --resume); this run writes to {fresh}")
            out, cfg.train.out = fresh, str(fresh)
        ensure_writable(out)
        if args.resume and not (out / CHECKPOINT_NAME).is_file():
            raise CheckpointError(f"--resume: no checkpoint at {str(out / CHECKPOINT_NAME)!r}")
        ctx = None
        if args.distributed:
            from dmtf.distributed import init_distributed

            ctx = init_distributed(resolve_device(cfg.train.device).type)
        trainer = Trainer(cfg, resume=args.resume, ctx=ctx)
    except USER_ERRORS as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if trainer.ctx.is_main:
        _banner(args.preset, trainer)
    try:
        summary = trainer.run()
        if trainer.ctx.is_main:
            split = ", ".join(f"{k} {v:.0%}" for k, v in summary["time_split"].items())
            print(
                f"trained {summary['variant']} ({summary['parameters']:,} parameters): "
                f"step {summary['step']:,}, {summary['fps']:,.1f} frames/s (wall time: {split})"
            )
            from dmtf.curves import plot_learning_curves

            curves = plot_learning_curves(
                trainer.out / "tb", trainer.out / "learning_curves.png", f"{cfg.model.variant}, {trainer.out}"
            )
            if curves is not None:
                print(f"learning curves: {curves}")
            if cfg.train.eval_episodes > 0:
                _final_evaluation(trainer)
            written = [
                trainer.out / n for n in (CHECKPOINT_NAME, "summary.json", "learning_curves.png", "tb")
            ]
            written += [trainer.out / "eval" / "comparison.md"] if cfg.train.eval_episodes > 0 else []
            print("wrote " + ", ".join(str(p) for p in written if p.exists()))
    except KeyboardInterrupt:
        return 130
    finally:
        if args.distributed and trainer.ctx is not None:
            from dmtf.distributed import shutdown

            shutdown(trainer.ctx)
    return 0


def _banner(preset: str, trainer) -> None:
    """What this run is: preset, policy, task, budget, aids and where it writes."""
    from dmtf.models import count_parameters

    cfg = trainer.cfg
    a, spec = cfg.aids, trainer.spec
    env = config_mod.check_env(cfg.env)
    if env.get("benchmark"):  # a benchmark's split brings its homes (num_scenes is not used)
        task = f"benchmark {env['benchmark']}/{env.get('split', 'train')}"
    else:
        task = "/".join(str(env[k]) for k in ("preset", "split") if k in env)
        task += f", scenes {env['num_scenes']}" if "num_scenes" in env else ""
    task += f", sounds {env['sounds']}" if "sounds" in env else ""
    images = f" {spec.width}×{spec.height}" if spec.visual else ""
    rate = f" @ {env['sample_rate']} Hz" if "sample_rate" in env and spec.has_audio else ""
    aids = [
        name
        for name, on in (
            (f"goal head ×{a.goal_head_coef}", a.goal_head_coef > 0),
            (f"set matching ×{a.set_matching_coef}", a.set_matching_coef > 0),
            (f"curriculum {list(a.curriculum)} m", bool(a.curriculum)),
        )
        if on
    ]
    print(
        f"dmtf.train: preset {preset}, {cfg.model.variant} ({count_parameters(trainer.policy):,} parameters) "
        f"on {cfg.env.id} {task}, {'+'.join(spec.sensors)}{images}{rate}; "
        f"{cfg.train.total_steps:,} frames from step {trainer.step:,} on {trainer.device}; "
        f"aids: {', '.join(aids) or 'none'}; writing to {trainer.out}",
        flush=True,
    )
    if cfg.train.progress:
        stage = " of the current curriculum stage" if a.curriculum else ""
        print(
            f"progress bar: R (return), SR (success rate), SPL: means over the last 100 finished "
            f"training episodes{stage}; the final evaluation scores new episodes, a fixed number per env",
            flush=True,
        )


def _final_evaluation(trainer) -> None:
    """The trained policy next to the baseline agents on the same episodes of every setting."""
    from dmtf.agents import BASELINES, PolicyAgent, make_baseline
    from dmtf.evaluate import evaluate, markdown_table, success_rule

    cfg = trainer.cfg
    seed = cfg.train.seed + 1
    agents = {cfg.model.variant: (lambda: PolicyAgent(trainer.policy, trainer.device, seed=seed), {})}
    for name in cfg.train.eval_baselines:
        agents[name] = ((lambda name=name: make_baseline(name, seed)), BASELINES[name].env_kwargs)
    results: dict = {}
    trained = config_mod.check_env(cfg.env)
    for split in cfg.train.eval_splits:
        split_cfg = config_mod.from_dict(cfg.to_dict())
        # Held-out scenes: a benchmark's split brings its homes and fixed episodes; otherwise more
        # scenes than the few trained on.
        if split != trained.get("split") and trained.get("benchmark") is None:
            split_cfg.env.kwargs["num_scenes"] = cfg.train.eval_scenes
        if cfg.train.eval_max_steps > 0:
            split_cfg.env.kwargs["max_steps"] = cfg.train.eval_max_steps
        for name, (factory, agent_env) in agents.items():
            results.setdefault(name, {}).update(
                evaluate(
                    split_cfg,
                    factory,
                    splits=[split],
                    sounds=[None],  # the sound setting it trained with
                    episodes=cfg.train.eval_episodes,
                    out_dir=Path(cfg.train.out) / "eval" / name / split,
                    record=2 if name == cfg.model.variant else 0,
                    figures=name == cfg.model.variant,
                    seed=seed,
                    agent_env=agent_env,
                    name=name,
                )
            )
    table = markdown_table(f"{cfg.model.variant} after {trainer.step:,} frames", results, success_rule(cfg))
    (Path(cfg.train.out) / "eval" / "comparison.md").write_text(table)
    print(table)


if __name__ == "__main__":
    sys.exit(main())
