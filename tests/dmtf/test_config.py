"""Config presets, files and overrides, with strict key / type validation before any work."""

import json
from pathlib import Path

import pytest

from dmtf import config as C
from dmtf.config import ConfigError


@pytest.mark.parametrize("name", list(C.PRESETS))
def test_presets_validate(name: str) -> None:
    cfg = C.preset(name)
    if cfg.env.kwargs["preset"].startswith("soundspaces-"):
        with pytest.raises(ConfigError, match=r"needs data_root"):
            C.validate(cfg)
        cfg.env.kwargs["data_root"] = "/data/soundspaces"
    cfg = C.validate(cfg)
    assert cfg.ppo.clip_coef == 0.1 and cfg.ppo.gamma == 0.99
    # SoundSpaces' 4 PPO epochs in the paper presets; the CPU default trades them for throughput.
    assert cfg.ppo.epochs == (2 if name.startswith("cpu-") else 4)
    assert cfg.train.overlap_rollout == name.startswith("cpu-")


# The DMTF authors' runs (zzzmmm-svg/DMTF, "main code/": av_nav/config/*/train_*/audiogoal_depth.yaml,
# configs/*/audiogoal.yaml, av_nav/rl/ppo/policy.py), written out here rather than derived.
PAPER_RUNS = {
    # preset: (dataset, sounds, sample rate, envs, updates, lr)
    "paper-replica": ("replica", "heard", 44100, 5, 80_000, 1e-4),
    "paper-replica-unheard": ("replica", "multiple", 44100, 5, 80_000, 8e-5),
    "paper-mp3d": ("mp3d", "heard", 16000, 10, 40_000, 5e-5),
    "paper-mp3d-unheard": ("mp3d", "multiple", 16000, 10, 40_000, 5e-5),
}


@pytest.mark.parametrize("name", PAPER_RUNS)
def test_paper_presets_are_the_authors_runs(name: str) -> None:
    dataset, sounds, rate, envs, updates, lr = PAPER_RUNS[name]
    cfg = C.validate(C.preset(name))
    e, m, p = C.check_env(cfg.env), cfg.model, cfg.ppo
    assert (e["preset"], e["sounds"], e["sample_rate"], cfg.env.num_envs) == (dataset, sounds, rate, envs)
    assert (e["width"], e["height"], e["max_steps"], e["success_distance_m"]) == (128, 128, 500, 0.0)
    assert p.num_steps == 150 and cfg.train.total_steps == updates * envs * 150
    assert p.lr == lr and p.normalize_advantages is True
    assert (p.epochs, p.num_minibatches, p.clip_coef, p.entropy_coef, p.value_coef) == (4, 1, 0.1, 0.2, 0.5)
    assert (p.linear_lr_decay, p.linear_clip_decay, p.gamma, p.gae_lambda) == (True, True, 0.99, 0.95)
    assert p.amp == "off", "fp32, as SoundSpaces trains"
    assert p.bootstrap_truncated is False, "SoundSpaces: a time-limit cut is terminal"
    assert (m.variant, m.d_model, m.num_heads, m.ff_dim, m.hidden_size) == ("dmtf", 256, 2, 384, 512)
    assert (m.num_encoder_layers, m.num_decoder_layers, m.dropout) == (6, 6, 0.5)


# AV-WaN's runs (facebookresearch/sound-spaces: ss_baselines/av_wan/config/audionav/*/train_with_am.yaml,
# configs/audionav/av_wan/*/audiogoal.yaml, ss_baselines/av_wan/config/default.py), written out here.
AVWAN_RUNS = {
    # preset: (dataset, sounds, sample rate)
    "paper-avwan-replica": ("replica", "heard", 44100),
    "paper-avwan-replica-unheard": ("replica", "multiple", 44100),
    "paper-avwan-mp3d": ("mp3d", "heard", 16000),
    "paper-avwan-mp3d-unheard": ("mp3d", "multiple", 16000),
}


