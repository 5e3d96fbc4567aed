"""Training PPO / SAC / TD3 / DDPG on locolab/SnakeTracking-v0 with exact, resumable checkpoints.

One call of `train(task, out)` trains one algorithm with one seed. Hyperparameters come from
lib/locolab/hyperparams/<algo>.yml. What is written:
- out.scratch/<id>/ckpt/: the latest checkpoint (model zip, replay buffer, environment, Monitor and RNG
  states), written every `checkpoint_every` steps at the start of a rollout (after the last update), so a
  run resumed from it continues exactly as the uninterrupted run would have;
- out.scratch/<id>/monitor/: SB3 Monitor CSVs (they hold wall-clock times, so they stay in scratch);
- out.scratch/<id>/tb/: TensorBoard event files;
- out.data/<id>-curve.parquet: the logged mean episodic training reward (SB3's ep_rew_mean: mean of the
  last 100 episodes) at every PPO rollout end, or every 1000 steps for the off-policy algorithms;
- out.data/<id>-episodes.parquet: every finished episode (step, env, return, length);
- out.data/<id>-run.parquet: steps reached, complete flag, wall time and steps/s. The wall time is the one
  value that differs between two runs of the same command, so this file is not byte-identical;
- out.models/<id>.zip: the policy, zip entries rewritten with a fixed date (byte-identical).
"""
from __future__ import annotations

import io
import itertools
import os
import pickle
import random
import re
import shutil
import threading
import time
import warnings
import zipfile
import zlib
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from . import logs, paths
from .errors import LogError, UsageError
from .planar_snake import N_JOINTS_RANGE
from .snake_tracking import OBS_DIM, SPEED_OBS_DIM, SnakeTrackingEnv, dims, n_joints_of

HYPERPARAMS = Path(__file__).with_name("hyperparams")
ALGOS = ("ppo", "sac", "td3", "ddpg")
CURVE_COLUMNS = ["step", "ep_rew_mean", "ep_len_mean", "episodes"]
EPISODE_COLUMNS = ["step", "env", "ep_return", "ep_length"]
ZIP_DATE = (2020, 1, 1, 0, 0, 0)


class StepLR:
    """Learning rate `initial` for the first `switch_at` steps of `total` steps, `final` after
    (SB3 passes progress_remaining = 1 - steps / total). Picklable, unlike a lambda."""

    def __init__(self, initial: float, final: float, switch_at: int, total: int):
        self.initial, self.final, self.switch_at, self.total = float(initial), float(final), int(switch_at), int(total)

    def __call__(self, progress_remaining: float) -> float:
        steps = (1.0 - progress_remaining) * self.total
        return self.initial if steps < self.switch_at - 1e-6 else self.final


def fingerprint(algo: str, hp: dict | None = None) -> str:
    """sha256 of what decides a run's result: environment, serpenoid, robot model, hyperparameters (and
    the numpy update, for a run that uses it). A checkpoint written under another fingerprint is not
    resumed."""
    import hashlib
    h = hashlib.sha256()
    here = Path(__file__).parent
    files = [here / "snake_tracking.py", here / "serpenoid.py", paths.MJCF / "planar_snake.xml",
             HYPERPARAMS / f"{algo}.yml"]
    kw = (hp or {}).get("env_kwargs", {})
    if kw.get("n_joints", 8) != 8 or kw.get("obstacle_density") is not None:
        files.append(here / "planar_snake.py")
    if (hp or {}).get("update") == "numpy":
        files.append(here / "numpy_ppo.py")
    if kw.get("drive", "eq5") != "eq5":
        files.append(here / "cpg.py")
    for f in files:
        h.update(f.read_bytes())
    return h.hexdigest()


