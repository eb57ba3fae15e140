"""The heard sound carries its direction: a small CNN shown one binaural spectrogram (65×T×2) at a
time learns whether the goal is to the agent's left or right, for the heard `telephone` and for the
multiple-sound bank.

The spectrogram keeps magnitudes only, so the side reaches it only as level differences between
the ears, which the head casts above ~1.5 kHz: a sound with nothing up there (a 440 + 480 Hz dual
tone) leaves the probe near chance however well the rest of the pipeline works.

States come from the real env, stepped with random moves in `replica` scenes: forward half the
time, a random turn otherwise, and always a turn when the goal lies behind or close ahead, so that
more steps end with the goal to one side. A state is kept when the goal is 1–4 m away at 50–130°
to either side (on the four-heading grid bearings cluster at multiples of 45° and a turn moves
them by 90°, so a 60–120° window would keep a quarter of the steps instead of 40 %); label = goal
on the left. The probe trains on at least 10,000 states and is tested on at least 2,500 states of
a scene it never trained on, so it cannot pass by remembering rooms. Everything is seeded (env,
actions, torch), so a run gives the same states and the same accuracy every time.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

import avsim

torch = pytest.importorskip("torch")
nn = torch.nn

#: Labelled states kept per setting: at least this many to train on, and this many held out.
TRAIN_STATES = 10_000
HELD_OUT_STATES = 2_500
#: Parallel envs stepped (their episodes are independent).
NUM_ENVS = 16
#: Scenes states are drawn from; one is held out for testing.
NUM_SCENES = 4
#: Goal distance kept, metres.
DISTANCE_M = (1.0, 4.0)
#: Goal bearing kept, radians from straight ahead (either side).
SIDE_RAD = (np.deg2rad(50.0), np.deg2rad(130.0))
#: Goals ahead and farther than this are walked towards rather than turned from, metres.
APPROACH_M = 2.5
#: Training epochs and minibatch size of the probe.
EPOCHS = 8
BATCH = 128
#: Actions (avsim's action space): 1 forward, 2 turn left, 3 turn right; 0 (stop) is never taken.
FORWARD, LEFT, RIGHT = 1, 2, 3


def collect(sounds: str, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Kept states of setting `sounds` until there are `TRAIN_STATES` outside the held-out scene
    and `HELD_OUT_STATES` in it: spectrograms (N, 2, 65, T) float32, labels (N,) float32
    (1 = goal on the left) and whether each state lies in the held-out scene (N,) bool."""
    rng = np.random.default_rng(seed)
    env = avsim.AudioGoalVectorEnv(
        num_envs=NUM_ENVS,
        task="audiopointgoal",
        sensors=("spectrogram",),
        sounds=sounds,
        autoreset_mode="same_step",
        num_scenes=NUM_SCENES,
        sources_per_scene=8,
        max_steps=100,
        seed=seed,
    )
    spectrograms: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    held_out: list[np.ndarray] = []
    obs, _ = env.reset(seed=seed)
    # The held-out scene: the last by name among the first episodes' (the same every run).
    held_out_scene = max(str(episode["scene"]) for episode in env.episodes())
    counts = np.zeros(2, dtype=np.int64)  # kept states outside and inside the held-out scene
    while counts[0] < TRAIN_STATES or counts[1] < HELD_OUT_STATES:
        distance, angle = obs["pointgoal"][:, 0], obs["pointgoal"][:, 1]
        side = (np.abs(angle) >= SIDE_RAD[0]) & (np.abs(angle) <= SIDE_RAD[1])
        keep = side & (distance >= DISTANCE_M[0]) & (distance <= DISTANCE_M[1])
        if keep.any():
            in_held_out = np.array([str(e["scene"]) == held_out_scene for e in env.episodes()])[keep]
            spectrograms.append(obs["spectrogram"][keep].transpose(0, 3, 1, 2).copy())
            labels.append((angle[keep] > 0).astype(np.float32))
            held_out.append(in_held_out)
            counts += [int((~in_held_out).sum()), int(in_held_out.sum())]
        # Random moves; with the goal behind or close ahead, a turn (either way) brings it to a side.
        turns = rng.choice([LEFT, RIGHT], NUM_ENVS)
        actions = np.where(rng.random(NUM_ENVS) < 0.5, FORWARD, turns)
        far_ahead = (np.abs(angle) < SIDE_RAD[0]) & (distance > APPROACH_M)
        actions[~side & ~far_ahead] = turns[~side & ~far_ahead]
        obs, *_ = env.step(actions)
    env.close()
    return np.concatenate(spectrograms), np.concatenate(labels), np.concatenate(held_out)