@pytest.mark.parametrize("name", AVWAN_RUNS)
def test_avwan_presets_are_av_wans_runs(name: str) -> None:
    dataset, sounds, rate = AVWAN_RUNS[name]
    cfg = C.validate(C.preset(name))
    e, m, p = C.check_env(cfg.env), cfg.model, cfg.ppo
    assert cfg.env.id == "avsim/AudioGoalWaypoint-v0" and e["waypoints"] is True
    assert (e["preset"], e["benchmark"], e["sounds"], e["sample_rate"]) == (dataset, dataset, sounds, rate)
    assert cfg.env.num_envs == 5 and cfg.train.total_steps == 10_000 * 5 * 150
    assert (e["width"], e["height"], e["sensors"]) == (128, 128, ["spectrogram"])
    assert (e["max_steps"], e["success_distance_m"], e["distance_reward_scale"]) == (500, 1.0, 0.25)
    assert (m.variant, m.hidden_size, m.feature_size) == ("av-wan", 512, 512)
    assert (p.num_steps, p.epochs, p.num_minibatches, p.sequence_length) == (150, 4, 1, 0)
    assert (p.clip_coef, p.value_coef, p.entropy_coef, p.lr, p.adam_eps) == (0.1, 0.5, 0.02, 2.5e-4, 1e-5)
    assert (p.max_grad_norm, p.gamma, p.gae_lambda) == (0.5, 0.99, 0.95)
    assert (p.linear_lr_decay, p.linear_clip_decay, p.normalize_advantages, p.clip_value_loss) == (
        True,
        True,
        True,
        True,
    )
    assert p.amp == "off" and p.bootstrap_truncated is False
    assert cfg.train.checkpoint_interval == 50 and cfg.train.eval_baselines == ()
    assert cfg.train.out == f"runs/{name}"


def test_cpu_avwan_is_cpu_bench_on_the_waypoint_env() -> None:
    ours, bench = C.validate(C.preset("cpu-avwan")), C.validate(C.preset("cpu-bench"))
    assert ours.env.id == "avsim/AudioGoalWaypoint-v0" and ours.model.variant == "av-wan"
    assert ours.env.kwargs.pop("sensors") == ["spectrogram"]
    assert ours.env.kwargs.pop("distance_reward_scale") == 0.25
    assert ours.train.eval_baselines == (), "low-level agents cannot act on the waypoint env"
    # The papers' budgets: AV-WaN 10,000 updates of decisions, DMTF 80,000 of frames (5 × 150 each).
    assert ours.train.total_steps == bench.train.total_steps // 8 == 250_880
    ours.train.total_steps = bench.train.total_steps
    ours.env.id, ours.model.variant, ours.train.out = bench.env.id, bench.model.variant, bench.train.out
    ours.train.eval_baselines = bench.train.eval_baselines
    bench.env.kwargs.pop("sensors")
    # Everything else is the learning benchmark's: task (benchmark, 64 px, 16 kHz, goal node), learner,
    # widths, no aids.
    assert ours.to_dict() == bench.to_dict()
    assert bench.train.total_steps == 2_007_040 and bench.env.kwargs["success_distance_m"] == 0.0


def test_aided_presets_keep_the_budget_their_grid_was_run_at() -> None:
    bench, aided = C.validate(C.preset("cpu-bench")), C.validate(C.preset("cpu-bench-aided"))
    avwan_aided = C.validate(C.preset("cpu-avwan-aided"))
    assert aided.train.total_steps == 500_000 and avwan_aided.train.total_steps == 62_500
    assert aided.aids.goal_head_coef > 0 and bench.aids.goal_head_coef == 0
    aided.aids, aided.train.out = bench.aids, bench.train.out
    aided.train.total_steps = bench.train.total_steps
    assert aided.to_dict() == bench.to_dict(), "the aids and the budget are all that differ"


@pytest.mark.parametrize("run", ["replica", "replica-unheard", "mp3d", "mp3d-unheard"])
def test_soundspaces_presets_are_the_paper_runs_on_soundspaces_data(run: str) -> None:
    from dmtf.envs import env_kwargs

    ours, paper = C.preset(f"soundspaces-{run}"), C.preset(f"paper-{run}")
    dataset = run.split("-")[0]
    assert ours.env.kwargs["preset"] == f"soundspaces-{dataset}" and paper.env.kwargs["preset"] == dataset
    assert ours.train.out == f"runs/soundspaces-{run}"
    assert paper.env.kwargs["benchmark"] == dataset and "benchmark" not in ours.env.kwargs
    ours.env.kwargs["preset"], ours.train.out = paper.env.kwargs["preset"], paper.train.out
    ours.env.kwargs["benchmark"] = dataset  # the procedural run's homes; SoundSpaces' data brings its own
    assert ours.to_dict() == paper.to_dict()
    cfg = C.validate(C.apply_overrides(C.preset(f"soundspaces-{run}"), ["env.data_root=/data/ss"]))
    assert (
        env_kwargs(cfg)["data_root"] == "/data/ss" and env_kwargs(cfg)["preset"] == f"soundspaces-{dataset}"
    )