# Run variants beyond the paper's settings: task-id prefix -> (algorithm, overrides of its YAML settings)
VARIANTS = {"ppo4": ("ppo", {"n_envs": 4, "n_steps": 512}),    # four environments x 512 = 2048-step rollouts
            # ... and observations standardised by their running statistics, as the original PPO code did
            "ppo4n": ("ppo", {"n_envs": 4, "n_steps": 512, "obs_norm": True}),
            # the paper's layout (2 environments x 1024) with that filter: the filter's effect without the layout's
            "ppon": ("ppo", {"obs_norm": True}),
            # the paper's settings trained on grounds of random friction (domain randomisation, beyond the
            # paper): factors along and across the segments drawn log-uniformly from [0.5, 2] per episode
            "ppor": ("ppo", {"env_kwargs": {"friction_range": [0.5, 2.0]}}),
            # ... with the measured velocity of the body in the state (SnakeTrackingEnv(speed_obs=True), 25
            # values), so that the policy can see how fast the ground lets it move
            "ppovr": ("ppo", {"env_kwargs": {"friction_range": [0.5, 2.0], "speed_obs": True}}),
            # the paper's settings with that state, on the MJCF's ground alone
            "ppov": ("ppo", {"env_kwargs": {"speed_obs": True}}),
            # the paper's settings with PPO's update and rollout-step policy call in numpy (locolab.numpy_ppo):
            # the same algorithm, about 6x faster per update; other rounding, so runs of their own
            "ppof": ("ppo", {"update": "numpy"}),
            # ... trained three times as long (3 x 10^6 steps, the learning rate still dropping at three
            # quarters of the run): is the gap to the paper's errors a matter of training budget?
            "ppofl": ("ppo", {"update": "numpy", "total_timesteps": 3_000_000,
                              "lr": {"initial": 3.0e-4, "final": 3.0e-5, "switch_at": 2_250_000}}),
            # the paper takes its hyperparameters from the original PPO study; that study's own code (OpenAI
            # baselines ppo1, run_mujoco.py) differs from SB3's PPO in four ways, all taken here: advantages
            # standardised over the whole 2048-step rollout (SB3: each minibatch of 64), no gradient clipping
            # (SB3: norm 0.5), the running observation filter, the value loss at weight 1 (SB3: 0.5); numpy update
            "ppo1": ("ppo", {"update": "numpy", "obs_norm": True, "adv_norm": "rollout", "max_grad_norm": None,
                             "vf_coef": 1.0}),
            # ... without the filter: the original code's update alone, against ppof (SB3's update in numpy)
            "ppo1u": ("ppo", {"update": "numpy", "adv_norm": "rollout", "max_grad_norm": None, "vf_coef": 1.0})}


def algo_of(name: str) -> str:
    """The algorithm of a task id or model name: "ppo-s0" -> "ppo", "ppo4-s1" -> "ppo" (VARIANTS)."""
    prefix = name.split("-")[0]
    return VARIANTS[prefix][0] if prefix in VARIANTS else prefix


def layout_of(name: str) -> dict:
    """{flag: bool} of rl_analysis.STATE_FLAGS: what the state of experiment rl's run `name` holds beyond the
    paper's (its VARIANTS env_kwargs; all False for the paper's settings and names not in VARIANTS)."""
    from .rl_analysis import STATE_FLAGS
    kw = VARIANTS.get(name.split("-")[0], (None, {}))[1].get("env_kwargs", {})
    return {k: bool(kw.get(k, False)) for k in STATE_FLAGS}


def load_hparams(algo: str) -> dict:
    path = HYPERPARAMS / f"{algo}.yml"
    if not path.exists():
        raise LogError(path, None, f"no hyperparameter file for algorithm {algo!r} (known: {ALGOS})")
    with open(path) as f:
        hp = yaml.safe_load(f)
    for key in ("algo", "total_timesteps", "lr", "net_arch", "activation", "log_every"):
        if key not in hp:
            raise LogError(path, key, "missing")
    return hp


def _algo_class(name: str):
    import stable_baselines3 as sb3
    return {"PPO": sb3.PPO, "SAC": sb3.SAC, "TD3": sb3.TD3, "DDPG": sb3.DDPG}[name]