class Probe(nn.Module):
    """A convolution over (frequency, time) of both ears, a mean over time, a convolution over
    frequency, then a linear read-out that may weigh each frequency band (the head shadow grows
    with frequency)."""

    def __init__(self, rows: int) -> None:
        super().__init__()
        self.spectro_temporal = nn.Sequential(nn.Conv2d(2, 8, kernel_size=3, stride=2, padding=1), nn.ReLU())
        self.spectral = nn.Sequential(nn.Conv1d(8, 16, kernel_size=3, padding=1), nn.ReLU())
        bands = (rows + 1) // 2
        self.head = nn.Sequential(nn.Flatten(), nn.Linear(16 * bands, 32), nn.ReLU(), nn.Linear(32, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Logit of "goal on the left" for spectrograms x (B, 2, 65, T)."""
        return self.head(self.spectral(self.spectro_temporal(x).mean(dim=3))).squeeze(1)


def train_probe(x: np.ndarray, y: np.ndarray, seed: int) -> tuple[Probe, np.ndarray, np.ndarray]:
    """A probe trained on (x, y), each minibatch with a random half of its states ear-swapped
    (label flipped: left and right are mirror images); returns it with the per-row input mean and
    std it expects."""
    torch.manual_seed(seed)
    # One mean and std per frequency row, shared by both ears so that the swap stays a symmetry.
    mean = x.mean(axis=(0, 1, 3), keepdims=True)[0]
    std = x.std(axis=(0, 1, 3), keepdims=True)[0] + 1e-6
    inputs = torch.from_numpy((x - mean) / std)
    targets = torch.from_numpy(y)
    model = Probe(x.shape[2])
    optimiser = torch.optim.Adam(model.parameters(), lr=2e-3)
    loss_fn = nn.BCEWithLogitsLoss()
    generator = torch.Generator().manual_seed(seed)
    for _ in range(EPOCHS):
        for batch in torch.randperm(len(inputs), generator=generator).split(BATCH):
            swap = torch.rand(len(batch), generator=generator) < 0.5
            xb = torch.where(swap[:, None, None, None], inputs[batch].flip(1), inputs[batch])
            yb = torch.where(swap, 1.0 - targets[batch], targets[batch])
            optimiser.zero_grad()
            loss_fn(model(xb), yb).backward()
            optimiser.step()
    return model, mean, std


def accuracy(model: Probe, mean: np.ndarray, std: np.ndarray, x: np.ndarray, y: np.ndarray) -> float:
    """Share of states whose side the probe gets right."""
    with torch.no_grad():
        logits = model(torch.from_numpy((x - mean) / std)).numpy()
    return float(np.mean((logits > 0) == (y > 0.5)))


@pytest.fixture
def two_deterministic_threads() -> Iterator[None]:
    """Torch on 2 threads (the CI machine's cores) with deterministic algorithms, restored after."""
    threads, deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    torch.set_num_threads(2)
    torch.use_deterministic_algorithms(True)
    yield
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(deterministic)


@pytest.mark.usefixtures("two_deterministic_threads")
# With the old bank (a 440 + 480 Hz telephone, many sounds with nothing above 2 kHz) this probe
# scored 0.47 (heard) and 0.88 (multiple; 0.86-0.90 over other seeds), with the current one 0.99
# and 0.94 (0.92-0.96): 0.9 for multiple, not 0.85, is what tells the two banks apart.
@pytest.mark.slow
@pytest.mark.parametrize(("sounds", "threshold"), [("heard", 0.9), ("multiple", 0.9)])
def test_one_spectrogram_tells_whether_the_goal_is_left_or_right(sounds: str, threshold: float) -> None:
    seed = 7
    x, y, held_out = collect(sounds, seed)
    assert 0.4 <= y.mean() <= 0.6, f"labels unbalanced: {y.mean():.2f} on the left"
    model, mean, std = train_probe(x[~held_out], y[~held_out], seed)
    acc = accuracy(model, mean, std, x[held_out], y[held_out])
    print(f"{sounds}: left/right accuracy {acc:.3f} on {held_out.sum()} held-out states")
    assert acc >= threshold, f"{sounds}: the probe tells left from right in only {acc:.1%} of held-out states"