def test_default_ppo_is_soundspaces_av_nav() -> None:
    assert C.Config().ppo.num_steps == 150 and C.Config().ppo.entropy_coef == 0.2


def test_success_radius_reaches_the_env_and_must_not_be_negative() -> None:
    from dmtf.envs import env_kwargs

    cfg = C.preset("cpu-default")
    assert env_kwargs(cfg)["success_distance_m"] == 0.0, "the goal node, named by the preset"
    C.apply_overrides(cfg, ["env.success_distance_m=1.0"])
    assert env_kwargs(cfg)["success_distance_m"] == 1.0
    with pytest.raises(C.ConfigError, match=r"success_distance_m"):
        C.validate(C.apply_overrides(cfg, ["env.success_distance_m=-1"]))


def test_overrides_parse_each_type() -> None:
    cfg = C.apply_overrides(
        C.preset("cpu-default"),
        [
            "ppo.lr=1e-4",
            "env.num_envs=2",
            "ppo.clip_value_loss=false",
            "env.sensors=depth,rgb,spectrogram",
            "model.variant=av-nav",
        ],
    )
    assert cfg.ppo.lr == 1e-4 and cfg.env.num_envs == 2 and cfg.ppo.clip_value_loss is False
    assert cfg.env.kwargs["sensors"] == ["depth", "rgb", "spectrogram"] and cfg.model.variant == "av-nav"