STEP_THREADS = 2        # threads that step a vector env's environments (this machine's cores)


class _EnvThread(threading.Thread):
    """A daemon thread that runs `fn` once each time `go` is released, then releases `done`; an exception
    is kept in `error` for the caller to take and re-raise."""

    def __init__(self, fn):
        super().__init__(daemon=True)
        self.fn, self.error, self.stop = fn, None, False
        self.go, self.done = threading.Lock(), threading.Lock()
        self.go.acquire()
        self.done.acquire()
        self.start()

    def run(self) -> None:
        while True:
            self.go.acquire()
            if self.stop:
                return
            try:
                self.fn()
            except BaseException as e:   # handed to the calling thread, re-raised there
                self.error = e
            self.done.release()


def _threaded_dummy_vec_env():
    from stable_baselines3.common.vec_env import DummyVecEnv

    class ThreadedDummyVecEnv(DummyVecEnv):
        """DummyVecEnv whose environments step in STEP_THREADS groups at the same time: env i belongs to
        group i % STEP_THREADS, group 0 steps in the calling thread, each other group in a thread of its own.
        mj_step releases the GIL, so the physics of the groups runs on as many cores. Results are identical to
        DummyVecEnv's (test_threaded_vec_env_steps_exactly_like_dummy_vec_env): `_step_one` is the loop body
        of SB3 2.9's DummyVecEnv.step_wait, for one environment."""

        def __init__(self, env_fns):
            super().__init__(env_fns)
            self._closed = False
            groups = [list(range(g, self.num_envs, STEP_THREADS)) for g in range(min(STEP_THREADS, self.num_envs))]
            self._own = groups[0]
            self._threads = [_EnvThread(lambda g=g: self._step_group(g)) for g in groups[1:]]

        def _step_group(self, group) -> None:
            for i in group:
                self._step_one(i)

        def _step_one(self, i: int) -> None:
            obs, self.buf_rews[i], terminated, truncated, self.buf_infos[i] = self.envs[i].step(self.actions[i])
            self.buf_dones[i] = terminated or truncated
            self.buf_infos[i]["TimeLimit.truncated"] = truncated and not terminated
            if self.buf_dones[i]:
                self.buf_infos[i]["terminal_observation"] = obs
                obs, self.reset_infos[i] = self.envs[i].reset()
            self._save_obs(i, obs)

        def step_wait(self):
            for t in self._threads:
                t.go.release()
            error = None
            try:
                self._step_group(self._own)
            except BaseException as e:
                error = e
            for t in self._threads:          # always wait for every thread, even after an error
                t.done.acquire()
                if t.error is not None:
                    error, t.error = error or t.error, None
            if error is not None:
                raise error
            # SB3's DummyVecEnv returns a deep copy of the infos; a new list of them is enough here, since
            # every step stores new ones (a Monitor-wrapped SnakeTrackingEnv returns a new info dict each
            # step, and a new array as its terminal observation)
            return (self._obs_from_buf(), np.copy(self.buf_rews), np.copy(self.buf_dones), list(self.buf_infos))

        def _obs_from_buf(self):
            # DummyVecEnv deep-copies its dict of observation buffers; a Box observation is one array
            return self.buf_obs[None].copy() if self.keys == [None] else super()._obs_from_buf()

        def close(self) -> None:
            if self._closed:
                return
            self._closed = True
            for t in self._threads:
                t.stop = True
                t.go.release()
            for t in self._threads:
                t.join()
            super().close()

    return ThreadedDummyVecEnv


def make_vec_env(n_envs: int, monitor_dir: Path, append: bool = False, env_kwargs: dict | None = None):
    """`n_envs` Monitor-wrapped environments (SnakeTrackingEnv(**env_kwargs)); more than one step in
    parallel threads (same results)."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv
    monitor_dir.mkdir(parents=True, exist_ok=True)
    kw = dict(env_kwargs or {})

    def factory(i):
        return lambda: Monitor(SnakeTrackingEnv(**kw), str(monitor_dir / f"env{i}"), override_existing=not append)
    cls = _threaded_dummy_vec_env() if n_envs > 1 else DummyVecEnv
    return cls([factory(i) for i in range(n_envs)])


def _speed_settings(model) -> None:
    """No argument checks in torch.distributions: they re-check loc and scale on every policy call, and
    no number changes without them (the committed PPO run, trained with them on, is matched by
    test_slice_matches_committed_run). A NaN policy output is then not refused there, but the curve and
    the evaluation show it. Process-wide; set when a model is built or loaded. And PPO's policy calls in
    plain torch operations (lean_policy), bit-identical, on this model's policy."""
    import torch
    from . import lean_policy
    torch.distributions.Distribution.set_default_validate_args(False)
    lean_policy.install(model.policy)      # an off-policy algorithm's policy is left as it is


def build_model(hp: dict, venv, seed: int, tb_dir: Path | None):
    import torch
    from stable_baselines3.common.noise import NormalActionNoise
    skip = {"algo", "total_timesteps", "n_envs", "lr", "net_arch", "activation", "log_every", "action_noise_sigma",
            "obs_norm", "env_kwargs", "update", "adv_norm"}
    kwargs = {k: v for k, v in hp.items() if k not in skip}
    lr = hp["lr"]
    kwargs["learning_rate"] = StepLR(lr["initial"], lr["final"], lr["switch_at"], hp["total_timesteps"])
    act = {"tanh": torch.nn.Tanh, "relu": torch.nn.ReLU}[hp["activation"]]
    kwargs["policy_kwargs"] = {"net_arch": list(hp["net_arch"]), "activation_fn": act}
    if hp.get("obs_norm"):
        if hp["algo"] != "PPO":     # the filter is updated from PPO's rollout buffer
            raise UsageError(f"obs_norm is implemented for PPO only, not {hp['algo']}")
        from .obs_norm import RunningObsNorm
        kwargs["policy_kwargs"]["features_extractor_class"] = RunningObsNorm
    if "action_noise_sigma" in hp:
        n = venv.action_space.shape[0]
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n), hp["action_noise_sigma"] * np.ones(n))
    model = _algo_class(hp["algo"])("MlpPolicy", venv, seed=seed, device="cpu", verbose=0,
                                   tensorboard_log=str(tb_dir) if tb_dir else None, **kwargs)
    _speed_settings(model)
    _install_update(model, hp)
    return model


def _install_update(model, hp: dict) -> None:
    """`update: numpy` (PPO only): PPO's update and rollout-step policy call in numpy (locolab.numpy_ppo),
    with `adv_norm` (minibatch or rollout) and `max_grad_norm: null` (no clipping) available;
    `update: torch` or none: SB3's own, PPO's with its Adam step done by locolab.flat_adam and its train
    loop by locolab.lean_update (both bit-identical)."""
    update = hp.get("update", "torch")
    if update not in ("torch", "numpy"):
        raise UsageError(f"update must be 'torch' or 'numpy', not {update!r}")
    if update == "torch":
        if hp.get("adv_norm", "minibatch") != "minibatch" or ("max_grad_norm" in hp and hp["max_grad_norm"] is None):
            raise UsageError("adv_norm: rollout and max_grad_norm: null need update: numpy (SB3's own update has "
                             "neither)")
        if hp["algo"] == "PPO":     # torch's Adam over one flat copy of the policy, and SB3's train loop
            from . import flat_adam, lean_update    # without its bookkeeping: bit-identical
            flat_adam.install(model.policy)
            lean_update.install(model)
        return
    from . import numpy_ppo
    try:
        numpy_ppo.install(model, hp.get("adv_norm", "minibatch"))
    except ValueError as e:
        raise UsageError(str(e)) from None