@pytest.mark.parametrize(
    "item,pattern",
    [
        ("ppo.lrr=1", r"unknown config key 'ppo.lrr'.*valid keys in \[ppo\]:.*\blr\b"),
        ("optim.lr=1", r"unknown config key 'optim.lr'"),
        ("ppo.epochs=2.5", r"'ppo.epochs' expects int, got '2.5'"),
        ("ppo.lr=fast", r"'ppo.lr' expects float, got 'fast'"),
        ("ppo.clip_value_loss=maybe", r"'ppo.clip_value_loss' expects bool"),
        ("ppo.lr", r"must look like section.key=value"),
    ],
)
def test_bad_overrides_name_the_key_and_type(item: str, pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        C.apply_overrides(C.Config(), [item])


def test_files_toml_and_json(tmp_path: Path) -> None:
    toml = tmp_path / "run.toml"
    toml.write_text('[ppo]\nlr = 3e-4\nepochs = 2\n[env]\nsensors = ["depth", "spectrogram", "pointgoal"]\n')
    cfg = C.load_file(C.Config(), toml)
    assert cfg.ppo.lr == 3e-4 and cfg.ppo.epochs == 2 and cfg.env.kwargs["sensors"][-1] == "pointgoal"
    js = tmp_path / "run.json"
    js.write_text(json.dumps({"train": {"total_steps": 1000, "seed": 3}, "ppo": {"lr": 1}}))
    cfg = C.load_file(C.Config(), js)
    assert cfg.train.total_steps == 1000 and cfg.ppo.lr == 1.0 and isinstance(cfg.ppo.lr, float)


@pytest.mark.parametrize(
    "text,pattern",
    [
        ('[ppo]\nepochs = "4"\n', r"'ppo.epochs' expects int, got '4' \(str\)"),
        ("[ppo]\nepochs = true\n", r"'ppo.epochs' expects int, got True"),
        ("[ppo]\nlearning_rate = 1.0\n", r"unknown config key 'ppo.learning_rate'"),
        ("ppo = 3\n", r"config section 'ppo' must be a table"),
        ("[ppo\n", r"is not valid"),
    ],
)
def test_bad_files_are_rejected(tmp_path: Path, text: str, pattern: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=pattern):
        C.load_file(C.Config(), path)


@pytest.mark.parametrize(
    "item,pattern",
    [
        ("env.sample_rate=1000", r"sample_rate = 1000.*8000"),
        ("env.sensors=depth,sonar", r"'sensors\[1\]': unknown variant `sonar`"),
        ("ppo.num_minibatches=3", r"'ppo.num_minibatches' \(3\) must divide the 64 GRU sequences"),
        ("ppo.sequence_length=24", r"'ppo.sequence_length' \(24\) must divide ppo.num_steps \(64\)"),
        ("aids.curriculum=4,2", r"'aids.curriculum' must increase"),
        ("aids.goal_head_coef=-1", r"'aids.goal_head_coef' must be >= 0"),
        ("model.num_heads=3", r"'model.d_model' \(64\) must be divisible"),
        ("ppo.lr=0", r"'ppo.lr' must be > 0"),
        ("model.num_decoder_layers=0", r"'model.num_decoder_layers' must be >= 1 for 'dmtf'"),
        ("env.sounds=files", r"sounds = 'files': needs sound_dir"),
        ("env.sounds=loud", r"'sounds': unknown variant `loud`"),
    ],
)
def test_bad_values_are_rejected(item: str, pattern: str) -> None:
    with pytest.raises(ConfigError, match=pattern):
        C.validate(C.apply_overrides(C.preset("cpu-default"), [item]))


def test_round_trip_through_a_plain_dict() -> None:
    cfg = C.apply_overrides(C.preset("cpu-default"), ["ppo.lr=7e-4", "env.sensors=rgb,spectrogram"])
    back = C.from_dict(json.loads(json.dumps(cfg.to_dict())))
    assert back == cfg


def test_cli_rejects_bad_config_before_any_work(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from dmtf.train import main

    out = tmp_path / "never"
    assert main(["--set", "ppo.lr=abc", "--out", str(out)]) == 2
    assert "'ppo.lr' expects float" in capsys.readouterr().err
    assert main(["--model", "transformer-xl", "--out", str(out)]) == 2
    assert "valid variants: av-nav" in capsys.readouterr().err
    assert main(["--preset", "gpu-huge", "--out", str(out)]) == 2
    assert "valid presets: cpu-default" in capsys.readouterr().err
    assert not out.exists()


def test_unheard_names_the_multiple_sound_setting() -> None:
    cfg = C.validate(C.apply_overrides(C.preset("cpu-default"), ["env.sounds=unheard"]))
    assert cfg.env.kwargs["sounds"] == "multiple"
    assert C.sound_setting("heard") == "heard" and C.sound_setting("unheard") == "multiple"


def test_sound_colouring_comes_from_train_only_and_is_off_in_the_paper_presets() -> None:
    for name in C.PRESETS:
        if name.startswith("paper-"):
            assert C.sound_colouring(C.preset(name)) == {}, name
    cfg = C.apply_overrides(
        C.preset("cpu-bench-aided"),
        [
            "train.augment_level_db=10",
            "train.augment_tilt_db_per_octave=3",
            "train.augment_lowpass_min_hz=1000",
        ],
    )
    assert C.sound_colouring(cfg) == {
        "augment_level_db": 10.0,
        "augment_tilt_db_per_octave": 3.0,
        "augment_lowpass_min_hz": 1000.0,
    }
    level_only = C.apply_overrides(
        cfg, ["train.augment_lowpass_min_hz=0", "train.augment_tilt_db_per_octave=0"]
    )
    assert C.sound_colouring(level_only) == {"augment_level_db": 10.0}
    # In [env] a colouring key would reach the evaluations' envs too: refused, naming train's key.
    with pytest.raises(C.ConfigError, match=r"'env.augment_level_db'.*'train.augment_level_db'"):
        C.validate(C.apply_overrides(C.preset("cpu-bench-aided"), ["env.augment_level_db=10"]))


def test_a_bad_colouring_value_is_refused_when_the_config_is_validated() -> None:
    pytest.importorskip("avsim", reason="checked by avsim.check_config")
    bad = {
        "train.augment_level_db=-1": r"'train.augment_level_db' \(-1.0\)",
        "train.augment_tilt_db_per_octave=50": r"'train.augment_tilt_db_per_octave' \(50.0\)",
        # cpu-bench-aided hears 16 kHz sound: a lowest corner above 8 kHz would cut nothing.
        "train.augment_lowpass_min_hz=9000": r"'train.augment_lowpass_min_hz'.*8000 Hz",
    }
    for override, message in bad.items():
        with pytest.raises(C.ConfigError, match=message):
            C.validate(C.apply_overrides(C.preset("cpu-bench-aided"), [override]))
    good = C.apply_overrides(C.preset("cpu-bench-aided"), ["train.augment_level_db=10"])
    assert C.validate(good).train.augment_level_db == 10.0