def _rng_state(model) -> dict:
    import torch
    return {"np": np.random.get_state(), "torch": torch.get_rng_state(), "py": random.getstate(),
            "action_space": model.action_space.np_random.bit_generator.state}


def _set_rng_state(model, st: dict) -> None:
    import torch
    np.random.set_state(st["np"])
    torch.set_rng_state(st["torch"])
    random.setstate(st["py"])
    model.action_space.np_random.bit_generator.state = st["action_space"]


_MONITOR_ATTRS = ("rewards", "needs_reset", "episode_returns", "episode_lengths", "episode_times", "total_steps")


def save_checkpoint(model, venv, ckpt: Path, extra: dict) -> None:
    """Everything needed to continue exactly: model + optimiser, replay buffer, env/Monitor/RNG states."""
    tmp = ckpt.with_name(ckpt.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    model.save(tmp / "model.zip")
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    envs = []
    for mon in venv.envs:
        mon.results_writer.file_handler.flush()
        envs.append({"env": mon.unwrapped.get_state(),
                     "monitor": {a: pickle.loads(pickle.dumps(getattr(mon, a))) for a in _MONITOR_ATTRS},
                     "monitor_bytes": mon.results_writer.file_handler.tell()})
    noise = getattr(model, "action_noise", None)
    state = {"envs": envs, "rng": _rng_state(model), "extra": extra,
             "noise": pickle.dumps(noise) if noise is not None else None}
    with open(tmp / "state.pkl", "wb") as f:
        pickle.dump(state, f)
    shutil.rmtree(ckpt, ignore_errors=True)
    os.replace(tmp, ckpt)


def load_checkpoint(hp: dict, ckpt: Path, monitor_dir: Path, tb_dir: Path | None):
    with open(ckpt / "state.pkl", "rb") as f:
        state = pickle.load(f)
    # Monitor CSVs: cut what was written after the checkpoint, then append.
    for i, e in enumerate(state["envs"]):
        p = monitor_dir / f"env{i}.monitor.csv"
        if p.exists():
            with open(p, "r+b") as f:
                f.truncate(e["monitor_bytes"])
    venv = make_vec_env(hp.get("n_envs", 1), monitor_dir, append=True, env_kwargs=hp.get("env_kwargs"))
    model = _algo_class(hp["algo"]).load(ckpt / "model.zip", env=venv, device="cpu", force_reset=False,
                                          tensorboard_log=str(tb_dir) if tb_dir else None)
    _speed_settings(model)
    _install_update(model, hp)
    if (ckpt / "replay_buffer.pkl").exists():
        model.load_replay_buffer(ckpt / "replay_buffer.pkl")
    for mon, e in zip(venv.envs, state["envs"]):
        mon.unwrapped.set_state(e["env"])
        for a, v in e["monitor"].items():
            setattr(mon, a, v)
    if state["noise"] is not None:
        model.action_noise = pickle.loads(state["noise"])
    _set_rng_state(model, state["rng"])
    return model, venv, state["extra"]


def _callback(hp, ckpt: Path, checkpoint_every: int, extra: dict, stop_at: int | None,
              kill_after_checkpoint: int | None, wall_budget_s: float | None, t_start: float):
    from stable_baselines3.common.callbacks import BaseCallback
    log_every = hp["log_every"]
    session_start = time.perf_counter()

    class Track(BaseCallback):
        killed = False
        budget_hit = False
        pending_obs = None      # the last rollout's observations, for the running normalisation (obs_norm)

        def _row(self):
            buf = self.model.ep_info_buffer
            if buf:
                self_extra = extra
                self_extra["curve"].append((self.num_timesteps, float(np.mean([e["r"] for e in buf])),
                                            float(np.mean([e["l"] for e in buf])), len(self_extra["episodes"])))

        def _on_rollout_start(self) -> None:
            if Track.pending_obs is not None:       # before the checkpoint, so that it holds the update
                self.model.policy.features_extractor.update(Track.pending_obs)
                Track.pending_obs = None
            if self.num_timesteps >= extra["next_ckpt"]:
                extra["wall_s"] += time.perf_counter() - t_start[0]
                t_start[0] = time.perf_counter()
                while extra["next_ckpt"] <= self.num_timesteps:
                    extra["next_ckpt"] += checkpoint_every
                extra["steps"] = self.num_timesteps
                save_checkpoint(self.model, self.training_env, ckpt, extra)
                if kill_after_checkpoint is not None and self.num_timesteps >= kill_after_checkpoint:
                    Track.killed = True
                if wall_budget_s is not None and time.perf_counter() - session_start >= wall_budget_s:
                    Track.budget_hit = True

        def _on_step(self) -> bool:
            if Track.killed or Track.budget_hit:
                return False
            for i, info in enumerate(self.locals["infos"]):
                ep = info.get("episode")
                if ep is not None:
                    extra["episodes"].append((self.num_timesteps, i, float(ep["r"]), int(ep["l"])))
            if log_every != "rollout" and self.num_timesteps % int(log_every) == 0:
                self._row()
            if stop_at is not None and self.num_timesteps >= stop_at:
                return False
            return True

        def _on_rollout_end(self) -> None:
            if log_every == "rollout":
                self._row()
            if hp.get("obs_norm"):
                Track.pending_obs = self.model.rollout_buffer.observations.copy()

    return Track()


def train_ppo_task(task: dict, out) -> dict:
    """A runner task {"id", "seed", "steps", "hp"} of an experiment that trains PPO beyond experiment rl
    (rl-joints, rl-obstacles): `train` into its Outputs for task["steps"] (train scales the schedule to them),
    checkpoints every 50k steps (a quick run's, under 10^6 steps, every 1000); resumed unless LOCOLAB_RL_FRESH=1."""
    import os
    quick = task["steps"] < 1_000_000
    return train("ppo", task["seed"], task_id=task["id"], data_dir=out.data, models_dir=out.models,
                 scratch=out.scratch, total_timesteps=task["steps"],
                 checkpoint_every=1000 if quick else 50_000, hp_overrides=task["hp"],
                 resume=os.environ.get("LOCOLAB_RL_FRESH") != "1")


def train(algo: str, seed: int, *, task_id: str, data_dir: Path, models_dir: Path, scratch: Path,
          total_timesteps: int | None = None, stop_at: int | None = None, checkpoint_every: int = 50_000,
          kill_after_checkpoint: int | None = None, wall_budget_s: float | None = None,
          resume: bool = True, tensorboard: bool = True, hp_overrides: dict | None = None) -> dict:
    """Train (or resume) one run; write its curve, episodes, run record and model. Returns a summary.

    total_timesteps: the schedule's and learn()'s total (default: the YAML's). stop_at: stop once this
    many steps are done (a slice of the full run: identical to its beginning). kill_after_checkpoint:
    simulate an interruption right after the first checkpoint at or after this step (tests).
    wall_budget_s: stop at the first checkpoint after this call has run this long (this session's share);
    a later call resumes from the checkpoint. hp_overrides: replace YAML values (tests use a small
    replay buffer: until it is full, sampling from it does not depend on its capacity).
    """
    import torch
    from stable_baselines3.common.utils import set_random_seed
    torch.set_num_threads(1)
    hp = load_hparams(algo)
    hp.update(hp_overrides or {})
    if total_timesteps is not None:
        # the schedule scaled to the shorter (or longer) run: the switch at the same fraction of it
        scale = total_timesteps / hp["total_timesteps"]
        hp["total_timesteps"] = int(total_timesteps)
        hp["lr"] = dict(hp["lr"], switch_at=int(round(hp["lr"]["switch_at"] * scale)))
    total = hp["total_timesteps"]
    work = Path(scratch) / task_id
    ckpt, monitor_dir = work / "ckpt", work / "monitor"
    tb_dir = work / "tb" if tensorboard else None
    fp = fingerprint(algo, hp)
    if resume and (ckpt / "state.pkl").exists():
        model, venv, extra = load_checkpoint(hp, ckpt, monitor_dir, tb_dir)
        if extra.setdefault("fingerprint", fp) != fp:
            warnings.warn(f"{ckpt}: written by other environment or hyperparameter files; starting over")
            venv.close()
            resume = False
        resumed_from = extra["steps"]
    if not (resume and (ckpt / "state.pkl").exists()):
        shutil.rmtree(work, ignore_errors=True)
        set_random_seed(seed)
        venv = make_vec_env(hp.get("n_envs", 1), monitor_dir, env_kwargs=hp.get("env_kwargs"))
        model = build_model(hp, venv, seed, tb_dir)
        extra = {"curve": [], "episodes": [], "next_ckpt": checkpoint_every, "wall_s": 0.0, "steps": 0,
                 "fingerprint": fp}
        resumed_from = 0
    try:
        t_start = [time.perf_counter()]
        cb = _callback(hp, ckpt, checkpoint_every, extra, stop_at, kill_after_checkpoint, wall_budget_s, t_start)
        remaining = total - model.num_timesteps
        if remaining > 0:
            model.learn(total_timesteps=remaining, callback=cb, reset_num_timesteps=False,
                        tb_log_name=task_id, progress_bar=False)
        extra["wall_s"] += time.perf_counter() - t_start[0]
        steps = int(model.num_timesteps)
        killed = type(cb).killed
        complete = steps >= total and not killed and not type(cb).budget_hit
        if killed:      # a simulated crash: nothing but the checkpoint survives
            return {"steps": steps, "killed": True, "files": []}
        files = write_outputs(task_id, algo, seed, model, extra, steps, complete, hp, data_dir, models_dir,
                              resumed_from)
    finally:
        venv.close()
    return {"steps": steps, "complete": complete, "wall_s_total": extra["wall_s"], "resumed_from": resumed_from,
            "files": files}


def write_outputs(task_id, algo, seed, model, extra, steps, complete, hp, data_dir, models_dir, resumed_from):
    data_dir, models_dir = Path(data_dir), Path(models_dir)
    meta = {"algo": algo, "seed": seed, "steps": steps, "complete": complete,
            "total_timesteps": hp["total_timesteps"], "log_every": hp["log_every"]}
    curve = pd.DataFrame(extra["curve"], columns=CURVE_COLUMNS)
    curve = curve.astype({"step": "int64", "episodes": "int64", "ep_rew_mean": "float64", "ep_len_mean": "float64"})
    eps = pd.DataFrame(extra["episodes"], columns=EPISODE_COLUMNS)
    eps = eps.astype({"step": "int64", "env": "int64", "ep_return": "float64", "ep_length": "int64"})
    f1 = logs.write_table(curve, data_dir / f"{task_id}-curve.parquet", meta)
    f2 = logs.write_table(eps, data_dir / f"{task_id}-episodes.parquet", meta)
    wall = float(extra["wall_s"])
    run = pd.DataFrame({"steps": [steps], "complete": [bool(complete)], "wall_s": [wall],
                        "steps_per_s": [steps / wall if wall > 0 else 0.0]})
    f3 = logs.write_table(run, data_dir / f"{task_id}-run.parquet", dict(meta, nondeterministic="wall_s, steps_per_s"))
    f4 = save_model(model, models_dir / f"{task_id}.zip")
    return [f1, f2, f3, f4]


# -- model files -------------------------------------------------------------------------------------

_NONDETERMINISTIC = ["ep_info_buffer", "ep_success_buffer", "start_time", "_logger", "_custom_logger",
                     "tensorboard_log", "action_noise", "_last_obs", "_last_original_obs", "_last_episode_starts",
                     "_num_timesteps_at_start", "lr_schedule"]  # lr_schedule is rebuilt from learning_rate on load


def save_model(model, path: Path) -> Path:
    """model.save, then rewrite the zip with fixed entry dates so the same run writes the same sha256.
    Wall-clock fields (start_time, the Monitor times in ep_info_buffer) and training-only state are left out."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    model.save(buf, exclude=_NONDETERMINISTIC)
    normalise_zip(buf.getvalue(), path)
    return path


_ADDRESS = re.compile(rb" at 0x[0-9a-f]+")


def normalise_zip(raw: bytes, path: Path) -> None:
    """Rewrite an SB3 zip so that it depends on the run alone: fixed entry dates, a fixed system_info, and
    no memory addresses in the `data` entry (SB3 writes the repr of the policy class's functions, e.g.
    "<function ActorCriticPolicy.forward at 0x7f...>", which differ from process to process)."""
    with zipfile.ZipFile(io.BytesIO(raw)) as zin, zipfile.ZipFile(path, "w") as zout:
        for name in sorted(zin.namelist()):
            data = zin.read(name)
            if name == "system_info.txt":
                data = b"saved by locolab (versions in requirements.txt)\n"
            elif name == "data":
                data = _ADDRESS.sub(b"", data)
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zout.writestr(info, data)


def load_model(path: Path, algo: str | None = None):
    """Load a policy zip. Clear errors for a missing or corrupted zip and a wrong observation size;
    a warning for a file outside models/ (SB3 zips can hold pickled objects that run code on load)."""
    path = Path(path)
    if not path.exists():
        raise LogError(path, None, "model file does not exist")
    try:
        inside = path.resolve().is_relative_to(paths.MODELS.resolve())
    except (OSError, ValueError):
        inside = False
    if not inside:
        warnings.warn(f"{path}: loading a stable-baselines3 zip from outside {paths.MODELS}; it can hold "
                      "pickled objects that run code when loaded. Load only files you trust.", stacklevel=2)
    try:
        with zipfile.ZipFile(path) as z:
            bad = z.testzip()
            names = set(z.namelist())
    except (zipfile.BadZipFile, OSError) as exc:
        raise LogError(path, None, f"not a valid zip file ({exc})") from None
    except zlib.error as exc:
        raise LogError(path, None, f"corrupted zip entry ({exc})") from None
    if bad is not None:
        raise LogError(path, bad, "corrupted zip entry (CRC mismatch)")
    if "data" not in names or "policy.pth" not in names:
        raise LogError(path, None, "not a stable-baselines3 model (no 'data' or 'policy.pth' entry)")
    if algo is None:
        algo = algo_of(path.stem)
    if algo.lower() not in ALGOS:
        raise LogError(path, "algorithm", f"unknown algorithm {algo!r} (from the file name unless given; "
                                          f"known: {', '.join(ALGOS)}; pass algo=)")
    cls = _algo_class(algo.upper())
    try:
        model = cls.load(path, device="cpu")
    except Exception as exc:  # noqa: BLE001  (SB3 raises many kinds)
        raise LogError(path, None, f"cannot load as {algo.upper()} ({type(exc).__name__}: {exc})") from None
    shape = tuple(model.observation_space.shape)
    n = n_joints_of(model.action_space.shape[0]) if len(model.action_space.shape) == 1 else 0   # 2n + 1 actions
    known_n = N_JOINTS_RANGE[0] <= n <= N_JOINTS_RANGE[1]
    if not known_n or shape not in {(dims(n, *flags)[0],) for flags in itertools.product((False, True), repeat=3)}:
        want = (f"({dims(n)[0]},) to ({dims(n, True, True, True)[0]},) for its {n} joints"
                if known_n and n != 8
                else f"({OBS_DIM},), ({SPEED_OBS_DIM},) with one of speed_obs, phase_obs and corner_obs, "
                     f"({dims(8, True, True)[0]},) with two or ({dims(8, True, True, True)[0]},) with all three")
        raise LogError(path, "observation_space", f"shape {shape}, but SnakeTracking-v0 observations have shape "
                                                  f"{want}")
    return model
