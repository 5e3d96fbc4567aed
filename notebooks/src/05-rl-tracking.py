# %% [markdown]
# # 05 · RL trajectory tracking for a wheelless planar snake
#
# Paper: *Application and evaluation of reinforcement learning for two-dimensional trajectory tracking in
# snake-like robots* (`../shared/papers/rl-snake-tracking.txt`).
#
# **Claim.** An 8-joint wheelless snake driven by the serpenoid of eq. 5, whose 17 coefficients are
# changed every 64 ms by a policy, learns with PPO to follow straight reference trajectories in time
# (seven angles from −45° to +45° in training) and generalises to unseen ones (±22.5°, a combined path),
# with maximum errors of 0.093 / 0.040 m (x / y) on 0°; PPO beats SAC, TD3 and DDPG in mean episodic
# training reward (Table 2).
#
# Here: the same interface in MuJoCo (model `models/mjcf/planar_snake.xml`, environment
# `locolab/SnakeTracking-v0` in `locolab.snake_tracking`), stable-baselines3 training
# (`locolab.rl_training`, hyperparameters in `lib/locolab/hyperparams/*.yml`), runs through
# `python -m locolab regenerate rl`. This notebook loads `data/rl/` and `models/rl/` (and, beyond the
# paper, `data/rl-friction/` for other grounds, `data/rl-obstacles/` among posts and `data/rl-joints/`
# for other numbers of joints); the few rollouts it re-runs are diagnoses.

# %% tags=["parameters"]
REGENERATE = False

# %%
import os

os.environ.setdefault("MPLBACKEND", "Agg")
import locolab  # noqa: F401  (selects the offscreen GL backend before mujoco is imported)
import pandas as pd
from locolab import figures, paper, rl_analysis as ra, render, snake_tracking as st, serpenoid as sp, tables

pd.set_option("display.width", 160)
if REGENERATE:  # hours of CPU: trains PPO x3, SAC, TD3, DDPG (resuming from checkpoints), then evaluates
    from locolab import runner
    runner.regenerate("rl", command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-friction", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-obstacles", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-slopes", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-cpg", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-lag", command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-aim", command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-start", command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-ensemble", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-unseen", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-mirror", workers=2, command="notebook 05-rl-tracking REGENERATE=True")
    from locolab import exp_rl_confirm
    for ids in (exp_rl_confirm.POLICIES, [t["id"] for t in exp_rl_confirm.eval_tasks()]):   # train, then judge
        runner.regenerate("rl-confirm", workers=2, only=list(ids), command="notebook 05-rl-tracking REGENERATE=True")
    runner.regenerate("rl-joints", command="notebook 05-rl-tracking REGENERATE=True")

# %% [markdown]
# ## Set-up: robot, frames, state, action, reward
#
# - **Robot**: 9 capsules (length 0.1 m, radius 0.02 m; the paper leaves L symbolic) joined by 8 yaw
#   joints with position servos; head 0.5 kg, the other segments 0.1 kg (paper). Ground contact:
#   anisotropic Coulomb friction, 0.1 along a segment and 1.0 across it (capsule–plane `<pair>`; the
#   first tangent of that contact frame follows the capsule axis — `tests/test_snake_tracking.py` drags
#   a capsule at six yaw angles). Physics step 4 ms, 16 substeps per 64 ms control step.
# - **Eq. 5**: θ_i[k] = α_i sin(kω + Σ_{n=1..i} β_n) + γ with ω = 0.1 rad per step (a 4 s period;
#   not in the paper). We read the printed Σ_{n=0}^{i} β_i as a cumulative phase. Joint 1 is the tail
#   joint, so positive β makes the wave run head → tail and the snake move head first.
# - **Frames**: world x forward (the snake starts at the origin facing +x), y left. A trajectory is a
#   polyline of straight pieces starting at the robot; a reference point moves along it at 0.1 m/s,
#   starting 0.05 m ahead. Errors are in the frame of the current piece: (e_x, e_y) = R(−ϑ)(p_ref − p),
#   e_d = |(e_x, e_y)|, with p the robot's **centre of mass** (the paper plots the head; the head swings
#   sideways with every undulation — its path is drawn too). θ = mean segment yaw, ϑ = piece angle,
#   e_θ = LOS heading error towards a look-ahead point 0.3 m ahead of p's projection on the piece.
# - **State** (23): α_1..8, β_1..8, γ, e_d, e_x, e_y, e_θ, θ, ϑ. **Action** (17): Δα, Δβ, Δγ in [−1, 1],
#   scaled to ±0.05 rad (α, β) and ±0.02 rad (γ) per step; α ∈ [0, 1], β ∈ [−1.2, 1.2], γ ∈ [−0.3, 0.3] rad.
# - **Reward** (eq. 6, C = 10³, B = 10⁶): −100 and the episode ends when e_d ≥ 0.5 m or the reference is
#   passed (e_x < 0 and e_y < 0); otherwise −((e_d C)²/B + 0.2 (e_θ C)²/B). Training episodes: one of the
#   seven angles and a length of 1.0–2.0 m, drawn per episode.

# %%
# NBVAL_CHECK_OUTPUT
print("control step s:", st.FRAME_SKIP * 0.004, "| reference speed m/s:", st.V_REF_M_S, "| look-ahead m:", st.LOOKAHEAD_M)
print("train angles deg:", st.TRAIN_ANGLES_DEG, "| lengths m:", st.TRAIN_LENGTHS_M)
print("test trajectories (angle deg, length m):", st.TEST_TRAJECTORIES)
print("obs, action dims:", st.OBS_DIM, st.ACT_DIM, "| paper:", paper.RL["state_dim"], paper.RL["action_dim"])

# %% [markdown]
# ## Fig 3 — training curves
# The logged value is SB3's `ep_rew_mean` (mean return of the last 100 episodes): once per 2048-step
# rollout for PPO (two environments × 1024 steps), every 1000 steps for the others — the paper's sampling.

# %%
fig = ra.plot_curves()
figures.save(fig, "rl-fig3-training-curves");

# %% [markdown]
# ## Training: steps reached and wall time
# Every run is meant to reach 10⁶ steps. The off-policy runs make one gradient step per environment step
# and are several times slower than PPO on this 2-core machine (shared with other jobs while they ran); a
# run that is not `complete` below stopped at a 50k-step checkpoint and resumes from it in a later session
# (`python -m locolab regenerate rl --only sac-s0`). Wall time is the one non-reproducible value.

# %%
# NBVAL_CHECK_OUTPUT
runs = ra.hours_table()
print(runs[["run", "steps", "complete"]].to_string(index=False))

# %%
print(runs[["run", "hours", "hours_per_1e6_steps", "steps_per_s", "paper_hours"]].round(3).to_string(index=False))

# %% [markdown]
# ## Table 2 — mean episodic training reward
# Statistics of every logged value of each run (seed 0); *n* is the number of values actually logged
# (the paper: 489 for PPO, 1000 for the others, both over 10⁶ steps).

# %%
# NBVAL_CHECK_OUTPUT
t2 = ra.rewards_table()
tables.save(t2, "rl-rewards")
print(t2.round(3).to_string(index=False))

# %% [markdown]
# As in the paper, PPO has the highest mean reward of the four and the same order follows: SAC, TD3, then
# DDPG. DDPG's mean comes close to the paper's, with about twice its spread; SAC's and TD3's means stay
# about 20 below the paper's, with a similar spread. SAC learned late (its mean reward stayed near −115 for the first 400k
# steps, Fig 3), which pulls its mean over all 1000 logged values down.
#
# The same statistics over the steps every run has reached (like for like; with every run complete this
# is the whole run, PPO's last rollout aside):

# %%
# NBVAL_CHECK_OUTPUT
upto = ra.common_steps()
print(f"values logged up to step {upto}:")
print(ra.rewards_table(max_step=upto).drop(columns=["paper_mean", "paper_sd"]).round(3).to_string(index=False))

# %%
# NBVAL_CHECK_OUTPUT
tests = ra.stats_tests()
for a, r in tests["ks"].items():
    print(f"KS normality {a}: D = {r['D']:.3f}, p = {'<0.001' if r['p'] < 0.001 else round(r['p'], 3)}")
if tests["kruskal"]:
    k = tests["kruskal"]
    print(f"Kruskal-Wallis: H = {k['H']:.1f}, p = {'<0.001' if k['p'] < 0.001 else round(k['p'], 3)}")
    print("Dunn, Bonferroni-adjusted p (paper: < 0.001 for every pair):")
    print(tests["dunn"].map(lambda p: "<0.001" if p < 0.001 else f"{p:.3f}").to_string())

# %% [markdown]
# As in the paper, no algorithm's logged rewards are normal and Kruskal–Wallis separates the four. Dunn's
# tests separate every pair at p < 0.001, as the paper reports, except TD3 against DDPG (p = 0.017 after
# Bonferroni's correction): our TD3 spent much of its run at DDPG's level (medians −113.0 and −111.8 in
# Table 2 above), which the paper's did not (its median −65.1, against DDPG's −107.0).

# %% [markdown]
# ## Fig 4 — the robot on the 0° trajectory, every 10 steps

# %%
fig = ra.plot_snapshots("ppo-s0", "0", every=10)
figures.save(fig, "rl-fig4-snapshots-0");

# %%
render.show(ra.render_final_pose("ppo-s0", "0"), "PPO, end of the 0° trajectory (MuJoCo render)");

# %% [markdown]
# ## Figs 5, 7, 9, 10 — reference against the robot's path
# Thick: centre of mass (the tracked point); thin: the head.

# %%
fig = ra.plot_paths(["ppo-s0", "los"])
figures.save(fig, "rl-fig5-7-9-10-paths");

# %% [markdown]
# ## Figs 6 and 8 — errors, actions, joint angles, coefficients (0°, +22.5°, −22.5°, combined)

# %%
for traj in st.TEST_TRAJECTORIES:
    fig = ra.plot_outcomes("ppo-s0", traj)
    figures.save(fig, f"rl-outcomes-{ra.TRAJ_FILE[traj]}")

# %% [markdown]
# ## Maximum tracking errors, beside the paper's — with a classical LOS controller
# `los`: the serpenoid offset γ steered by the LOS heading error and β by the along-track error
# (`locolab.los_guidance`), through the same action interface. `ppo` is seed 0 (the paper's single
# run); rows of the other runs follow. Whether each rollout reached the end is printed below the table.

# %%
# NBVAL_CHECK_OUTPUT
err = ra.errors_table()
tables.save(err, "rl-errors")
print(err.round(3).to_string(index=False))

# %%
# NBVAL_CHECK_OUTPUT
ppo = err[err.controller == "ppo"]
below = (ppo.max_err_x_m < ppo.paper_max_err_x_m) & (ppo.max_err_y_m < ppo.paper_max_err_y_m)
print(f"PPO below the paper's maximum x and y errors on {int(below.sum())} of {len(ppo)} test trajectories")
print("x below the paper's:", int((ppo.max_err_x_m < ppo.paper_max_err_x_m).sum()), "| y below the paper's:",
      int((ppo.max_err_y_m < ppo.paper_max_err_y_m).sum()))
lo = err[err.controller == "los"].set_index("trajectory")
pp = ppo.set_index("trajectory")
print("PPO's max error below LOS's, x:", int((pp.max_err_x_m < lo.max_err_x_m).sum()),
      "y:", int((pp.max_err_y_m < lo.max_err_y_m).sum()), f"of {len(pp)}")
print("PPO's mean e_x after the first 10 steps, m:",
      {t: round(float(ra.load_eval("ppo-s0", t).e_x_m.iloc[10:].mean()), 3) for t in st.TEST_TRAJECTORIES})
done = ra.completion_table()
print("A rollout that fails (eq. 6: e_d >= 0.5 m, cause 'lost', or the reference passed, 'passed') ends early;")
print("its maximum errors then cover only the steps before the failure:")
print(done.round(2).to_string(index=False))
print("how the rollouts of each algorithm end:")
print(done.assign(algorithm=done.controller.str.split("-").str[0]).groupby(["algorithm", "cause"]).size()
      .unstack(fill_value=0).to_string())

# %% [markdown]
# ## PPO over three seeds

# %%
# NBVAL_CHECK_OUTPUT
print(ra.seed_spread().round(3).to_string(index=False))

# %% [markdown]
# ## Beyond the paper: every PPO layout we trained, at a glance
# The sections below each change one thing in how PPO is trained (the `what` column) and train it again on
# the same seeds. This is their summary, one row per layout (`ra.layout_summary`): the mean logged training
# reward (mean and SD over its runs; `ppofl`'s covers its 3 × 10⁶ steps, the others' 10⁶), the mean over its
# runs of the mean maximum |e_x| and |e_y| on the four test paths, the test rollouts that reach the end,
# the test paths under the paper's maxima (the target: both errors below, on a rollout that reaches the
# end) summed over its runs and for its best run, the training minutes per 10⁶ steps (on whichever
# machine trained it), and the rollouts on the nine grounds of experiment `rl-friction` that reach the end.
# No layout has a run under the paper's maxima on more than two of the four paths. (The rewards and pass
# rules of experiment `rl-lag` further down go further; see *Training without a pass*.)

# %%
# NBVAL_CHECK_OUTPUT
with pd.option_context("display.width", 250):
    print(ra.layout_summary().round(3).to_string(index=False))

# %% [markdown]
# ## Beyond the paper: PPO with four environments — faster, but does it learn as well?
# Four environments × 512 steps keep the paper's 2048-step rollouts (and the update: minibatches of 64,
# 10 epochs) but need half the policy calls per step of two × 1024, so PPO trains faster
# (`python -m locolab bench rl` times both). It changes the data each update sees: each environment's
# stretch of a rollout is half as long. The same three seeds trained with four environments
# (`ppo4-s0..s2`, `rl_training.VARIANTS`), beside the two-environment runs above:

# %%
# NBVAL_CHECK_OUTPUT
print(ra.seed_spread(prefix="ppo4").round(3).to_string(index=False))

# %%
# NBVAL_CHECK_OUTPUT
cmp_ = ra.variant_comparison()
print(cmp_.drop(columns="hours_per_1e6_steps").round(3).to_string(index=False))
print(cmp_.groupby("layout")[["mean_reward", "mean_max_err_x_m", "mean_max_err_y_m"]].mean().round(3).to_string())

# %%
print(cmp_[["run", "hours_per_1e6_steps"]].round(3).to_string(index=False))

# %% [markdown]
# By the training reward the two layouts learn about as well: their means over seeds differ by less
# than their spread over seeds. Their policies differ on the test trajectories: the four-environment ones
# reach the end of every rollout (`rollouts_completed`), the two-environment ones of half of them, but
# with larger maximum errors. Beware the comparison of errors: a rollout that eq. 6 ends early has its
# maximum taken over the steps before it ended, which flatters the failed ones. Neither layout meets the
# paper's maximum x errors on all four paths. The committed runs of Fig 3, Table 2 and the error table stay the
# two-environment ones, the layout the paper's single 2048-step rollout is closest to; the four-environment
# layout trades a different policy for speed (the ratio of the two training rates is in `bench rl`). The
# training hours above come from different sessions, machines, code versions and machine loads, so only
# the bench's ratio, taken in one run, compares the speeds.

# %% [markdown]
# ## Beyond the paper: PPO's update in numpy — the same algorithm, faster
# Where does a PPO step's time go? The physics is a floor (`bench rl` measures it: the bare mj_step of 10⁶
# steps in two threads). Above it, stable-baselines3 spends most of the rest in torch's per-operation
# overhead, not in arithmetic: the networks are tiny (two layers of 64 units, minibatches of 64), so each
# of the few hundred torch operations of a minibatch (forward, loss, autograd's backward, gradient
# clipping, Adam) costs microseconds of bookkeeping for nanoseconds of work. `locolab.numpy_ppo` writes the
# same algorithm out in numpy: SB3's clipped surrogate, value and entropy terms with their gradients by
# hand, minibatches drawn by the same permutation, the gradient-norm clip and torch's Adam rule, on flat
# float32 arrays that the torch modules share (so saving, loading, evaluation and the checkpoints are
# SB3's own). Tests check every gradient against autograd (to 2·10⁻⁵ of its largest entry, with the
# entropy term on and std ≠ 1), a whole update against SB3's, and an exact resume. Its rounding differs
# from torch's, so a run with it is a new run, not a copy: `ppof-s0..s2` are the paper's settings and
# seeds with this update (`rl_training.VARIANTS`).

# %%
# NBVAL_CHECK_OUTPUT
print(ra.seed_spread(prefix="ppof").round(3).to_string(index=False))
cmp_f = ra.variant_comparison(prefixes=("ppo", "ppof"))
print(cmp_f.drop(columns="hours_per_1e6_steps").round(3).to_string(index=False))
print(cmp_f.groupby("layout", sort=False)[["mean_reward", "mean_max_err_x_m", "mean_max_err_y_m",
                                          "rollouts_completed"]].mean().round(3).to_string())

# %%
print(cmp_f.assign(minutes_per_1e6_steps=cmp_f.hours_per_1e6_steps * 60)[["run", "minutes_per_1e6_steps"]]
      .round(1).to_string(index=False))

# %% [markdown]
# The numpy update learns as SB3's does: the three seeds' mean training rewards (−22.2, −32.0, −23.5;
# −25.9, SD 5.3 over seeds) and those of `ppo-s0..s2` (−28.6, SD 2.9) differ by less than the spread over
# seeds, and so do their test paths completed (8 of 12 against 6 of 12) and their maximum errors. None is
# under the paper's maxima on all four test paths either. What changes is the time: the three runs took
# 9.5–11.6 min per 10⁶ steps on the machine that trained them, inside the 15-minute target.
# `python -m locolab bench rl` times both updates in turn on the same machine (best of three each, since a
# shared machine's speed drifts within minutes): the numpy update 1.5–1.65 times as fast as SB3's torch
# update, at under twice the physics floor, against about three times for SB3's. The torch update is under
# 15 minutes only when the machine is at its fastest (14.3 min in one bench run, 16.0 in another); the numpy
# one was at 9.6–9.7 min in both. With Adam's step over one flat copy of the parameters (`locolab.flat_adam`,
# bit-identical) the numpy update is 1.35 times as fast as SB3's instead of 1.5–1.65. That bench ran on a
# day when the bare physics was 1.6 times slower than in the one before (952 against 606 µs per step), and
# gave 19.4 min for SB3's update and 14.4 for the numpy one. SB3's PPO.train itself then runs as a line-for-line
# copy without its per-minibatch bookkeeping (`locolab.lean_update`, bit-identical: the same parameters,
# Adam state and logged values), which takes about 0.72 of SB3's time per update, alternated in one process;
# over a whole run, where the update is a quarter to a third of the time, the bench measured 1.04 times as fast.
# That bench ran on a slower day still: 25.0 min for SB3's update, 16.9 for the numpy one (both short of
# the target) over a physics floor of 7.5 min. The committed runs of Fig 3, Table 2 and the error table stay SB3's:
# the paper used the Stable-Baselines library, and these runs are a second implementation of its PPO, not
# a replacement.

# %% [markdown]
# ### Does training longer close the gap to the paper's errors?
# With the numpy update 3 × 10⁶ steps take about half an hour here. `ppofl-s0..s1` are `ppof-s0..s1` (the
# paper's settings, seeds 0 and 1) trained three times as long, the learning rate dropping to 3·10⁻⁵ at
# three quarters of the run, as the paper's schedule does at 0.75 × 10⁶ of 10⁶. Two seeds: a probe, not a
# spread.

# %%
fig = ra.plot_run_curves(("ppof-s0", "ppof-s1", "ppof-s2", "ppofl-s0", "ppofl-s1"))
figures.save(fig, "rl-ppofl-curves");

# %%
# NBVAL_CHECK_OUTPUT
long_ = ra.variant_comparison(prefixes=("ppof", "ppofl"))
print(long_.drop(columns="hours_per_1e6_steps").round(3).to_string(index=False))
paper_err = err[err.controller == "ppo"].set_index("trajectory")[["paper_max_err_x_m", "paper_max_err_y_m"]]
e_long = err[err.controller.isin(["ppof-s0", "ppof-s1", "ppofl-s0", "ppofl-s1"])].drop(
    columns=["paper_max_err_x_m", "paper_max_err_y_m"])
print(e_long.join(paper_err, on="trajectory").round(3).to_string(index=False))
print(done[done.controller.isin(["ppof-s0", "ppof-s1", "ppofl-s0", "ppofl-s1"])].round(2).to_string(index=False))
print(ra.whole_path_errors(["ppofl-s0", "ppofl-s1"]).round(3).to_string(index=False))

# %% [markdown]
# Longer training raises the training reward, not the test. Both runs keep improving after 10⁶ steps: the
# medians of their logged rewards over the first 10⁶ steps, the second and after the learning rate drops
# are −10.0, −7.0, −5.5 (`ppofl-s0`) and −19.7, −16.6, −7.5 (`ppofl-s1`); the paper's median over its 10⁶
# steps is −3.1. On the test paths the gain is not reliable. `ppofl-s0` tracks closer in x than `ppof-s0`
# (0.057–0.116 m against 0.092–0.125 m); `ppofl-s1` does worse than `ppof-s1` on the +22.5° and combined
# paths (0.176 and 0.419 m in x against 0.159 and 0.063 m; on the combined path it ends 0.39 m from the
# reference point). Both track so close on 0° and −22.5° that eq. 6's pass rule ends those rollouts within
# 15 mm of the reference point (`end_e_d_m`). Let go on past it (last table), `ppofl-s1` is under the paper's
# maxima on 0° in both x and y (0.090 / 0.037 m against 0.093 / 0.040 m), `ppofl-s0` under its x maximum
# on 0° and −22.5° and its y maximum on the combined path; neither is under both on more than one path. So
# a larger training budget is not what separates our PPO from the paper's numbers: it raises the reward and
# can tighten the tracking near the training angles, and it can also make the combined path worse.

# %% [markdown]
# ## Beyond the paper: PPO with the original PPO code's observation filter
# The paper takes its hyperparameters from the original PPO study. That study's code (OpenAI baselines'
# ppo1) also standardised every observation by its running mean and SD and clipped it to ±5, a step
# stable-baselines3's PPO leaves out. Without it the policy's inputs have very different offsets: over
# training e_x is 0.11 ± 0.08 m while the β sit near 1.1 rad (the filter's statistics are printed below). `ppo4n-s0` is `ppo4-s0` (the same seed, four environments ×
# 512) with that filter (`locolab.obs_norm`), and `ppo4n-s1`, `ppo4n-s2`, ... are its other seeds. The statistics change once per rollout, from the rollout
# before, so a rollout is collected and trained on with the same filter. They are saved in the model file.

# %%
# NBVAL_CHECK_OUTPUT
filtered = sorted(t for t in ra.available_tasks() if t.startswith("ppo4n-"))
pair = ["ppo4-s0"] + filtered
print(cmp_.set_index("run").loc[pair].drop(columns="hours_per_1e6_steps").round(3).to_string())
e4 = err[err.controller.isin(["ppo"] + pair)].pivot(index="trajectory", columns="controller",
                                                   values=["max_err_x_m", "max_err_y_m"])
e4[("max_err_x_m", "paper")] = err[err.controller == "ppo"].set_index("trajectory").paper_max_err_x_m
e4[("max_err_y_m", "paper")] = err[err.controller == "ppo"].set_index("trajectory").paper_max_err_y_m
print(e4.sort_index(axis=1).round(3).to_string())
print(done[done.controller.isin(["ppo-s0"] + pair)].round(2).to_string(index=False))

# %%
# NBVAL_CHECK_OUTPUT
print(ra.seed_spread(prefix="ppo4n").round(3).to_string(index=False))
print(ra.obs_norm_stats("ppo4n-s0").round(3).to_string(index=False))

# %% [markdown]
# Every PPO run we trained, against the target: on which test trajectories are both maximum errors below
# the paper's, on a rollout that reaches the end (`ra.under_paper`)?

# %%
# NBVAL_CHECK_OUTPUT
runs = [t for t in ra.available_tasks() if t.startswith("ppo")]
print(ra.under_paper(runs).to_string())

# %% [markdown]
# The filter helps PPO learn, though four seeds show it less clearly than two did. Over its four seeds
# the mean training reward is −25.2 (SD 3.5), against −30.7 for the same layout without it and −28.6 for
# the paper's layout (the means over their three seeds, above; the paper's Table 2 gives −18.1 for its
# PPO); its worst seed, `ppo4n-s3` (−29.6), lies between those two means. Three of the four filtered runs
# reach the end of all four test trajectories; `ppo4n-s3` fails on 0° at step 300 of 305 (eq. 6). Against
# the target (the table just above): `ppo4n-s1` stays under the paper's maximum errors, x and y, on 0° and
# on +22.5° (x 0.098 against 0.099 there, a millimetre), `ppo4n-s2` on 0°, `ppo4n-s0` and `ppo4n-s3` on
# none. No run of any layout does on the combined path, and on −22.5° only `ppo1u-s1` (the original PPO
# code's update, below): where a run's x error is below the paper's there, its y error is above or its
# rollout failed. So the filter brings PPO to the paper's level
# on some trajectories, not all. The reported PPO (Table 2, the `ppo` rows of the error table) stays
# `ppo-s0`, with the paper's settings as stable-baselines3 reads them, chosen before training. The
# filtered runs came after it, so they are a second experiment, not a better pick of the first.

# %% [markdown]
# ## Beyond the paper: the filter on the paper's layout
# Is it the filter or the four-environment layout that helps? `ppon-s0..s2` are `ppo-s0..s2` (the paper's
# two environments × 1024, the same seeds) with the filter, and nothing else changed:

# %%
# NBVAL_CHECK_OUTPUT
pairs = ["ppo-s0", "ppon-s0", "ppo-s1", "ppon-s1", "ppo-s2", "ppon-s2"]
print(cmp_.set_index("run").loc[pairs].drop(columns="hours_per_1e6_steps").round(3).to_string())
print(ra.seed_spread(prefix="ppon").round(3).to_string(index=False))
en = err[err.controller.isin(["ppo"] + pairs)].pivot(index="trajectory", columns="controller",
                                                    values=["max_err_x_m", "max_err_y_m"])
print(en.round(3).to_string())
print(done[done.controller.isin(pairs)].round(2).to_string(index=False))

# %% [markdown]
# The filter, not the layout, is what raises the training reward: on the paper's layout it gives the
# highest of any PPO of the paper's 8-joint robot we trained for 10⁶ steps, −20.6 (SD 2.1) over three seeds against −28.6 (SD 2.9) without it
# (the paper: −18.1; `ppon-s2` alone −18.7). It does not bring the test errors down. No `ppon` run is under
# the paper's maximum errors on any test trajectory (the table of every run, above): their y errors are
# the larger ones (mean of the four maxima 0.063–0.104 m, against 0.048–0.063 m without the filter), and
# of their twelve test rollouts six fail — five by passing the reference point (`ppon-s1` on −22.5° at
# step 304 of 305), and `ppon-s2` on the combined path by losing it (e_d reaches 0.5 m at step 331 of
# 368, on the last straight piece). So a higher training reward, eq. 6's average over the training trajectories, does not mean lower
# maximum errors on the test paths, and the target stays unmet with the filter on either layout.

# %% [markdown]
# ## Beyond the paper: the original PPO code's settings, where stable-baselines3's differ
# "All hyperparameters used during training were selected as described in the original PPO study." The
# numbers match stable-baselines3's defaults, but that study's own code (OpenAI baselines' ppo1,
# `run_mujoco.py` and `pposgd_simple.py`) differs from SB3's PPO in four ways: it standardises the
# advantages once over the whole 2048-step rollout (SB3: each minibatch of 64 on its own), it does not clip
# the gradient (SB3: global norm 0.5), it has the running observation filter (above), and its value loss has
# weight 1 (SB3: 0.5). `ppo1-s0..s2` are `ppo-s0..s2` (the paper's layout and seeds) with those four, through
# the numpy update (`locolab.numpy_ppo`, which SB3's own update could not do; tests check the rollout-wide
# advantages, the unclipped step and the filter against SB3's policy). Every other setting stays: in
# particular the paper's learning rate drop at 0.75 × 10⁶ steps replaces ppo1's linear annealing.
# `ppo1u-s0..s5` have the first, second and fourth of these but not the filter: the original code's update
# alone, to be set against `ppof` (SB3's update, in the same numpy code); six seeds, the three of the other
# layouts and three more.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_friction as rf
for prefix in ("ppo1", "ppo1u"):
    print(ra.seed_spread(prefix=prefix).round(3).to_string(index=False))
cmp_1 = ra.variant_comparison(prefixes=("ppo", "ppof", "ppon", "ppo1", "ppo1u"))
print(cmp_1.drop(columns="hours_per_1e6_steps").round(3).to_string(index=False))
print(cmp_1.groupby("layout", sort=False)[["mean_reward", "mean_max_err_x_m", "mean_max_err_y_m",
                                          "rollouts_completed"]].mean().round(3).to_string())
orig = [t for t in ra.available_tasks() if t.split("-")[0] in ("ppo1", "ppo1u")]
e1 = err[err.controller.isin(orig)].drop(columns=["paper_max_err_x_m", "paper_max_err_y_m"])
print(e1.join(paper_err, on="trajectory").round(3).to_string(index=False))
print(done[done.controller.isin(orig)].round(2).to_string(index=False))
print(ra.under_paper(orig).to_string())
print(rf.summary().set_index("controller").loc[["ppo-s0", "ppo-s1", "ppo-s2", "ppof-s0", "ppof-s1", "ppof-s2",
                                                *orig, "los"]].round(3).to_string())

# %%
# let go on past the reference point (a live re-simulation: see "Does eq. 6's pass rule hide better tracking?")
whole_1 = ra.whole_path_errors(orig)
print(whole_1[whole_1.cause == "passed"].round(3).to_string(index=False))

# %% [markdown]
# The original code's settings do not bring the paper's errors either.
# - **With the filter** (`ppo1`) they learn no better and track worse on the MJCF's ground: mean training
#   reward −25.7 (SD 3.8 over seeds), against −25.9 (SD 5.3) for `ppof` and −28.6 (SD 2.9) for `ppo`; none
#   of the twelve test rollouts is under the paper's maxima, and their maximum errors are the largest of
#   these layouts (means over the four paths 0.122–0.169 m in x, 0.068–0.091 m in y, against 0.094–0.105
#   and 0.047–0.066 m for `ppof`). The y errors grow as they did with the filter alone (`ppon`).
# - **Without it** (`ppo1u`, the original update alone, six seeds) the y errors are near `ppof`'s (means
#   0.054–0.070 m), the x errors are not smaller (0.087–0.137 m), the mean training reward is −29.3 (SD 1.3),
#   and 23 of the 24 test rollouts reach the end (`ppof` 8 of 12). `ppo1u-s1` is under the paper's maxima
#   on −22.5° (0.073 / 0.050 m against 0.076 / 0.056 m), the first run of any layout to be there;
#   `ppo1u-s2` is too on −22.5° when let go on past the reference point (eq. 6's rule ended that rollout at
#   step 242 of 305 for passing it; let go on, 0.072 / 0.043 m). No seed is under both maxima on 0°, +22.5°
#   or the combined path. Where x is under, y is above: `ppo1u-s3` is under the paper's x maxima on 0°,
#   +22.5° and −22.5° (0.081, 0.083, 0.074 m) and above its y maxima on all four paths (0.062–0.080 m).
# - **On other grounds** (the last table, from experiment `rl-friction` below) both carry over better than
#   SB3's update: 15, 26 and 13 of 36 rollouts reach the end with the filter, 10–16 without it (six seeds),
#   against 6–10 for `ppo` and 9–11 for `ppof`. `ppo1-s1`'s 26 is the level of LOS (24) and of the
#   policies trained on random grounds (`ppor`, 25–28), without ever seeing another ground.
#
# The nine runs took 9.3–11.4 min per 10⁶ steps here. So reading the paper's "original PPO study" literally
# changes where the errors fall, not whether they are under the paper's: one path of four at best.

# %% [markdown]
# ## Does eq. 6's pass rule hide better tracking?
# All but one of the PPO test rollouts that failed (the table of how the rollouts end, above) failed the
# same way: the robot got ahead of *and* left of the reference point, a few millimetres to 12 cm from it
# (`end_e_d_m`). Eq. 6 ends an episode there. (The one other, `ppon-s2` on the combined path, lost it.) As a diagnosis (not a result: training and the error
# table keep eq. 6 as it is), each of those rollouts is run again with the same policy, letting it go on
# past the reference point to the end of the path (`ra.whole_path_errors`): are its maximum errors over the
# whole path below the paper's?
#
# These rollouts are simulated anew each time the notebook runs, from the committed models. On a CPU whose
# floating-point kernels differ from those of the machine that built this notebook, each rollout matches the
# committed one up to the pass and then drifts. Some whole-path maxima change by up to 2 cm; on the one
# other CPU we ran, the four runs named below and their values did not change. nbval therefore checks that
# this cell and the `whole_1` cell above run, not their printed numbers.

# %%
whole = ra.whole_path_errors(runs)
print(whole[whole.cause == "passed"].round(3).to_string(index=False))
print(ra.under_paper(runs, whole_path=whole).to_string())

# %% [markdown]
# Going on past the reference point does not rescue them: of the 28 rollouts that passed it, four end
# under the paper's maxima over the whole path (`ppo-s2`, `ppon-s1` and `ppo1u-s2` on −22.5°, `ppofl-s1` on
# 0°; `ppon-s1` had passed at step 304 of 305); each of those four runs gets one trajectory under instead of
# none, and no run gets all four (`ppovr-s2`, let go on past it on the combined path, loses it later). The largest
# errors come before the pass or after it, on the turns of the combined path (`ppon-s0` there: 0.254 /
# 0.213 m). The pass rule ends these rollouts; it does not hide a tracker that
# meets the paper's numbers.
# %% [markdown]
# ## Does eq. 6 pay for tracking closer?
# Eq. 6 with C = 10³ and B = 10⁶ is −(e_d² + 0.2 e_θ²) per step, in m and rad. What does a tighter track
# earn? Beside `ppo-s0`'s committed test rollouts, the *zero action*: the serpenoid parameters stay at their
# reset values, so the robot runs the reset wave open loop (`ra.reward_margin`; simulated here, a diagnosis).
# `return` is the sum of the rewards over the rollout, `gain_over_zero` what the policy earns beyond doing
# nothing.

# %%
# NBVAL_CHECK_OUTPUT
margin = ra.reward_margin("ppo-s0")
print(margin.round(3).to_string(index=False))
per_step = st.tracking_reward(0.05, 0.0) - st.tracking_reward(0.10, 0.0)
print(f"halving e_d from 0.10 to 0.05 m earns {per_step:.4f} per step, {per_step * 305:.2f} over the "
      f"305 steps of the 0° path; failing costs {-st.FAIL_REWARD:.0f} at once")

# %% [markdown]
# On 0° the reset wave alone ends the path with maximum errors of 0.115 / 0.041 m, 4 mm from `ppo-s0`'s
# 0.111 / 0.045 m and, in x, 2 cm from the paper's 0.093 / 0.040 m, and the policy earns only 0.7 over it
# on a return of about −3. On the ±22.5° paths the zero action loses the reference (−100 and the episode
# ends), and there the policy's gain is over 150. On the combined path the zero action keeps its
# straight line to the end while `ppo-s0` passes the reference point at a turn, so doing nothing scores
# better there. So eq. 6 pays for steering and for not failing. Closing the last few centimetres is worth
# about 2 per episode against 100 for one failure, and `ppo-s0` ends close to the reset gait's error on
# 0°: the reward pulls only weakly toward the paper's maxima.
# The paper's policy tracked closer with the same reward; its simulator, its robot and the interface
# details the paper leaves open (the set-up above) differ from ours, and we cannot say which of them made
# the difference.

# %% [markdown]
# ## Beyond the paper: a reward that charges the error along the path
# If eq. 6 pulls only weakly toward the last few centimetres, a reward that charges them more should close
# the gap, and this is the change the CPG section below ends on. `SnakeTrackingEnv(lag_weight=w,
# lead_weight=v)` adds to every step that does not fail −w (max(e_x, 0) C)² / B when the reference point is
# ahead of the robot and −v (max(−e_x, 0) C)² / B when it is behind (`st.lag_reward`); the −100 and the
# episode's end stay eq. 6's. Experiment `rl-lag`, everything else `ppof`'s (the paper's settings, the numpy
# update, 10⁶ steps, seeds 0–2):
# * `ppolag10-s0..s2`: the lag alone charged, w = 10, v = 0;
# * `ppoex10-s0..s2`: the error along the path charged both ways, w = v = 10;
# * `ppoexy10-s0..s2`: the error across the path charged too, −u (e_y C)² / B with u = 10 (`st.cross_reward`),
#   which makes eq. 6's distance term 11 times as heavy;
# * `ppoalong10-s0..s2` and `ppoalong30-s0..s2`: `ppoexy10`'s weights, and all three at 30, trained under a
#   pass rule for either side (`SnakeTrackingEnv(pass_rule="along")`: passed once e_x < 0, whatever e_y),
#   for the reason the first three give below.
#
# The policies are judged as every other one: on the four test paths under eq. 6's own rule (the extra terms
# are a training reward only), and let go on past the reference point. What the terms cost per step:

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_lag as rlg
for e_x in (0.10, 0.05, -0.05):
    print(f"e_x = {e_x:+.2f} m: eq. 6 {st.tracking_reward(abs(e_x), 0.0):.4f}, lag only {st.lag_reward(e_x, 10.0):.4f}, "
          f"both ways {st.lag_reward(e_x, 10.0, 10.0):.4f} per step; e_y = {e_x:+.2f} m across: "
          f"{st.cross_reward(e_x, 10.0):.4f} more for ppoexy10")

# %% [markdown]
# Per run over the four test paths (table `rl-lag`): the weights, the mean e_x and e_y (m; e_x > 0: the
# reference point ahead of the robot, e_y > 0: to its left), how the rollouts end, those under the paper's
# maxima and the worst errors; then every run's maximum errors on each path.

# %%
# NBVAL_CHECK_OUTPUT
lag = rlg.lag_table()
tables.save(lag, "rl-lag")
print(lag[["controller", "lag_weight", "lead_weight", "cross_weight", "train_pass_rule", "omega_rad_per_step", "mean_e_x_m", "mean_e_y_m", "reached_end", "passed", "lost",
           "below_paper", "whole_below_paper", "worst_err_x_m", "worst_err_y_m", "speed_m_s"]].round(3).to_string(index=False))
err_lag = rlg.errors()
print(err_lag.pivot_table(index="controller", columns="trajectory", values=["max_err_x_m", "max_err_y_m"],
                          sort=False).round(3).to_string())

# %% [markdown]
# Where each keeps the reference point on 0° and +22.5° (seed 0 of each; simulated here), the paper's
# maxima as grey bands:

# %%
for traj in ("0", "+22.5"):
    fig = rlg.plot_offsets(("ppof-s0", "ppolag10-s0", "ppoexy10-s0", "ppoalong10-s0", "ppoalong30-s0"), traj)
    figures.save(fig, f"rl-lag-offsets-{traj}");

# %% [markdown]
# Training (the logged rewards hold the extra terms, so the new runs lie lower by construction):

# %%
fig = rlg.plot_training()
figures.save(fig, "rl-lag-training");

# %% [markdown]
# What charging the error changes, over the four test paths and three seeds of each:
# * **Charging the lag alone moves the robot past the reference point, on its right.** With eq. 6 alone
#   (`ppof`) the point stays 4–7 cm ahead of the robot on average (mean e_x) and on its path (mean e_y
#   −0.01 to +0.03 m). With the lag charged (`ppolag10`) the mean e_x turns negative, −0.03 to −0.06 m:
#   the robot runs ahead of the point. It does so on the point's right (mean e_y +0.07 m), the one
#   side where eq. 6 does not count a pass (e_x < 0 *and* e_y < 0). There it pays neither the lag term nor
#   the −100. So 11 of its 12 rollouts reach the end of their path (`ppof`: 8), but with worse maxima than
#   `ppof`'s, up to 0.31 m in x and 0.14–0.18 m in y.
# * **Charging being ahead too brings the mean e_x to zero, not the robot onto the path.** `ppoex10`'s mean
#   e_x is −0.03 to 0.00 m, and its mean e_y stays +0.05 to +0.06 m. Its x maxima fall to 0.058–0.066 m on
#   the three straight paths for seed 0, but its y maxima are 0.08–0.20 m (0.02 m on the one rollout a pass
#   ended after 2 s). 9 of 12 rollouts reach the end.
# * **Charging both errors 11 times as much as eq. 6 does gets the x errors under the paper's, and only
#   those.** `ppoexy10`'s mean e_x is −0.01 to +0.03 m and its mean e_y +0.01 to +0.04 m. On 0° and +22.5°
#   every seed reaches the end with x maxima of 0.058–0.077 m, under the paper's 0.093 and 0.099 m. On
#   −22.5° eq. 6 ends all three early by a pass; let go on past the point, their x maxima are 0.057–0.071 m,
#   under the paper's 0.076 m. Of the 36 PPO runs trained with eq. 6 alone (experiment `rl`), one
#   (`ppo1u-s3`) is under the paper's x maxima on all three straight paths; here every seed is. On the
#   combined path the x maxima are 0.062, 0.106 and 0.077 m against 0.079 m, over the part of the path each
#   rollout ran. The y maxima are 0.069–0.101 m on 0° and +22.5°, against 0.040 and 0.052 m; let go on
#   past the point, `ppoexy10-s1` ends −22.5° at 0.057 / 0.0562 m, a quarter of a millimetre over the
#   paper's 0.056 m in y. 7 of its 12 rollouts reach the end (5 passes). Not one rollout of these three variants
#   is under the paper's maxima in both x and y, under eq. 6's rule or let go on past the reference point.
#
# So the margin behind the reference point is what eq. 6 pays for, and a heavier price on the error removes
# it. Whatever the price, every variant keeps to the point's right (mean e_y > 0): the pass rule counts a
# pass only when the robot is ahead *and* to the left, and the policies keep out of that quadrant at the
# cost of their y error. The paper's error table needs both errors small at once. That needs a pass rule
# that does not favour one side (e_x < 0 alone, say), or a reward that charges the side the rule leaves
# open. Both are changes to eq. 6, not to its weights.

# %% [markdown]
# ### A pass rule for either side
# The next change is to the rule itself. `SnakeTrackingEnv(pass_rule="along")` counts a pass once e_x < 0,
# on either side of the path (`st.failure_kind`), so no side of the point is safe to run ahead on.
# `ppoalong10` trains under it with `ppoexy10`'s weights and `ppoalong30` with all three weights at 30.
# The rollouts are judged as above, under eq. 6's own rule. Their rows are the `ppoalong` ones of the tables above:
# * **The side bias goes.** A run's mean e_y over its four rollouts is −0.005 to +0.002 m for `ppoalong10`
#   and −0.011 to +0.013 m for `ppoalong30`, against +0.01 to +0.07 m for the three charged variants under
#   eq. 6's rule; a single rollout's lies on either side of the path (−0.04 to +0.03 m).
# * **The margin comes back.** Being ahead now always ends the episode, so the policies keep behind the
#   point again: a rollout's mean e_x is +0.035 to +0.064 m (`ppoalong10`) and +0.015 to +0.067 m
#   (`ppoalong30`), as with eq. 6 alone (`ppof`: −0.004 to +0.084 m). With the weights at 30 the x maxima on the three straight paths are under the paper's in
#   8 of 9 rollouts (0.058–0.125 m; the one over is `ppoalong30-s0` on −22.5°); at 10, in 6 of 9.
# * **y stays the limit.** The y maxima on the straight paths are 0.047–0.084 m at 10 and 0.053–0.125 m at 30.
#   One rollout of the 24 is under both of the paper's maxima: `ppoalong30-s2` reaches the end of −22.5° at
#   0.067 / 0.054 m against 0.076 / 0.056 m. On 0° and +22.5° (paper: 0.040 and 0.052 m in y) none is.
#
# Why y is the hard half: each maximum error is split below into its slow part, the centred average over
# one serpenoid period (4.03 s: the margin and any drift off the path), and the sway about it, which is the
# centre of mass swinging with the undulation (`rlg.sway_split`; simulated here). For the paper's PPO
# (`ppo-s0`) and the closest runs above:

# %%
# NBVAL_CHECK_OUTPUT
sway = rlg.sway_split(("ppo-s0", "ppoexy10-s1", "ppoalong10-s1", "ppoalong30-s2"))
print(sway.pivot_table(index=["controller", "trajectory"], columns="error", sort=False,
                       values=["max_abs_m", "max_abs_slow_m", "max_abs_sway_m", "paper_max_m"]).round(3).to_string())

# %% [markdown]
# The sway about the slow part reaches 0.029–0.067 m in y: 0.029–0.033 m for `ppo-s0`, 0.032–0.067 m for
# the runs trained with the errors charged. For `ppo-s0`, so the paper's 0.040 m on 0° leaves
# under a centimetre for the slow part, which must hold the robot on the path from the start pose on. In x
# the sway is 0.02–0.05 m, and the paper's 0.076–0.099 m leave room for a margin of a few centimetres,
# which the charged runs keep. A snake that undulates by this much can meet the paper's y maxima only with
# its centre of mass on the path at the start and hardly any drift. The paper does not say where its
# errors are measured from (our centre of mass, see the set-up), and a point that sways less, such as the
# average of the body over a wave, would change this budget more than any reward we tried. The slow part is
# roughly the error of such a point (averaged over a window centred on each step, so not one a controller
# could measure as it goes). By it, `ppoalong10-s1` is under the paper's maxima on all three straight paths
# (0.047 / 0.028, 0.072 / 0.048 and 0.054 / 0.039 m), and so is `ppoalong30-s2` on 0° and −22.5°, while
# `ppo-s0`'s x errors stay over on ±22.5° (0.121 and 0.088 m against 0.099 and 0.076 m): the margin belongs
# to the policy, the sway to the point measured.

# %% [markdown]
# ### A faster wave
# The sway is set by how the body undulates, and that is partly our choice: the paper gives no value for
# eq. 5's ω, and ours, 0.1 rad per control step, is a 4.0 s period. How do the policies set the wave? Over
# the 0° rollout, after its first 50 steps (simulated here): the mean amplitude and phase lag, and the share
# of them at their bounds (α ∈ [0, 1], |β| ≤ 1.2 rad):

# %%
# NBVAL_CHECK_OUTPUT
print(rlg.wave_at_bounds(("ppo-s0", "ppof-s0", "ppof-s2", "ppoalong10-s1", "ppow2-s0", "ppow2-s1", "ppow2-s2",
                          "ppow2along30-s0", "ppow2along30-s1", "ppow2along30-s2")).round(3).to_string(index=False))

# %% [markdown]
# The policies drive the wave to its limits. At our ω, half to three quarters of the amplitudes sit at a
# bound (0 or 1 rad) and the phase lags at their largest, 1.2 rad, 88–100 % of the time: a bang-bang wave.
# The runs at twice our ω (below) do the same, with larger amplitudes (mean 0.63–0.91 rad against
# 0.41–0.57).
#
# The same wave held open loop (every α_i = α, β_i = β, γ = 0) at our ω and at twice it, the centre of
# mass's speed and its largest sway about a straight line (simulated here):

# %%
# NBVAL_CHECK_OUTPUT
print(rlg.open_loop_waves().round(3).to_string(index=False))

# %% [markdown]
# At our ω the fastest of these waves makes 0.15 m/s (α 0.5, β 0.6), 1.5 times the reference point's
# 0.1 m/s, and those that make 0.08–0.13 m/s sway 1.5–4.3 cm across the path. At twice ω most of the same
# shapes crawl about twice as fast, and the reference speed comes with a middling amplitude and the
# largest lag (α 0.5, β 1.2: 0.10 m/s), which sways 0.7 cm. So a faster wave offers speed to spare and a
# wave that sways less.
#
# `ppow2-s0..s2` train with eq. 6 alone and its rule, and `ppow2along30-s0..s2` with `ppoalong30`'s weights
# and pass rule, both with the wave at ω = 0.2 (`SnakeTrackingEnv(omega=0.2)`, a 2.0 s period); everything
# else is `ppof`'s, and each is judged with the wave it trained with. Their rows are the `ppow2` and
# `ppow2along30` ones of the tables of `rl-lag` above. Their maximum errors beside the paper's, and how much
# of each is sway:

# %%
# NBVAL_CHECK_OUTPUT
fast = err_lag[err_lag["omega_rad_per_step"].gt(0.1) & err_lag["train_paths"].eq("straight")]
print(fast[["controller", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "paper_max_err_x_m",
            "paper_max_err_y_m", "below_paper", "whole_below_paper"]].round(3).to_string(index=False))
sway_fast = rlg.sway_split(("ppow2-s0", "ppow2-s1", "ppow2-s2", "ppow2along30-s0", "ppow2along30-s1", "ppow2along30-s2"))
print(sway_fast.pivot_table(index=["controller", "trajectory"], columns="error", sort=False,
                            values=["max_abs_m", "max_abs_slow_m", "max_abs_sway_m", "paper_max_m"]).round(3).to_string())

# %%
fig = rlg.plot_offsets(("ppof-s0", "ppow2-s0", "ppow2along30-s0"), "0")
figures.save(fig, "rl-lag-offsets-fast-wave");

# %% [markdown]
# * **Eq. 6 alone (`ppow2`): every rollout reaches the end, and the margin stays.** All 12 rollouts reach
#   the end of their path (`ppof`, the same settings at our ω: 8 of 12). The y maxima are under the paper's
#   in 5 of the 9 straight-path rollouts, all three of `ppow2-s0`'s (0.020, 0.043 and 0.044 m). But the
#   x maxima are over in 8 of 9 (under only for `ppow2-s1` on 0°, 0.082 m): the runs keep 0.06–0.10 m
#   behind the point on average (mean e_x per run), as eq. 6 pays them to.
# * **With the charges and the pass rule for either side (`ppow2along30`): three rollouts under both
#   maxima.** All 12 reach the end (`ppoalong30`, the same at our ω: 7 of 12), with a mean margin of
#   0.04–0.05 m per run. `ppow2along30-s0` ends 0° at 0.057 / 0.027 m against the paper's 0.093 /
#   0.040 m; `-s2` ends 0° at 0.086 / 0.031 m and +22.5° at 0.095 / 0.051 m against 0.099 / 0.052 m. At
#   our ω, `rl-lag` had one such rollout in 24 (`ppoalong30-s2` on −22.5°); in experiment `rl`, `ppo4n-s1`
#   reaches the end of 0° and +22.5° under both. On −22.5° `ppow2along30-s0` misses by 2 mm in each
#   (0.078 / 0.058 m against 0.076 / 0.056 m) and `-s2` in x (0.087 m). On the combined path every run is
#   over (0.114–0.132 m in x, 0.060–0.104 m in y). No run of these six is under both maxima on all four
#   paths, but `ppow2along30-s2` is under them on two paths and within 1.1 cm in x on a third.
# * **Where the gain comes from.** Not from undulating less: these policies still drive the wave to its
#   bounds, with larger amplitudes than at our ω, and their sway in y is 1.2–4.2 cm (`ppo-s0`'s: 2.9–3.3
#   cm). It comes from the slow part: the robot holds the path better (the slow part of the y error is
#   0.7–4.5 cm) and every rollout gets to the end. A policy that used the faster wave's headroom to
#   undulate with smaller amplitudes would sway less, but none of the six learned to.

# %% [markdown]
# ### Paths that turn
# Every run above trained on the paper's straight lines, and on the combined path most are over the
# paper's x maximum (some are under only because eq. 6 ended them early, by a pass). Where on that path (simulated here; the
# piece is the one that holds the reference point):

# %%
# NBVAL_CHECK_OUTPUT
print(rlg.piece_errors(("ppow2along30-s2",)).round(3).to_string(index=False))

# %% [markdown]
# `ppow2along30-s2` holds its margin on the first two pieces and loses it after the second corner, where the
# path turns by 45° (from +22.5° to −22.5°): its x error reaches 0.117 m there, against 0.057–0.085 m on
# the other pieces. A policy that has never met a corner has to learn one at test time.
# `SnakeTrackingEnv(train_paths="turns")` trains on paths that turn (`st.sample_path`): each is one of the
# paper's lengths (1–2 m) split into 1, 2 or 3 equal pieces, each at one of its seven training angles drawn
# anew, so a corner turns by up to 90° and one path in three has a single piece. The combined test path is not
# among them (its ±22.5° are not training angles, its pieces are 0.6 m). Three paths drawn as training
# draws them:

# %%
# NBVAL_CHECK_OUTPUT
import numpy as np
rng = np.random.default_rng(0)
for _ in range(3):
    print([(a, round(l, 3)) for a, l in st.sample_path(rng, "turns")])

# %% [markdown]
# `ppow2turns30-s0..s2` is `ppow2along30` trained on such paths, and `ppow3turns30-s0..s2` the same with the
# wave three times as fast as ours (ω = 0.3, a 1.3 s period), where the open-loop wave comes to the reference
# speed at a smaller amplitude still (α 0.3, β 1.2; the wave open loop, simulated here):

# %%
# NBVAL_CHECK_OUTPUT
print(rlg.open_loop_waves(omegas=(0.3,), alphas=(0.3,), betas=(1.2,)).round(3).to_string(index=False))

# %% [markdown]
# Their errors on the four paths, where the combined path's maxima fall, and how much of each is sway:

# %%
# NBVAL_CHECK_OUTPUT
turns = err_lag[err_lag["train_paths"].eq("turns") & err_lag["train_pass_rule"].eq("along")]
print(turns[["controller", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "paper_max_err_x_m",
             "paper_max_err_y_m", "below_paper", "whole_below_paper"]].round(3).to_string(index=False))
print(rlg.piece_errors(("ppow2turns30-s0", "ppow3turns30-s2")).round(3).to_string(index=False))
sway_turns = rlg.sway_split(("ppow2turns30-s0", "ppow3turns30-s2"), ("0", "+22.5", "-22.5", "combined"))
print(sway_turns.pivot_table(index=["controller", "trajectory"], columns="error", sort=False,
                             values=["max_abs_m", "max_abs_slow_m", "max_abs_sway_m", "paper_max_m"]).round(3).to_string())

# %%
fig = rlg.plot_offsets(("ppow2along30-s2", "ppow2turns30-s0", "ppow3turns30-s2"), "combined")
figures.save(fig, "rl-lag-offsets-turns");

# %% [markdown]
# * **On the combined path the corner matters less, and the x maximum comes down, not under.** The rollouts that reach the end of it have x maxima of 0.095 and 0.099 m (`ppow2turns30`) and
#   0.093–0.100 m (`ppow3turns30`), against 0.114–0.132 m for `ppow2along30` and the paper's 0.079 m:
#   about where `ppof-s0` is (0.092 m), which trained at our ω and with eq. 6 alone. Eq. 6 ends
#   `ppow2turns30-s2`'s rollout by a pass after 132 steps (0.065 / 0.036 m); let go on, it loses the path
#   (0.106 / 0.133 m). Per piece the x maxima are now 0.066–0.095 m, and what is left is the margin: the mean
#   e_x per piece is 0.05–0.08 m, and the slow part of the x maximum 0.072–0.082 m for the two runs shown,
#   with a sway of 3 cm about it.
# * **The y maxima on the combined path mostly fall under the paper's.** They are 0.037–0.053 m for
#   `ppow3turns30` and 0.048 and 0.063 m for `ppow2turns30` (paper: 0.056 m; `ppow2along30`: 0.060–0.104 m):
#   four of the five rollouts that reach the end are under.
# * **The straight paths: 8 of 18 rollouts reach the end under both maxima** (`ppow2along30`: 3 of 9), and
#   2 more that eq. 6 ends by a pass are under both let go on. `ppow2turns30-s2` is under both on all three
#   straight paths (0.071 / 0.026, 0.063 / 0.050 and 0.065 / 0.054 m; on +22.5° let go on past the point).
#   `ppow3turns30-s2` is under on 0° and +22.5° (0.080 / 0.034 and 0.080 / 0.031 m) and misses −22.5° by
#   5 mm in x and 0.1 mm in y (0.081 / 0.0561 m against 0.076 / 0.056 m).
# * **The faster wave does not sway less.** `ppow3turns30`'s sway is 1.7–3.9 cm in x and 1.4–4.1 cm in y
#   (`rlg.sway_split` over its four paths), about as at ω = 0.2; its policies again hold a quarter to two
#   thirds of the amplitudes at a bound on 0° (`rlg.wave_at_bounds`).
#
# No run of these six is under both maxima on all four paths. Training on corners answers the combined path's y error,
# and leaves its x error to the margin that both pass rules keep: 5–8 cm behind the point, so that the
# sway does not carry the robot past it.

# %% [markdown]
# ### Training without a pass
# Both pass rules end an episode with −100 the moment the robot is past the point, so a policy that sways
# 2–4 cm keeps a few centimetres more than that behind it. `SnakeTrackingEnv(pass_rule="none")` ends a
# training episode only when the point is lost (0.5 m); being ahead of it is charged by the lead weight
# (30), as being behind it is by the lag weight. `ppow2free30` is `ppow2turns30` trained so, on six seeds
# (0–5; three more than the other variants, since one of the first three met every maximum). Judged under
# eq. 6's own rule, it fails quickly: the robot now runs on top of the point, e_x and e_y both cross zero,
# and eq. 6 counts a pass within 0.5–12.4 s on 23 of its 24 rollouts. So its rollouts are judged as
# in *Does eq. 6's pass rule hide better tracking?*: let go on past the point to the end of the path
# (`whole_*`), the paper's maxima beside them:

# %%
# NBVAL_CHECK_OUTPUT
free = err_lag[err_lag["train_paths"].eq("turns") & err_lag["train_pass_rule"].eq("none")]
print(free[["controller", "trajectory", "cause", "whole_cause", "whole_max_err_x_m", "whole_max_err_y_m",
            "paper_max_err_x_m", "paper_max_err_y_m", "whole_below_paper"]].round(3).to_string(index=False))
print(rlg.piece_errors(("ppow2free30-s2",), end_on_pass=False).round(3).to_string(index=False))
sway_free = rlg.sway_split(tuple(f"ppow2free30-s{i}" for i in range(6)), ("0", "+22.5", "-22.5", "combined"),
                           end_on_pass=False)
print(sway_free.pivot_table(index=["controller", "trajectory"], columns="error", sort=False,
                            values=["max_abs_m", "max_abs_slow_m", "max_abs_sway_m", "paper_max_m"]).round(3).to_string())

# %%
fig = rlg.plot_offsets(("ppow2turns30-s0", "ppow2free30-s2"), "combined", end_on_pass=False)
figures.save(fig, "rl-lag-offsets-free");

# %% [markdown]
# * **The margin goes, and the x errors with it.** Let go on past the point, the mean e_x per piece of the
#   combined path is 0.000–0.022 m for `ppow2free30-s2` (0.052–0.076 m for `ppow2turns30-s0`), and every
#   one of the 24 rollouts is under the paper's x maximum: 0.056–0.062 m on the combined path against
#   0.079 m, 0.053–0.077 m on the straight ones. Most of these maxima are now the start's: the reference
#   point sets off 5 cm ahead of the robot at rest (`st.LEAD_M`) and is 0.053–0.062 m ahead before the first
#   wave gets the body going (the largest x error falls in the first 3 steps on 15 of the 24 rollouts).
# * **One run of six is under both maxima on all four paths.** `ppow2free30-s2` ends 0° at 0.058 / 0.036 m,
#   +22.5° at 0.062 / 0.039 m, −22.5° at 0.057 / 0.045 m and the combined path at 0.058 / 0.053 m, against
#   the paper's 0.093 / 0.040, 0.099 / 0.052, 0.076 / 0.056 and 0.079 / 0.056 m. Of the other five, `-s4`
#   misses only 0°, by 0.6 mm in y (0.0406 m); `-s5` is under on the three straight paths and over in y on
#   the combined one (0.071 m); `-s0` is under on −22.5° and the combined path and misses 0° by 4 mm in y
#   and +22.5° by 0.6 mm; `-s3` is under on 0° and −22.5°; `-s1` is over in y on all four (0.055–0.087 m).
#   In all, 14 of the 24 rollouts are under both. y is again the limit, now with no margin in x to trade:
#   the slow part of the y error is 1.0–6.1 cm, its sway 1.9–4.4 cm.
# * **Only let go on past the point.** Under eq. 6's own rule, which ends a rollout at its first pass, 23 of
#   the 24 end within 0.5–12.4 s, and the one that reaches the end (`-s0` on +22.5°) is over in y by 0.6 mm.
#   A policy that tracks the point closely crosses it, and eq. 6 calls that a pass. The paper's figures show
#   its robot following each path to the end; it does not say whether a pass could end its test runs.
#
# So the margin behind the point, which every run trained under a pass rule keeps, is what the pass costs in
# training, not what the robot needs: trained on paths that turn, with the errors charged both ways and no
# pass, the x errors fall to the start's and one run of six meets all eight of the paper's maxima (another
# misses one of them by 0.6 mm).

# %% [markdown]
# ### Aiming behind the point
# Under eq. 6's rule a rollout ends at the first step the robot is ahead of the point and to its left, so a
# policy that tracks the point itself crosses it within seconds, and one that keeps a margin behind it carries
# that margin into its x maximum. Between the two lies a controller that aims a fixed distance behind the
# point: `SnakeTrackingEnv(trail_m=0.03)` shows the policy the point moved 3 cm back along its piece (the
# state's e_x less 3 cm, e_d recomputed: `st.trail_obs`) and charges the reward of that point, while the end
# of an episode and every error reported keep the reference itself. At test time `rlg.trailing` hands the
# policy the same view of the paper's state. Since `ppow2free30`'s e_x swings about 3 cm either side of the
# point, 3 cm is about the least that keeps it behind. Three variants, `ppow2free30`'s settings otherwise:
# `ppow2trail30` trained without a pass, `ppow2trail30e6` trained under eq. 6's own pass rule (of the
# reference itself), and `ppow2trail10e6`, the same aiming 1 cm behind; three seeds each, eight for
# `ppow2trail30e6` (`ppow2trail30e6x2`, `-v` and `-h`, the same trained longer, with the body's velocity in the
# state and from random headings, have their own subsections below). Judged
# under eq. 6's rule, and let go on past the point:

# %%
# NBVAL_CHECK_OUTPUT
trail = err_lag[err_lag["controller"].str.split("-").str[0].isin(["ppow2trail30", "ppow2trail30e6", "ppow2trail10e6"])]
print(trail[["controller", "train_pass_rule", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "mean_e_x_m",
             "below_paper", "whole_max_err_x_m", "whole_max_err_y_m", "whole_below_paper"]].round(3).to_string(index=False))
print(trail.groupby("controller", sort=False)[["below_paper", "whole_below_paper"]].sum().to_string())
print(rlg.piece_errors(("ppow2trail30-s0", "ppow2trail30e6-s0"), end_on_pass=False).round(3).to_string(index=False))

# %%
fig = rlg.plot_offsets(("ppow2free30-s2", "ppow2trail30-s1", "ppow2trail30e6-s0"), "-22.5")
figures.save(fig, "rl-lag-offsets-trail");

# %% [markdown]
# * **Without a pass in training, the start and the corners still cross the point.** `ppow2trail30` keeps a
#   mean e_x of 0.012–0.051 m per rollout, about the 3 cm it aims at. Under eq. 6's rule it reaches the end
#   of 6 of its 12 rollouts, and 3 are under both maxima, all on +22.5° (0.064 / 0.036, 0.071 / 0.042 and
#   0.084 / 0.045 m against 0.099 / 0.052 m). Four of the six passes come within 0.6–1.2 s of the start
#   (steps 10–18): the robot at rest surges after the point, which sets off 5 cm ahead, and runs past it
#   (by up to 1.8 cm on −22.5° for `-s1`, so 4.8 cm past its aim; the figure). The other two come on the
#   combined path, after a corner. Let go on past the point, 5 of the 12 are under both maxima; its x maxima
#   on the combined path grow to 0.098–0.114 m, since the mean e_x grows after the corners (0.022 m on the
#   first piece of `-s0`, 0.046–0.053 m on the last two).
# * **Under eq. 6's rule in training, the margin comes back on top of the trail.** `ppow2trail30e6` reaches
#   the end of 31 of its 32 rollouts (eight seeds) under eq. 6's rule, but with a mean e_x of 0.021–0.084 m:
#   the policy aims 3 cm behind the point and keeps, as every run trained under a pass rule does, a few
#   centimetres more behind that. Five rollouts of 32 are under both maxima, one path each (`-s2`, `-s6` and
#   `-s7` on 0°, 0.079–0.087 m in x against 0.093 m; `-s3` and `-s5` on +22.5°, 0.097 and 0.084 m against
#   0.099 m); of the other 27, 18 are over in x (0.084–0.123 m), 8 in y alone (0.044–0.082 m), and `-s6` on
#   −22.5° passes the point.
#
# * **Trained aiming 1 cm behind, the margin comes back all the same.** `ppow2trail10e6` is `ppow2trail30e6`
#   aiming 1 cm behind the point (the aim that the validation paths of the next subsection chose for
#   `ppow2trail30e6-s2`). `-s0` and `-s2` reach the end of all four paths with a mean e_x of 0.044–0.062 m,
#   no closer than the 3 cm-trained runs, and are over in x or y on every path (x 0.077–0.119 m); `-s1` did not
#   learn to track (its training episodes still last about 60 steps at 10⁶ steps, against 220 for `-s0`)
#   and loses the point on three paths. None of its 12 rollouts is under both maxima.
#
# So a fixed aim behind the point trades passes for x error and does not meet the paper's
# maxima under its rule either: no run of the fourteen is under both on more than one of the four paths, and
# trained under the rule a policy keeps its margin behind whatever point it aims at. What a
# pass-free policy would need is to hold back at the start and at the corners, where it now overshoots.

# %% [markdown]
# ### Setting the aim after training
# The aim is not fixed by training: a policy reads only the state's e_x less its trail (`st.trail_obs`), so
# it can be told after training to aim at any distance behind the point, as a line-of-sight controller's
# look-ahead distance is set. Trying aims on the four test trajectories and keeping the best would tune on
# the test, so experiment `rl-aim` (`locolab.exp_rl_aim`) chooses each policy's aim on 10 *validation*
# paths, drawn as training draws its paths (5 straight, 5 that turn; seed `rla.VALIDATION_SEED`, none of
# them a test trajectory): every one of the 52 policies of `rl-lag` trained on paths that turn with the
# wave at ω = 0.2 (`rla.TURN_POLICIES`; not `ppow3turns30`) runs each of them at aims of 0–5 cm, under
# eq. 6's rule. The paper's maxima belong to its four test paths, so the
# bars on the validation paths are their means (`rla.BAR_X_M`, `rla.BAR_Y_M`); `rla.choose_aim` takes the
# aim with the most rollouts under both, then the smallest mean of each rollout's worse error over its bar.
# Only then is each policy, at its chosen aim, judged on the test trajectories. (In fairness: a sweep of
# aims on the test trajectories, run first as a diagnosis on a few of these policies, had shown
# `ppow2trail30e6-s2` under three maxima at 1 cm; the grid and the rule of choice were set after it.)

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_aim as rla

print("validation paths:", "; ".join(rla.spec_text(p) for p in rla.validation_paths()))
print(f"bars: x {rla.BAR_X_M:.3f} m, y {rla.BAR_Y_M:.3f} m")
aim = rla.aim_table()
print(aim.round(3).to_string(index=False))
print(aim.groupby(aim["controller"].str.split("-").str[0], sort=False)[
    ["test_below_paper", "trained_aim_below_paper"]].sum().to_string())
print(rla.by_aim().pivot(index="controller", columns="aim_m", values="under_bars").loc[list(rla.TURN_POLICIES)].to_string())

# %%
fig = rla.plot_by_aim()
figures.save(fig, "rl-aim-validation");

# %%
# NBVAL_CHECK_OUTPUT
test = rla.load_test()
print(test[test["controller"].isin(aim.nlargest(3, "test_below_paper")["controller"])][
    ["controller", "aim_m", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "mean_e_x_m", "below_paper",
     "whole_max_err_x_m", "whole_max_err_y_m"]].round(3).to_string(index=False))

# %% [markdown]
# A diagnosis, not a result: every policy judged on the test trajectories at *every* aim of the grid
# (test trajectories under both maxima under eq. 6's rule, of 4). Choosing the aim here would be tuning on
# the test; the table shows what that would give, and whether any aim of the grid gets there at all.

# %%
# NBVAL_CHECK_OUTPUT
every = rla.load_test(chosen_only=False)
print(every.pivot_table(index="controller", columns="aim_m", values="below_paper", aggfunc="sum",
                        sort=False).astype(int).to_string())

# %% [markdown]
# * **Set after training, the aim mostly does better than trained in.** At the aims chosen on the validation
#   paths, 42 of the 208 test rollouts are under both of the paper's maxima under eq. 6's rule and 135 reach
#   the end, against 34 and 132 at the aims the same policies trained with (`trained_aim_below_paper`); by
#   family, more for `ppow2free30` (5 against 0), `ppow2trail30e6` (8 against 5), `ppow2trail30` (4 against
#   3) and `ppow2trail30e6h`, trained from random headings (5 against 2), fewer for `ppow2turns30` (2 against
#   4), for `ppow2trail30e6x2`, trained twice as long (5 against 8), and for `ppow2trail30e6px2` (1 against
#   2), more for `ppow2trail30e6p`, which reads its wave's phase (12 against 10), none either way for
#   `ppow2trail30e6v`, which reads its velocity, and for `ppow2trail30e6pc`, which reads the next corner too
#   (each of the last six has its own subsection below). Seven of the eight policies trained at 3 cm under eq. 6's rule for 10⁶ steps
#   are told to aim closer, 0–2 cm behind: `ppow2trail30e6-s2` at 1 cm keeps a mean e_x of 0.039–0.043 m
#   (0.058–0.064 m at its trained 3 cm), closer than `ppow2trail10e6`, trained at 1 cm, keeps to its own
#   point. A policy trained under the rule learns a margin behind the point it is shown, and moving that
#   point afterwards moves the robot with it, margin and all. The policies trained without a pass are told
#   to aim farther, 3–5 cm behind, and still cross the point at the start: 15 of their 36 test rollouts end
#   by a pass, 11 of them within 26 steps (1.7 s) of the start.
# * **The best: three of four paths.** `ppow2trail30e6-s2` at 1 cm is under both maxima on 0°
#   (0.069 / 0.036 m against 0.093 / 0.040 m), +22.5° (0.061 / 0.044 against 0.099 / 0.052) and the combined
#   path (0.059 / 0.052 against 0.079 / 0.056), and over in y on −22.5° (0.073 / 0.063 against 0.076 / 0.056),
#   every rollout reaching the end under eq. 6's rule: the closest any run of this workbook has come to the
#   issue's target under the rule that ends a rollout at a pass (before, at most two paths of four). It does
#   not recur on the five seeds trained to see whether it would (`-s3` to `-s7`): at their chosen aims they
#   are under both on 1, 0, 2, 0 and 1 paths, and at any aim of the grid on 2 at most; nor on the five trained
#   twice as long (below), at most 2 at their chosen aims and 3 at any aim, nor on the eight trained with the
#   velocity in the state or from random headings, at most 2 at any aim. `ppow2trail30e6p-s0`, which reads
#   its wave's phase, is under both on three paths at its chosen aim too (2 cm; over in x on the combined path,
#   0.082 against 0.079 m), and so is `ppow2trail30e6p-s5` (3 cm; over in y on 0°, 0.061 against 0.040 m).
# * **One aim meets the target, and the validation paths do not pick it.** Judged at every aim of the grid
#   (the diagnosis above: tuning on the test), one policy is under both maxima on all four test paths:
#   `ppow2trail30e6p-s0` at 1 cm (its subsection below), for which the validation paths chose 2 cm. Of the
#   policies before it the most was 3 (`ppow2trail30e6-s2` at the 1 cm the validation paths chose, and
#   `ppow2trail30e6x2-s2` at 1 cm, not chosen). Choosing each policy's aim on the test itself would bring 63
#   rollouts of 208 under both, against the validation's 42.

# %% [markdown]
# ### Which way the robot faces at the start
# Every policy trained, and every rollout above ran, with the robot at rest facing +x, so on ±22.5° it
# must first turn onto its path. The best run's one miss, −22.5° in y, is that turn: below, its largest
# |e_y| comes 1.3 s in, before the heading has come round to the path's. The paper does not say which way
# its robot faced at the start of its ±22.5° trajectories. Experiment `rl-start` (`locolab.exp_rl_start`)
# repeats `rl-aim` whole — the validation paths, the choice of aim, the test at every aim — with the robot
# at rest turned about its centre of mass to face along the first piece of its path
# (`st.SnakeTrackingEnv(start="path")`). On 0° and the combined path, whose first piece lies along +x,
# nothing changes (a test checks that those rollouts are `rl-aim`'s); LOS guidance, which reads no absolute
# heading, then runs ±22.5° as the 0° run turned, to 10⁻⁹ m (another test). The policies trained facing
# +x only, so this start is new to them: a second reading of a detail the paper leaves open, not a result
# under the first.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_start as rls

first = rls.start_errors("ppow2trail30e6-s2", 0.01, "-22.5")
print(rls.start_summary(first).round(3).to_string(index=False))

# %%
fig = rls.plot_start_errors(first, "-22.5")
figures.save(fig, "rl-start-errors");

# %%
# NBVAL_CHECK_OUTPUT
start = rls.start_table()
print(start.round(3).to_string(index=False))
print(start.groupby(start["controller"].str.split("-").str[0], sort=False)[
    ["test_below_paper", "facing_x_test_below_paper", "trained_aim_below_paper", "best_aim_below_paper"]].sum().to_string())
every_start = rla.load_test(chosen_only=False, experiment=rls.NAME)
print(every_start.pivot_table(index="controller", columns="aim_m", values="below_paper", aggfunc="sum",
                              sort=False).astype(int).to_string())

# %%
# NBVAL_CHECK_OUTPUT
s2 = every_start[(every_start["controller"] == "ppow2trail30e6-s2") & every_start["aim_m"].isin([0.01, 0.02])]
print(s2[["controller", "aim_m", "chosen", "trajectory", "cause", "max_err_x_m", "max_err_y_m", "mean_e_x_m",
          "below_paper"]].round(3).to_string(index=False))

# %% [markdown]
# * **The turn at the start is the best run's miss.** `ppow2trail30e6-s2` aimed 1 cm behind, on −22.5°:
#   facing +x its largest |e_y| is 0.063 m, 1.3 s in: for the first 1.5 s its heading stays within a few
#   degrees of +x (at first it even turns the other way) and reaches the path's only after about 2.5 s,
#   while the body runs on off the path (the figure). Facing along the path
#   it is 0.021 m over the first 6 s (0.037 m over the whole path), and its largest |e_x| is about the same
#   (0.065 against 0.073 m over the first 6 s). Over the
#   whole test it is then under both of the paper's maxima on all four paths at that aim (0.069 / 0.036,
#   0.057 / 0.048, 0.073 / 0.037 and 0.059 / 0.052 m against 0.093 / 0.040, 0.099 / 0.052, 0.076 / 0.056
#   and 0.079 / 0.056 m); facing +x only `ppow2trail30e6p-s0`, which reads its wave's phase, is, at 1 cm
#   (below).
# * **But the validation paths do not choose that aim.** From the turned start the validation paths tie 1 cm
#   and 2 cm for `-s2` (7 of 10 rollouts under both bars each), and the smaller mean excess takes 2 cm,
#   where the test has it under both on two paths (over in x on −22.5°, 0.091 m, and on the combined path,
#   0.080 m). The procedure of `rl-aim`, run whole from this start, meets the target with no policy.
# * **From either start, the same count of good runs: few.** At the aims chosen on the validation paths,
#   52 of the 208 test rollouts are under both maxima facing along the path, against 42 facing +x (36 of
#   the 52 policies are given another aim); at the best aim per policy chosen on the test itself, 76
#   against 63. Most of the gain is −22.5° (14 of 52 against 7 at the chosen aims); the combined path,
#   which starts along +x, stays the hardest: 3 of 52 at the chosen aims facing +x and 2 facing along the
#   path, and 12 of 312 at any aim from either start.
# * **What the paper's numbers may hold.** Its −22.5° maxima (0.076 / 0.056 m) leave room for a turn at the
#   start; the paper does not say whether its robot made one. Read either way, our policies reach its
#   maxima on all four paths only where the aim is picked on the test trajectories themselves.

# %% [markdown]
# ### Training twice as long
# The policies trained at 3 cm under eq. 6's rule had not finished learning at 10⁶ steps: their logged
# training reward was still rising (the figure), and the two seeds that end training highest,
# `ppow2trail30e6-s2` and `-s5`, are the two that track best at their chosen aims (3 and 2 test paths of
# four; no other seed more than 1). `ppow2trail30e6x2` is `ppow2trail30e6` trained for 2 × 10⁶ steps
# (`rlg.STEPS`), the learning rate falling to 3·10⁻⁵ at the same fraction of the run, 1.5 × 10⁶ steps; five
# seeds (the last two added, for a spread, after a first look at `-s0` and `-s1` on the test paths). Until
# 0.75 × 10⁶ steps each is its seed's 10⁶-step run, reward for reward (a test compares the curves). They go
# through `rl-aim` and `rl-start` as every other policy, so the tables of the last two subsections hold them
# too. (`ppofl`, far above, trained `ppof` three times as long; these are the policies that came closest.)

# %%
long_runs = (*(f"ppow2trail30e6-s{i}" for i in range(8)), *(f"ppow2trail30e6x2-s{i}" for i in range(5)))
fig = ra.plot_run_curves(long_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-longer");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(long_runs, err_lag, "ppow2trail30e6x2", aim, start):
    print(t.round(3).to_string(index=False))

# %% [markdown]
# * **Longer training brings every seed up to the best seeds at 10⁶ steps.** Over their last 10⁵ steps the
#   five reach a mean logged reward of −29.1 to −31.8, against −31.8 to −57.1 for the eight seeds trained
#   10⁶ steps (at 10⁶ steps, still at the higher learning rate, the longer runs are at −42.3 to −68.0).
# * **At the aim they trained with, they track better.** At 3 cm behind, facing +x, the five reach the end
#   of all 20 test rollouts and 8 are under both of the paper's maxima (one or two paths per seed: 0° three
#   times, +22.5° four, and the combined path once, `-s2` at 0.075 / 0.053 m against 0.079 / 0.056 m),
#   against 5 of 32 for `ppow2trail30e6` (31 reaching the end). The margin behind the aim stays (mean e_x
#   0.035–0.069 m per rollout). On −22.5° every seed is over in x (0.080–0.109 m against 0.076 m): the turn
#   onto the path at the start. On the combined path four of five are over in x (0.088–0.149 m).
# * **Setting the aim afterwards takes it back.** The validation paths tell four of the five to aim closer,
#   0–1 cm behind, where on the test they cross the point: at the chosen aims 12 of their 20 test rollouts
#   reach the end and 5 are under both, fewer than the 8 at their trained aim. Facing along the path it is
#   9 at the chosen aims against 11 at the trained aim.
# * **Not on all four.** At any aim of the grid, from either start, none of the five is under both maxima on
#   more than three paths. Twice the training makes the 3 cm policies more alike and better at their own aim,
#   but brings none of them to the issue's target; what stands in the way is the same as before: the turn at
#   the start of −22.5° facing +x, and the combined path.


# %% [markdown]
# ### The body's velocity in the state
# These policies keep their margin behind the aim only on average: their e_x swings a few centimetres about
# it (the figures above), and the largest swing is the x maximum. The paper's state gives the policy e_x but
# not how fast it changes, and a memoryless MLP sees one state at a time: de_x/dt is the reference's speed
# less the body's speed along the path. `ppow2trail30e6v` is `ppow2trail30e6` with the state of
# `SnakeTrackingEnv(speed_obs=True)`, 25 values: the centre of mass's mean velocity along and across the
# piece over one period of its wave (`st.speed_window_steps`: 31 control steps at ω = 0.2, 2.0 s), as
# in the layout `ppov` far below, where it was tried with our slower wave and eq. 6 alone. Four seeds.

# %%
v_runs = (*(f"ppow2trail30e6-s{i}" for i in range(8)), *(f"ppow2trail30e6v-s{i}" for i in range(4)))
fig = ra.plot_run_curves(v_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-velocity");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(v_runs, err_lag, "ppow2trail30e6v", aim, start):
    print(t.round(3).to_string(index=False))

# %% [markdown]
# * **With the velocity, half the seeds do not learn at all.** `-s0` and `-s3` never leave the plateau near
#   −190 where the episodes end by a pass after 50–130 steps (−189 and −171 over their last 10⁵ steps),
#   while each of the eight seeds of `ppow2trail30e6` is above −100 by 0.39–0.66 × 10⁶ steps. The other two
#   learn as those do (above −100 at 0.41 and 0.45 × 10⁶ steps; −48.3 and −53.4 at the end, in the range of
#   the eight, −31.8 to −57.1).
# * **None of the four is under both maxima on any path at its trained aim.** Facing +x, `-s0` and `-s3` end
#   7 of their 8 rollouts by a pass and lose the point on the eighth; `-s1` and `-s2` reach the end
#   everywhere, with a mean e_x of 0.041–0.078 m and x maxima of 0.081–0.123 m. At the aims chosen on the
#   validation paths it is 0 of 16 facing +x and 3 facing along the path; at any aim of the grid at most 2
#   paths for one policy.
# * So the rate of e_x is not what the paper's 23 values lack, at least not as a mean over one wave period
#   (four seeds: a statement about this variant, not a proof that no velocity could help).

# %% [markdown]
# ### Starting at any heading
# Facing +x, −22.5° is the test path on which the fewest policies are under both of the paper's maxima
# (of the 28 policies before the velocity variant, 1 at its chosen aim, 6 at any aim), and the x maxima
# of the 3 cm policies there mostly come in the first few seconds, while the robot turns onto the path.
# Each policy started every training episode facing +x, so its first turn was always through one of the
# seven training angles. `ppow2trail30e6h` is `ppow2trail30e6` started at a random heading: at every reset
# of training the robot at rest is turned about its centre of mass by a yaw drawn from U(−45°, 45°)
# (`SnakeTrackingEnv(start_turn_deg=45)`, training only), the range of the paths' own angles. It is judged
# as every other policy, facing +x (and, in `rl-start`, along the path). Four seeds. Its logged training
# reward is not the others': its episodes start turned.

# %%
h_runs = (*(f"ppow2trail30e6-s{i}" for i in range(8)), *(f"ppow2trail30e6h-s{i}" for i in range(4)))
fig = ra.plot_run_curves(h_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-heading");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(h_runs, err_lag, "ppow2trail30e6h", aim, start):
    print(t.round(3).to_string(index=False))

# %% [markdown]
# * Their logged training reward ends at −52.5 to −63.5 over the last 10⁵ steps, against −31.8 to −57.1:
#   lower, but their episodes start turned, so the two do not measure the same task.
# * **At the aim they trained with, no better than the policies that always started facing +x.** Facing +x
#   the four reach the end of all 16 test rollouts and 2 are under both maxima (0° for `-s1`, +22.5° for
#   `-s0`), against 5 of 32 for `ppow2trail30e6`. On −22.5° every seed is over in x, 0.100–0.132 m against
#   0.076 m (`ppow2trail30e6`: 0.067–0.123 m), and they keep a wider margin (mean e_x 0.052–0.086 m per
#   rollout, against 0.021–0.084 m).
# * At the aims chosen on the validation paths 5 of 16 are under both facing +x and 4 facing along the path;
#   at any aim of the grid, at most 2 paths for one policy facing +x and 3 facing along the path.
# * **Practice at turning from other headings does not make the turn tighter.** The one start that matters
#   for −22.5° (facing +x, 22.5° off the path) is now in the training distribution, and the x maximum there
#   is as large as before or larger. Like training twice as long and the velocity in the state, this moves
#   no policy to all four paths.

# %% [markdown]
# ### The wave's phase in the state
# Facing +x, the y maximum of `ppow2trail30e6-s2` aimed 1 cm behind on −22.5° comes in the first two seconds
# (step 21): the first undulation swings the heading away from the path before the offset γ has turned it.
# Eq. 5's wave runs on the clock, θ_i[k] = α_i sin(kω + Σβ) + γ, and the paper's state holds α, β and γ but not
# kω: one and the same state can come before a swing of the head to either side, and a policy that reads it
# cannot see the swing coming. `ppow2trail30e6p` is `ppow2trail30e6` with the state of
# `SnakeTrackingEnv(phase_obs=True)`, 25 values: the last two are sin kω and cos kω, the phase that the next
# step's command will carry (a test checks it against the command). Eight seeds. Decided before any of the
# first four had finished: the questions (is any seed under both maxima on all four test paths at the aim
# chosen on the validation paths, facing +x; and, seed by seed against `ppow2trail30e6`, the counts and the
# −22.5° maxima), and the 2 × 10⁶-step runs of the next subsection, whatever these would show. Seeds 4–7,
# paired with `ppow2trail30e6-s4..s7`, were fixed after seeds 0–3 had been judged, to see whether what they
# showed recurs, and trained before any of them was looked at. (The family report's tables hold the `rl-aim`
# and `rl-start` counts, as for the variants above.)

# %%
p_runs = (*(f"ppow2trail30e6-s{i}" for i in range(8)), *(f"ppow2trail30e6p-s{i}" for i in range(8)))
fig = ra.plot_run_curves(p_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-phase");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(p_runs, err_lag, "ppow2trail30e6p", aim, start):
    print(t.round(3).to_string(index=False))

# %%
fig = rlg.plot_offsets(("ppow2trail30e6-s2", "ppow2trail30e6p-s0", "ppow2trail30e6p-s3"), "-22.5")
figures.save(fig, "rl-lag-offsets-phase");

# %%
# NBVAL_CHECK_OUTPUT
print(rlg.piece_errors(("ppow2trail30e6-s2", "ppow2trail30e6p-s0", "ppow2trail30e6p-s3", "ppow2trail30e6p-s5"))
      .round(3).to_string(index=False))

# %% [markdown]
# * **Two of the eight seeds do not learn.** `-s1` and `-s2` stay on the plateau where the episodes end by a
#   pass (−184 and −214 over their last 10⁵ steps), as two of the four velocity seeds did; all four of seeds
#   4–7 learn. The six that learn end at −36.2 to −59.5, about the range of `ppow2trail30e6`'s eight (−31.8
#   to −57.1).
# * **Four of the six that learn turn onto −22.5° inside both maxima** at the aim they trained with, facing
#   +x: `-s0`, `-s3`, `-s4` and `-s5`, x 0.061–0.075 m and y 0.029–0.050 m against 0.076 / 0.056 m. Of the 21
#   other policies trained at 3 cm under eq. 6's rule (`ppow2trail30e6`, `x2`, `v`, `h`), none is; their
#   seed-mates `ppow2trail30e6-s0..s7` reach 0.084–0.123 m in x there, or end by a pass (`-s6`). `-s6` is over in x (0.127 m, 2.6 s
#   in: the turn at the start) and `-s7` in y (0.062 m, late on the path). The early swing is smaller in the
#   first two seeds only: over the first 40 steps their largest |e_y| is 0.021 and 0.011 m, against
#   0.026–0.045 m for `-s4..s7` and 0.029–0.053 m for `ppow2trail30e6-s0..s7` (the figure: `-s0` and `-s3`
#   with no early swing to the wrong side). So the phase helps the turn onto −22.5° in most seeds that learn,
#   not in every one, and not always by the early swing it was added for.
# * **At the trained aim** 10 of the 32 test rollouts are under both maxima (`-s0` 3, `-s3` 2, `-s4` 1, `-s5`
#   3, `-s6` 1, `-s7` 0), against 5 of 32 for `ppow2trail30e6-s0..s7`.
# * **The answer to the question asked: no, on eight seeds.** At the aims chosen on the validation paths,
#   facing +x, two seeds are under both on three paths: `-s0` (2 cm; over in x on the combined path by 3 mm,
#   0.082 against 0.079 m) and `-s5` (3 cm, its trained aim; over in y on 0°, 0.061 against 0.040 m); the
#   family has 12 of 32 (`ppow2trail30e6-s0..s7`: 8). Aimed 1 cm behind, `-s0` is under both on all four
#   paths (0.057 / 0.029, 0.074 / 0.046, 0.057 / 0.045 and 0.076 / 0.041 m), the first policy facing +x to be
#   so at any aim; but the validation paths tie 1 and 2 cm (4 of 10 rollouts under both bars each; at 1 cm
#   one ends by a pass) and the smaller mean excess takes 2 cm. Picked on the test, the aim would meet the
#   target; chosen without it, it does not; and it does not recur on seeds 4–7, none of which is under both
#   on more than three paths at any aim of the grid. What is left differs by seed: for `-s0` the combined
#   path, whose x maximum falls on the last piece, after the corner from −22.5° back to 0° (the table above);
#   for `-s5`, which is under both on the combined path, the y swing on 0°.

# %% [markdown]
# ### The phase, trained twice as long
# `ppow2trail30e6px2` is `ppow2trail30e6p` trained for 2 × 10⁶ steps, as `ppow2trail30e6x2` is
# `ppow2trail30e6` (the learning rate falling at 1.5 × 10⁶ steps; until 0.75 × 10⁶ steps each run is its
# seed's 10⁶-step run, which a test checks), the same four seeds; decided, with its seeds, before any
# `ppow2trail30e6p` run had finished.

# %%
px2_runs = (*(f"ppow2trail30e6x2-s{i}" for i in range(5)), *(f"ppow2trail30e6p-s{i}" for i in range(4)),
            *(f"ppow2trail30e6px2-s{i}" for i in range(4)))
fig = ra.plot_run_curves(px2_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-phase-longer");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(px2_runs, err_lag, "ppow2trail30e6px2", aim, start):
    print(t.round(3).to_string(index=False))

# %% [markdown]
# * **The seeds that did not learn in 10⁶ steps do not learn in 2 × 10⁶** (−184.8 and −205.9 over their
#   last 10⁵ steps). The other two end at −29.6 and −31.2, where the five `ppow2trail30e6x2` runs end
#   (−29.1 to −31.8).
# * **The turn onto −22.5° stays inside both maxima** at the trained aim (0.075 / 0.055 and 0.068 / 0.044 m
#   against 0.076 / 0.056 m), as it was for the same two seeds after 10⁶ steps: six of the eight phase
#   policies that learn, at either length, against none of the 21 trained at 3 cm under eq. 6's rule
#   without it.
# * **Elsewhere longer training makes them worse, in y.** They keep closer to the aim (mean e_x
#   0.013–0.056 m per rollout, against 0.039–0.052 m for `ppow2trail30e6p-s0`) with wider swings across the
#   path: y maxima of 0.057–0.067 m on 0°, +22.5° and the combined path, over the paper's 0.040, 0.052 and
#   0.056 m. At the trained aim 2 of their 16 rollouts are under both maxima (−22.5° each), against 5 for
#   `ppow2trail30e6p-s0..s3` and 8 of 20 for `ppow2trail30e6x2`; at the chosen aims 1 facing +x and none facing along
#   the path; at any aim of the grid, one path per policy at most.
# * So the phase in the state mostly does what it was added for — the turn onto −22.5° — in six of the eight
#   runs that learn, but a quarter of its 10⁶-step seeds never learn with it, and on the other paths the best
#   phase policies are those trained 10⁶ steps, three of four at their chosen aims. Eight seeds at 10⁶ steps
#   and four at 2 × 10⁶: a statement about these runs.


# %% [markdown]
# ### The next corner in the state
# At their chosen aims the best phase policies miss after a corner: `ppow2trail30e6p-s0`'s x maximum on the
# combined path falls on its last piece, after the turn from −22.5° back to 0°. The paper's state is all in the
# frame of the piece that holds the reference point, so a policy sees a corner only once the point has turned
# it, and then all at once: e_x, e_y and ϑ jump by the corner's angle. `ppow2trail30e6pc` is `ppow2trail30e6p`
# with the state of `SnakeTrackingEnv(corner_obs=True)`, 27 values: the last two are the turn at the end of the
# reference point's piece (rad; 0 on the last piece) and the point's distance to that end (m, capped at
# `st.CORNER_VIEW_M` = 0.5 m, 5 s ahead; a test walks both through the combined path's three corners). Four
# seeds, 10⁶ steps. Decided before any of them had finished: the questions (is any seed under both maxima on
# all four test paths at the aim chosen on the validation paths, facing +x; and, seed by seed against
# `ppow2trail30e6p-s0..s3`, the counts and the combined path's x maxima on its last two pieces), and no longer
# runs or further seeds from what these would show.

# %%
pc_runs = (*(f"ppow2trail30e6p-s{i}" for i in range(4)), *(f"ppow2trail30e6pc-s{i}" for i in range(4)))
fig = ra.plot_run_curves(pc_runs, data_dir=rlg.DATA, paper_median=False, by_family=True)
figures.save(fig, "rl-lag-curves-corner");

# %%
# NBVAL_CHECK_OUTPUT
for t in rls.family_report(pc_runs, err_lag, "ppow2trail30e6pc", aim, start):
    print(t.round(3).to_string(index=False))
print(rlg.piece_errors(("ppow2trail30e6p-s0", "ppow2trail30e6pc-s1", "ppow2trail30e6pc-s2"))
      .round(3).to_string(index=False))

# %% [markdown]
# * **Two of the four seeds do not learn.** `-s0` and `-s3` stay on the plateau where the episodes end by a
#   pass (−205 and −167 over their last 10⁵ steps); the other two end at −59.0 and −47.0, at the low end of
#   `ppow2trail30e6p`'s learning seeds (−36.2 to −59.5). Two more values in the state again leave half the
#   seeds on the plateau, as the velocity did and as the phase did for its first four.
# * **The two that learn track worse.** At their trained aim neither is under both maxima on any test path
#   (0 of 16, against 5 of 16 for `ppow2trail30e6p-s0..s3`). `-s1` reaches the end of all four paths a long
#   way behind the point (mean e_x 0.050–0.068 m) and is over on each: in y on 0°, +22.5° and the combined
#   path (0.053–0.098 m), in x on −22.5° and the combined path (0.098 and 0.105 m); `-s2` keeps closer (mean
#   e_x −0.005 to 0.025 m) and ends three paths by a pass.
# * **The corners are no better.** On the combined path `-s1`'s x maxima on its last two pieces are 0.072 and
#   0.102 m (`ppow2trail30e6p-s0`: 0.091 and 0.100 m), and its y maximum on the −22.5° piece is 0.089 m
#   against 0.031 m; `-s2` passes the point two steps into the −22.5° piece, just after the second corner,
#   which its state had shown coming.
# * **The answer to the question asked: no.** At the aims chosen on the validation paths no rollout of the 16
#   is under both maxima facing +x, nor facing along the path; at any aim of the grid one (`-s1`, 0–2 cm,
#   on one path). Shown the corner coming, these policies did not learn to use it in 10⁶ steps; four seeds,
#   a statement about these runs, not about what a state with the corner could do.

# %% [markdown]
# ### The seeds together: one mean action
# Seed to seed the same training misses on different paths: at their chosen aims `ppow2trail30e6`'s eight
# seeds are each under both maxima on 0 to 3 test paths, and not always the same ones. Averaging the outputs
# of independently trained models is the usual way to spend such a spread. Experiment `rl-ensemble`
# (`locolab.exp_rl_ensemble`) drives the robot with the plain mean of the deterministic actions of one
# training's seeds, every member reading the same state, and puts that controller through `rl-aim`'s whole
# procedure (validation paths at every aim, the choice, the test), facing +x and facing along the path.
# Decided before it ran, and committed with its code: the two ensembles, `ensw` (`ppow2trail30e6`, all eight
# seeds) and `ensp` (`ppow2trail30e6p`, the six of eight whose mean training reward over their last 10⁵ steps
# is above −100, read from the training curves alone); the question, whether either is under both maxima on
# all four test paths at the aim chosen on the validation paths. An ensemble of PPO policies is not the
# paper's PPO policy, so a yes would not have met the target as the paper sets it.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_ensemble as rle

print(rle.ensemble_table().to_string(index=False))
print(rle.errors().round(3).to_string(index=False))

# %% [markdown]
# Why, on the 0° path at the aim the members trained with (3 cm), simulated here: each member and the mean of
# them all.

# %%
# NBVAL_CHECK_OUTPUT
print(rle.speed_table("ensp").round(3).to_string(index=False))

# %% [markdown]
# * **The answer to the question asked: no, and by a wide margin.** Neither ensemble is under both maxima on
#   any test path at its chosen aim, from either start (0 of 16), where at their own chosen aims their
#   members are under both on 8 (facing +x) and 11 (along the path) of 32 (`ensw`'s eight) and on 12 and 11
#   of 24 (`ensp`'s six); at any aim of the grid an ensemble is under both on one path at most. The
#   validation paths already said so: at its chosen aims `ensw` is under both bars on 3 and 4 of 10
#   validation paths, `ensp` on none.
# * **The mean falls behind.** The ensembles reach the end of most paths but far behind the point: mean e_x
#   0.069–0.131 m on the paths they finish, x maxima 0.12–0.23 m against the paper's 0.076–0.099 m. On 0° at
#   3 cm every member of `ensp` holds the point's 0.10 m/s (`st.V_REF_M_S`; 0.100–0.102 m/s, `-s7` ending by
#   a pass), their mean only 0.095 m/s, and the gap grows the whole way: e_x is 0.137 m at the end, against
#   0.014–0.053 m for the five members that finish.
# * **What this says about the policies.** Each member holds the pace with a wave of its own: their mean
#   amplitudes after the start range over 0.50–0.74 rad, and the action is a *change* of the wave's
#   parameters, which are in the state. The mean of their changes pulls the wave toward none of theirs, and
#   (our reading, not tested further) off the states on which any of them learned how e_x answers to the
#   wave, so that no member's hold on the pace works any more. Seeds that each track are not views of one tracking law but different laws, and
#   averaging their actions does not average their tracking.

# %% [markdown]
# The other way to use many seeds is to keep one: choose the seed on the validation paths as well as the
# aim, by `rla.choose_aim`'s rule over every policy and aim at once (`rla.choose_policy`). Beside it, how a
# policy's validation rollouts under both bars at an aim go with its test paths under both maxima at that aim
# (`rla.validation_against_test`: 52 policies × 6 aims; choosing on the second would be tuning on the test).

# %%
# NBVAL_CHECK_OUTPUT
from scipy.stats import spearmanr

for exp in ("rl-aim", "rl-start"):
    m = rla.validation_against_test(experiment=exp)
    print(exp, "chosen:", rla.choose_policy(experiment=exp)[["controller", "aim_m", "under_bars",
                                                              "test_below_paper"]].to_dict())
    print(f"Spearman rho {spearmanr(m['under_bars'], m['test_below_paper']).statistic:.2f}")
    print(pd.crosstab(m["under_bars"], m["test_below_paper"]).to_string())

# %% [markdown]
# * **Chosen on the validation paths, the seed is no better than the aim.** Over every policy and aim,
#   the rule takes `ppow2trail30e6x2-s3` at 1 cm facing +x (8 of 10 validation rollouts under both bars)
#   and `ppow2trail30e6x2-s2` at 2 cm facing along the path (10 of 10); each is under both maxima on two
#   test paths.
# * **The validation paths rank the policies, but not at the top.** Their count goes with the test's
#   (Spearman ρ 0.62 facing +x, 0.72 along the path, over 312 pairs): of the pairs with no validation
#   rollout under both bars, 149 of 179 and 118 of 131 are under both on no test path. The two pairs under both on all four test paths, though
#   (`ppow2trail30e6p-s0` at 1 cm facing +x, `ppow2trail30e6-s2` at 1 cm facing along the path), have 4
#   and 7 validation rollouts under both bars, where 25 and 27 other pairs have as many or more. Ten paths
#   drawn as training draws them tell a policy that tracks from one that does not; they do not tell which
#   of the ones that track will be under all four of the paper's maxima.

# %% [markdown]
# ### Choosing on angles the training never saw
# The ten validation paths are drawn as training draws its paths, every piece at one of the seven training
# angles; the test has two unseen angles, ±22.5°, alone and inside the combined path, and that is where the
# chosen policies miss: of the test paths that the 15 best-ranked (policy, aim) pairs miss, 22 of 30 (facing
# +x) and 23 of 31 (along the path) are −22.5° or the combined one. Experiment `rl-unseen`
# (`locolab.exp_rl_unseen`) runs the same 52 policies at the same six aims on 30 new validation paths at
# angles drawn uniformly from [−45°, 45°] (never within 2.5° of a test angle; 15 straight, 15 of two or three
# pieces), facing +x and along the path, and applies the same rule to them; the test rollouts are `rl-aim`'s
# and `rl-start`'s, read only after the choice. Fixed, with its question, before any of its rollouts ran;
# but designed after seeing where the test misses fall, so a better-informed choice than `rl-aim`'s, not a
# blind one.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_unseen as rlu

print(rlu.unseen_table().round(2).to_string(index=False))
for s in rlu.STARTS:
    print(s, rlu.off_grid_gap(s).round(3).to_string(index=False), sep="\n")
print(rlu.turn_side().round(3).to_string(index=False))

# %% [markdown]
# * **The answer to the question asked: facing +x, yes; facing along the path, no.** Over all 52 policies
#   and six aims, the rule takes `ppow2trail30e6p-s0` at 1 cm facing +x: 19 of the 30 unseen paths under
#   both bars (13 of 15 straight, 6 of 15 that turn), the most of any pair. That pair is under both of the
#   paper's maxima on all four test paths: 0°: 0.057 / 0.029 m (paper 0.093 / 0.040), +22.5°: 0.074 / 0.046
#   (0.099 / 0.052), −22.5°: 0.057 / 0.045 (0.076 / 0.056), combined: 0.076 / 0.041 (0.079 / 0.056). Facing
#   along the path the rule takes `ppow2trail30e6x2-s4` at 2 cm (24 of 30), under both on two test paths
#   (it misses −22.5° by 1 cm in x, and the combined path).
# * **How much that says.** It is the first choice made without reading the test that lands on a pair under
#   all four maxima. Three things weaken it. It is the third way of choosing tried on these 52 policies (per
#   policy on the training angles, over all policies on them, now on unseen angles), and its design came after
#   seeing where the test's misses fall. The pair it takes was already known to be one of the two pairs under
#   all four (one of each start's 312, found above by choosing on the test). And it holds for one of the two readings of the start.
#   What it does show is that the unseen paths rank the pairs better than the training-angle paths do:
#   Spearman ρ is 0.72 against 0.62 facing +x, 0.75 against 0.72 along the path, and no pair with fewer
#   than half the unseen paths under both bars is under all four maxima.
# * **Per policy**, each at the aim the unseen paths choose for it, one policy is under all four maxima from
#   each start. In all, 46 and 54 of the 208 test paths are under both maxima, against 42 and 52 at the aims
#   the training-angle paths chose (where no policy is under all four).
# * **Unseen angles are harder for the policies that track.** Over all 312 pairs the share of rollouts under
#   both bars hardly moves between the training angles and the unseen ones (facing +x: straight 0.085 and
#   0.121, turns 0.122 and 0.101). The pairs that track lose much of theirs: those with at least half of the
#   training-angle paths under both (11 facing +x, 70 along the path) go from 0.56 to 0.41 on straight paths
#   and from 0.67 to 0.31 on paths that turn facing +x, from 0.67 to 0.57 and from 0.60 to 0.36 along the
#   path. Ten paths at the training angles overrate them, most of all on turns.
# * **Right and left.** Over all pairs the side of the first turn matters little: facing +x 10.3 % of the
#   rollouts that turn right first are under both bars against 11.8 % of those that turn left; along the path
#   22.4 % against 16.9 %. (The first 13 policies, looked at while the run went on, had shown a strong
#   asymmetry facing +x on the straight paths, 0–5 % turning right against 3–35 % turning left; `rl-mirror`
#   below was built on that. Over all 52 policies it is not there.)

# %% [markdown]
# ### The mirror image of a left turn
# The robot, its ground, its start and the training paths are all mirror-symmetric about the x axis; two
# things in the method are not. Eq. 5's wave starts at phase 0 every time, so its first swing takes the head
# the same way whichever way the path turns; and eq. 6's pass rule ends an episode on one side of the path
# only (e_x < 0 and e_y < 0). Started half a period later (phase π, `SnakeTrackingEnv(wave_phase_rad=)`)
# the wave commands, joint for joint, the mirror image of what the mirrored parameters (α, β, −γ) command.
# So a policy can drive a right turn as the mirror image of a left one: `exp_rl_mirror.mirrored` gives it
# the mirror image of the state (e_y, e_θ, θ, ϑ, γ and the extra values that have a side negated, the
# phase moved by π), negates its Δγ back, and starts the wave at π. Experiment `rl-mirror` runs `rl-aim`'s
# whole procedure (its 10 validation paths, the choice, the test) for the 52 policies with that rule: the
# mirrored policy on a path whose first turn is to the right (−22.5° among the test paths), the policy as
# it is on every other path (0°, +22.5° and the combined path, which turns left first, are `rl-aim`'s and
# `rl-start`'s own rollouts). The rule and its question (is a policy under both maxima on all four test paths at the aim
# chosen on the validation paths?) were fixed before any of its validation or test rollouts ran, but, like
# `rl-unseen`, after seeing that the misses fall on −22.5°; and before fixing them we estimated the rule's
# effect from `rl-aim`'s committed test rollouts, putting each policy's +22.5° result under −22.5°'s maxima,
# which showed one policy (`ppow2trail30e6-s2`) reaching all four at the aim rl-aim had chosen. So its one
# 4-of-4 below was foreseen from the test, and is no independent evidence. First, that the physics is
# mirror-symmetric, on a −30° path, simulated here: the mirrored policy on it beside the policy on +30°.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_mirror as rlm

c = rlm.symmetry_check("ppow2trail30e6p-s0", [(-30.0, 1.0)], 0.01)
print(f"steps {c['steps']} and {c['mirror_steps']}; centre of mass the mirror image to 1e-9 m: "
      f"{max(c['max_dx_m'], c['max_dy_m']) < 1e-9}; maxima (m) {tuple(round(x, 4) for x in c['max_err'])} "
      f"and {tuple(round(x, 4) for x in c['mirror_max_err'])}")

# %%
# NBVAL_CHECK_OUTPUT
print(rlm.mirror_table().round(2).to_string(index=False))
print(rlm.errors().round(3).to_string(index=False))

# %% [markdown]
# * **The answer to the question asked: one policy, facing +x; not the pair chosen over all of them.** Under
#   the mirror rule, at the aim the validation paths choose for it, `ppow2trail30e6-s2` (1 cm, facing +x) is
#   under both maxima on all four test paths. In `rl-aim` it was 3 of 4, missing −22.5° (0.073 / 0.063 m
#   against the paper's 0.076 / 0.056); mirrored, its −22.5° is its +22.5°, 0.061 / 0.044 m. From the path
#   start no policy is (at most 3 of 4). Over all 52 policies the rule takes `ppow2trail30e6x2-s4` at 3 cm
#   facing +x (1 of 4) and `ppow2trail30e6x2-s2` at 2 cm along the path (2 of 4).
# * **The mirror trades one path for its mirror image, and that is all.** Mirroring changes only the paths
#   that turn right first, and on −22.5° it drives a policy as on +22.5°, mirrored (the rollout still ends by
#   eq. 6's own rule, which is not mirrored, so the two can end differently), which is as often worse
#   as better: over the 312 pairs −22.5° goes from a miss to under both maxima 24 times and the other way 24
#   times facing +x (32 and 34 times along the path). In all, at the chosen aims, 45 of 208 test paths are
#   under both maxima facing +x (42 without the rule) and 51 along the path (52). Every policy under both on
#   three paths misses the combined path, which turns left first and is driven as in `rl-aim`.
# * **Reading.** The physics is mirror-symmetric to 1e-9 m (the check above), so a policy's left–right difference is its own:
#   something it learned from a wave that always starts the same way, not a property of the robot. Over all
#   policies the two sides are level (`rl-unseen` above), and so mirroring the right turns helps as many
#   policies as it harms. The one policy that it brings to all four, `ppow2trail30e6-s2`, is the one whose
#   single miss was −22.5° (as the estimate from the test said it would be).

# %% [markdown]
# ### A blind test of that choice: fresh seeds
# `rl-unseen`'s pass facing +x is qualified above because nothing in it was blind: the procedure came after
# the test's misses were seen, and the pair it took was known to pass. Experiment `rl-confirm`
# (`locolab.exp_rl_confirm`) asks the same question of policies nobody had seen: six fresh seeds (8–13) of
# the training the rule chose (`ppow2trail30e6p`; `rl-lag` trained seeds 0–7), trained exactly as `rl-lag`
# trains it, then `rl-unseen`'s procedure unchanged — each seed at the six aims on the same 30 unseen-angle
# paths, facing +x and along the path, and the four test trajectories at every aim, read only through the
# rule's choice. The seeds, the procedure and the question (is the pair the rule takes over the fresh seeds
# under both maxima on all four test paths facing +x?) were committed before any seed was trained. Below:
# the pair chosen over the fresh seeds and, for comparison (not blind), over the eight committed ones; then
# each fresh seed at its own unseen-chosen aim.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_confirm as rlc

print(rlc.confirm_table().round(2).to_string(index=False))
print(rlc.per_seed().round(3).to_string(index=False))

# %%
figures.save(rlc.plot_seeds(), "rl-confirm-seeds");

# %% [markdown]
# * **The answer to the question asked: no.** Facing +x the rule takes `ppow2trail30e6p-s11` at 3 cm over
#   the fresh seeds, with 11 of the 30 unseen paths under both bars (the committed `-s0` had 19), and it is
#   under both of the paper's maxima on one test path of four. No fresh seed is under all four at the aim its
#   unseen paths choose: together they are under both on 3 of 24 test paths facing +x and 3 of 24 along the
#   path (the pair chosen along the path, `-s11` at 4 cm, on two). One fresh seed of six does not learn
#   (`-s9`, mean training reward −164 over its last 10⁵ steps), as two of the eight committed seeds did not.
# * **What this says about `rl-unseen`'s pass.** Of the 14 seeds of this training, one (`-s0`) is under all
#   four maxima at its unseen-chosen aim facing +x, and it is also the one with by far the most unseen
#   paths under both bars (19; the next, committed `-s5`, 14; fresh, at most 11). The rule did what it is
#   for, taking the best seed it was shown; the pass rests on that one seed of the training, not on the
#   training or the procedure. A fresh draw of six seeds through the same training and the same rule does
#   not reach the target.

# %% [markdown]
# ## Beyond the paper: grounds the policies never saw
# The paper's closing section names "environments with variable friction coefficients" as future work,
# and its introduction argues that LOS guidance is "insufficient for snake-like robots moving in complex
# environments" while a learned policy adapts through experience. Both can be tried here without
# retraining: the three PPO policies trained with the paper's settings, and the LOS controller, run on the
# four test paths on grounds whose sliding friction along each segment (0.1) and across it (1.0) is
# multiplied by 0.5, 1 or 2, nine grounds in all (`python -m locolab regenerate rl-friction --workers 2`,
# about 3 minutes; `locolab.exp_rl_friction`). The evaluation is the error table's; each rollout that eq. 6 ends
# by a pass is also let go on past the reference point, as in the diagnosis above. Factors (1, 1) are the
# training ground, and those rows are the committed evaluation rollouts (a test checks it).

# %%
from locolab import exp_rl_friction as rf

one_ground = ("ppo-s0", "ppo-s1", "ppo-s2", "los")
fig = rf.plot(one_ground)

# %%
# NBVAL_CHECK_OUTPUT
fric = rf.friction_table()
cols = ["controller", "scale_along", "scale_across", "reached_end", "passed", "lost", "whole_reached_end",
        "below_paper", "whole_below_paper", "speed_m_s"]
print(fric[fric.controller.isin(one_ground)][cols].round(3).to_string(index=False))

# %% [markdown]
# The learned policies do not carry over to other grounds; the classical controller, less accurate on the
# training ground, gets to the end of the paths on more of them.
# - **More friction across the body** (factor 2): every PPO policy slows to 0.045–0.064 m/s (the reference
#   point moves at 0.10) and loses the reference point on every path and every ground with that factor,
#   36 rollouts of 36. Where the friction along the body is not raised too, LOS keeps 0.084–0.086 m/s and
#   reaches the end of all four paths, 0.38–0.43 m behind at worst.
# - **Less friction** (either factor 0.5, the other not raised): the PPO robots are faster (0.105–0.138
#   m/s), and they pass the reference point in 35 of 36 rollouts, which eq. 6 counts as a failure. Let go
#   on past it, they reach the end of every path on these grounds (one exception: `ppo-s2`, 2 of 4 with
#   both factors 0.5), with worst errors of 0.13–0.50 m against 0.10–0.15 m on the training ground. So
#   they still steer along the path but do not slow down to the reference point.
# - Let go on past the reference point, a PPO policy reaches the end of all four paths on 5 of the 9
#   grounds (each seed); LOS does on 7. Under eq. 6 as written, LOS does on 6, PPO on 1 or 2
#   (the training ground is not among them for any seed).
# - No controller is under the paper's maxima on more than one path of any ground; LOS, whose errors on the
#   training ground are the largest, is under them once, on 0° with the friction along the body halved.
#
# Raising both factors slows every controller (to 0.045–0.056 m/s), so the speed is not set by the
# friction ratio alone, as it would be for a massless snake with stiff joints (Coulomb forces that all
# scale together leave a quasi-static motion unchanged). Inertia and the servos' finite gain break that.
# How far the joints of the LOS-driven robot on 0° follow their command (SD of the measured joint angles
# over steps 60–150 against that of the commanded ones), on the training ground and with both factors doubled:

# %%
# NBVAL_CHECK_OUTPUT
print(rf.joint_swing().round(3).to_string(index=False))

# %% [markdown]
# With both factors doubled the joints swing 8 % less than commanded, against 2 % on the training ground.
#
# What the policies learned is a tracking behaviour for the ground they trained on. The errors in their
# state do not make them push as hard as LOS does when they fall behind (0.045–0.064 against 0.084–0.086
# m/s with the friction across doubled), nor hold back when they get ahead, on a ground where the same
# coefficients give another speed. Training on a range of grounds (domain randomisation) is the next step;
# the next section tries it.

# %% [markdown]
# ## Beyond the paper: PPO trained on random grounds
# `ppor-s0..s2` are `ppo-s0..s2` (the paper's settings, the same seeds, 10⁶ steps) trained with the
# ground drawn anew at every episode: both friction factors log-uniform in [0.5, 2]
# (`SnakeTrackingEnv(friction_range=(0.5, 2))`, `rl_training.VARIANTS`), so the training grounds span the
# nine above. The policy is not told the ground; it can only read it from its errors. They ran through
# the same evaluation: the test paths on the MJCF's ground (the error table) and the nine grounds.

# %%
# NBVAL_CHECK_OUTPUT
print(ra.variant_comparison(prefixes=("ppo", "ppor")).drop(columns="hours_per_1e6_steps").round(3)
      .to_string(index=False))
print(ra.seed_spread(prefix="ppor").round(3).to_string(index=False))
print(rf.summary().round(3).to_string(index=False))

# %%
fig = rf.plot(("ppor-s0", "ppor-s1", "ppor-s2", "los"))

# %% [markdown]
# Trained on random grounds, PPO becomes as robust as LOS, and as inaccurate.
# - On the nine grounds, 25–28 of the 36 rollouts of a randomised policy reach the end of their path under
#   eq. 6, against 6–10 for the paper's settings trained on one ground and 24 for LOS; all four paths on
#   3–7 of the nine grounds, against 1–2 and 6. The one-ground policies of the other layouts (`ppo4`,
#   `ppo4n`, `ppon`, also in the table) reach the end in 8–24 of 36 (18–26 let past the reference point);
#   the best of them, `ppo4n-s1`, matches LOS's 24 with a worst error on the MJCF's ground of 0.135 /
#   0.055 m, the best trade-off found here, on one seed of four.
# - With the friction across the body halved or unchanged only `ppor-s0` loses the reference point, on
#   the four paths of the ground (2, 0.5), where LOS loses it too. With it doubled the randomised policies
#   slow down as the others do, and lose it on 4, 7 and 11 of those 12 rollouts (seeds 0, 1, 2; LOS: 4,
#   the paper's settings on one ground: 12 each).
# - They seldom pass the reference point (4 of their 108 rollouts, all `ppor-s1`, against 35 of 36 for PPO
#   on one ground where the friction is lower): they keep further behind it. That costs accuracy. On the
#   MJCF's own ground their maximum errors are 0.165–0.219 m in x and 0.127–0.161 m in y (means over the
#   four test paths), against 0.071–0.120 and 0.048–0.063 for PPO trained there, and the
#   largest are about LOS's (0.19–0.28 against 0.19 m). They meet the paper's maxima on no test path.
# - Their mean training reward, −44.0 (SD 4.9 over seeds), is below the one-ground runs' −28.6. That is
#   not a like-for-like comparison: their episodes run on harder grounds too.
#
# So with this state (errors, heading and the serpenoid coefficients, no measure of the ground) PPO trades
# accuracy for robustness much as the classical controller does; it does not find a policy that is both.
# A state that lets the policy see how the body actually moves might; "a state that shows how the body
# moves", three sections on, tries one.

# %% [markdown]
# ## Beyond the paper: posts the policies never saw
# The paper's closing section proposes testing the method "under more complex conditions, such as ...
# scenarios involving obstacles", and its introduction argues that LOS is "insufficient for snake-like
# robots moving in complex environments" where a learned policy adapts. Experiment `rl-obstacles` puts
# fixed vertical posts on the ground (`planar_snake.with_posts`: radius 0.03 m, body-on-post friction 0.3;
# the ground contacts are unchanged). The posts stand at random in a corridor 0.4 m either side of each test
# path, from 0.5 m ahead of the start to 0.2 m past the end: 4, 8 and 16 per m² (about 5, 11 and 22 posts
# along a straight path), 10 seeded fields per density and path, the same fields for every controller.
# The controllers are the paper's settings (`ppo-s0..s2`), those trained on random grounds (`ppor-s0..s2`),
# the numpy update (`ppof-s0..s2`) and LOS. None of them saw a post in training, and none can sense one;
# the body meets the posts only through its errors. The last two rows, `ppoo-s0..s1`, are PPO trained
# among posts (below). The evaluation is the error table's (eq. 6 ends a rollout). Density 0 is the open
# ground, the error table's own rollouts. `touched`: rollouts in which the body touched a post.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_obstacles as ro
obst = ro.obstacles_table()
tables.save(obst, "rl-obstacles")
print(obst.round(3).to_string(index=False))

# %%
fig = ro.plot()
figures.save(fig, "rl-obstacles");

# %% [markdown]
# The posts slow every controller, and most failures are the robot falling 0.5 m behind the reference
# point (`lost`). With 16 posts per m² the mean speed drops from about 0.1 to 0.07–0.08 m/s (the fast
# seeds `ppo-s1` and `ppof-s1`, which pass the reference point, 0.09–0.10), and 7–15 of the 40 rollouts
# of each controller trained on the open ground reach the end. The body presses against a post on a
# quarter to a half of the steps.
# * LOS copes best with sparse posts: 38 and 32 of 40 reach the end at 4 and 8 per m². The paper's PPO
#   reaches 35 and 25 (`ppo-s0`) and 33 and 24 (`ppo-s2`). `ppo-s1` is the fast seed that passes the reference point on
#   the open ground, and it passes it among posts too (26 of 40 at 4 per m²).
# * With dense posts PPO and LOS are alike: 10–15 against 12 of 40.
# * Training on random grounds (`ppor`) does not carry over to posts. At 16 per m² it reaches the end no
#   more often than the paper's PPO (7–12 of 40 against 10–15), with larger y errors.
#
# So a tracker trained on the open ground is not more robust among posts than the classical one. A
# policy that never met an obstacle has nothing to adapt with.
#
# ### PPO trained among posts
# The next step, then: `ppoo-s0` and `ppoo-s1` are `ppof`'s settings (the numpy update, seeds 0 and 1,
# 10⁶ steps), trained with 8 posts per m² drawn anew around every training episode's path, by the same
# corridor rule (`SnakeTrackingEnv(obstacle_density=8)`; 13–14 min a run here, the posts' contacts make the
# physics about a third slower). Their state is still the paper's 23 values: they cannot see a post, only
# learn how the errors behave where posts are. Two seeds: a probe, not a spread.

# %%
fig = ro.plot_training()
figures.save(fig, "rl-obstacles-training");

# %%
# NBVAL_CHECK_OUTPUT
print("rollouts reaching the end, of 4 (open ground) or 40:")
print(obst.pivot(index="controller", columns="density_per_m2", values="reached_end")
      .loc[[*ro.CONTROLLERS, *ro.TRAINED]].to_string())

# %% [markdown]
# Trained among posts, PPO keeps going where the others stop. At 16 posts per m² `ppoo-s0` and `ppoo-s1`
# reach the end in 19 and 25 of 40 rollouts, against at most 15 for any policy trained on the open ground
# and 12 for LOS. At 8 per m² they reach it in 26 and 35 (the others at most 30, LOS 32), at 4 per m² in
# 37 and 40 (LOS 38). They rarely pass the reference point (0–3 of 40).
# They pay for it on the open ground. Both reach the end of all four test paths, but with larger maximum
# y errors (medians 0.091 and 0.145 m against 0.053–0.084 m for `ppof-s0..s2`), and their training reward
# stays lower (the curves above): a post costs reward that no policy can win back. Like training on random
# grounds, training among posts buys robustness with accuracy. This is two seeds with a state that cannot
# see a post. Whether post positions or contacts in the state would give both is the next question.

# %% [markdown]
# ## Beyond the paper: inclined ground
# The paper's closing section also names "uneven terrain". On a MuJoCo heightfield the capsule's contact
# frame does not follow the segment's axis: its first tangent stays put while the capsule turns (a test
# shows it). That would lose the anisotropic friction that propels this snake, so the terrain would test a
# robot without scales. What can be simulated
# faithfully is the simplest uneven ground, an incline. Experiment `rl-slopes` tilts the ground
# (`SnakeTrackingEnv.set_slope`: gravity turned in the ground's frame, which for a robot on one plane is
# the same dynamics as tilting the plane; a test checks that a straight body slides down a 20° slope along
# its axis at Coulomb's rate, μ = 0.1, and that a bent one holds on a 20° side slope, μ = 1.0). The ground
# rises toward +x, the 0° path's direction, by −10, −5, −2.5, 0, 2.5, 5 or 10° (uphill when positive), and
# toward +y, to the robot's left, by 0, 5 or 10°: 21 grounds. The controllers are the paper's settings (`ppo-s0..s2`),
# random grounds (`ppor-s0..s2`), the numpy update (`ppof-s0..s2`) and LOS. All of them trained or were
# tuned on the flat ground. The evaluation is the friction experiment's: eq. 6's rule, and
# each passed rollout again let go on past the reference point. The flat rows are the error table's own
# rollouts (a test checks it). Rollouts reaching the end of the path, over each kind's seeds (eq. 6 | let past):

# %%
from locolab import exp_rl_slopes as rsl
fig = rsl.plot()
figures.save(fig, "rl-slopes");

# %%
# NBVAL_CHECK_OUTPUT
tables.save(rsl.slopes_table(), "rl-slopes")
print(rsl.summary().to_string(index=False))
print("\nmean speed of the centre of mass (m/s; the reference point moves at 0.10):")
print(rsl.by_kind().pivot_table(index=["kind", "rise_y_deg"], columns="rise_x_deg", values="speed_m_s",
                                sort=False).round(3).to_string())

# %% [markdown]
# A few degrees of slope change the robot's speed more than any policy corrects, and eq. 6's timed
# reference point turns that into failures in both directions:
# * **Uphill** the robot slows: at +5° to 0.06–0.09 m/s. At +10° every controller nearly stalls
#   (0.015–0.05 m/s) and no rollout of 120 reaches the end. The friction along the body is 0.1, so beyond
#   5.7° a straight body would slide back down its axis. A gentle +2.5° helps PPO: all 12 of its
#   rollouts reach the end there, against 6 of 12 on the flat. The slope holds back the fast seeds
#   that pass the reference point on the flat ground.
# * **Downhill** it speeds up: 0.11–0.13 m/s at −2.5°, and 0.2–0.3 m/s at −10°. Eq. 6 then ends most
#   rollouts by a pass. Let go on past the reference point, they still reach the end of 39 of 40 paths at
#   −2.5° without a side slope and, at −5°, of half or more over all of them (23 of 40; from none to all four per
#   policy; LOS all four): they steer but do not brake.
#   Nothing in the paper's state gives a policy its speed, and LOS's speed law (the phase shift β) cannot slow
#   the wave enough.
# * **Side slopes** cost PPO trained on random friction (`ppor`) everything: at 10° none of its 84
#   rollouts reaches the end, against 6–11 of 28 per seed for the paper's settings and the numpy update and 13 for LOS.
#   Its random grounds changed how the ground grips along and across the body, never which way the world
#   pulls. A side slope is a constant sideways pull that no friction draw produces.
# * Over the 21 grounds LOS reaches the end most often: 40 of 84, against 22–30 (`ppo`), 20–33 (`ppof`)
#   and 15–23 (`ppor`). No rollout on any slope, the flat one included, is under the paper's maxima.
#
# This is the friction experiment's lesson again. A policy trained on one ground learns that ground's speed, and the
# timed reference point makes speed the first thing a new ground changes. The slope is a disturbance the
# policy cannot observe. Training on random slopes is the obvious next step.
#
# ### PPO trained on inclines
# `ppos-s0..s2` are `ppof`'s settings (the numpy update, seeds 0-2, 10⁶ steps), trained with the ground
# drawn anew at every episode: its rise toward x uniform in ±5° and toward y in ±10°
# (`SnakeTrackingEnv(slope_range=(5, 10))`). Their state is still the paper's 23 values, so they meet the
# slope only through their errors. The first rows repeat the summary above.

# %%
fig = rsl.plot_training()
figures.save(fig, "rl-slopes-training");

# %%
# NBVAL_CHECK_OUTPUT
print(rsl.summary().to_string(index=False))
flat = rsl.load().query("rise_x_deg == 0 and rise_y_deg == 0")
print("\nflat ground, maximum errors (m):")
print(flat.pivot(index="controller", columns="trajectory", values=["max_err_x_m", "max_err_y_m"])
      .loc[["ppof-s0", "ppof-s1", "ppof-s2", *rsl.TRAINED]].round(3).to_string())

# %% [markdown]
# Trained on inclines, PPO keeps its speed where the others lose it. `ppos-s0..s2` reach the end in 71, 46
# and 47 of the 84 rollouts. Every policy trained on the flat ground reaches at most 33, and LOS 40.
# * `ppos-s0` holds 0.09–0.10 m/s from −5° to +5° on side slopes up to 5°. It also reaches the end on
#   grounds steeper than any it trained on: 4 of 12 at +10° and 9 of 12 at −10°.
# * `ppos-s1` runs faster (0.10–0.12 m/s), and eq. 6 ends 24 of its 36 downhill rollouts early (16 by
#   losing the reference point, 8 by passing it). It reaches the end of all four paths on every ground from
#   0 to +2.5°. `ppos-s2` slows uphill (0.07–0.08 m/s at +5°) and reaches the end of all four paths from
#   −2.5° to +2.5° on side slopes up to 5°.
# * On the 10° side slope they reach 21, 15 and 12 of 28; the flat-trained policies 0–11, LOS 13.
#
# The price is the price paid for every robustness we trained for. On the flat ground all three reach the
# end of all four test paths, but with maximum errors of 0.09–0.36 m in x and 0.09–0.18 m in y, against
# 0.06–0.16 and 0.04–0.09 m for `ppof-s0..s2`. Their training reward ends far lower (−25, −47 and −48
# against −6, −12 and −5 for `ppof-s0..s2`, the curves above): a slope costs reward that no policy can win
# back. Like training on random grounds (`ppor`) and among posts (`ppoo`), training on inclines buys the
# robot a wider range of ground and costs it the accuracy the paper's error table measures. The three seeds
# span 46 to 71 rollouts: the direction is clear (each beats every flat-trained policy and LOS), its size
# is not.

# %% [markdown]
# ## Beyond the paper: a state that shows how the body moves
# The paper's state holds the errors, the heading and the serpenoid's own coefficients: nothing tells the
# policy how fast the ground lets the body go, except how its errors drift. `ppovr-s0..s2` are
# `ppor-s0..s2` (random grounds, the paper's settings, the same seeds, 10⁶ steps) with two more state
# values, 25 in all: the centre of mass's mean velocity over the last wave period (63 control steps,
# 4.03 s, so that the undulation averages out), along the current piece and across it
# (`SnakeTrackingEnv(speed_obs=True)`, `SnakeTrackingEnv.velocity`). It needs nothing the paper's state
# does not already use: the position of the centre of mass, over time. `ppov-s0..s2` are the same state
# trained on the MJCF's ground alone, as `ppo-s0..s2` were. Both went through the same evaluation as every
# policy above: the test paths on the MJCF's ground (the error table) and the nine grounds.

# %%
# NBVAL_CHECK_OUTPUT
speed_runs = ("ppo", "ppor", "ppovr", "ppov")
cmp_speed = ra.variant_comparison(prefixes=speed_runs)
print(cmp_speed.drop(columns="hours_per_1e6_steps").round(3).to_string(index=False))
print(cmp_speed.groupby("layout", sort=False)[["mean_reward", "mean_max_err_x_m", "mean_max_err_y_m",
                                               "rollouts_completed"]].mean().round(3).to_string())
for prefix in ("ppovr", "ppov"):
    print(ra.seed_spread(prefix=prefix).round(3).to_string(index=False))
summ = rf.summary()
print(summ[summ.controller.str.split("-").str[0].isin(speed_runs + ("los",))].round(3).to_string(index=False))

# %%
fig = rf.plot(("ppovr-s0", "ppovr-s1", "ppovr-s2", "los", "ppov-s0", "ppov-s1", "ppov-s2"))

# %% [markdown]
# Seeing its own speed, PPO trained on random grounds is the most robust controller here, and it loses
# less accuracy than `ppor` did.
# - On the nine grounds 29–34 of the 36 rollouts of `ppovr` reach the end of their path under eq. 6,
#   against 25–28 for `ppor` and 24 for LOS. Let go on past the reference point, `ppovr-s0` and `ppovr-s1`
#   reach the end of all 36.
# - The gain is where the ground holds the body back. With the friction across the body doubled, 31 of
#   their 36 rollouts reach the end, at 0.087 m/s on average; `ppor` managed 14 of 36 at 0.072 m/s (the
#   reference point moves at 0.10 m/s).
# - On the MJCF's ground their mean maximum errors over the four test paths are 0.080–0.144 m in x and
#   0.071–0.120 m in y. That is better than `ppor` (0.165–0.219 and 0.127–0.161) but not as good as PPO
#   trained on that ground alone (0.071–0.120 and 0.048–0.063).
# - `ppov`, the same state on the MJCF's ground alone, has the best training reward of the four layouts
#   of this section: −24.7 (SD 3.8 over seeds), against −28.6 for `ppo-s0..s2` and the paper's −18.1. Every seed
#   reaches the end of all four test paths (`ppo-s0..s2`: 1–3 of 4). Its maximum errors are not smaller,
#   though: 0.099–0.157 m in x and 0.063–0.085 m in y. On the other grounds it does little better than the
#   paper's state (12–18 of 36 against 6–10), and it loses the reference point in all 36 rollouts with the
#   friction across doubled. Our reading: on one ground the speed follows from the gait's coefficients,
#   which the state already holds, so it tells the policy little; it carries news only where the ground
#   varies.
# - No run with this state is under the paper's maxima on the MJCF's ground, on any test path
#   (`ppov-s2` is under them on 2 of the 32 rollouts on other grounds).
#
# So a measure of how the body moves is what let PPO adapt to the ground, the ability the paper's
# introduction claims for learning over LOS. It does not close the accuracy gap to the paper's numbers:
# that gap stays a matter of the interface (the pass rule and where the errors are measured from, below).

# %% [markdown]
# ## Beyond the paper: snakes of other numbers of joints
# The paper's closing section: "examining its performance on robots with different numbers of joints and
# constraints could be an important research topic". A modular robot grows by modules, so ours are the
# paper's module repeated behind the same head (`locolab.planar_snake`: each segment the committed model's
# last one, a 0.1 m capsule of 0.1 kg with the same joint, servo and ground contact; a test checks every
# module): 4, 6 and 12 joints, 0.5–1.3 m long. Nothing else changes — eq. 5 for n joints, the same
# per-joint bounds and increments, the same reward, training trajectories and hyperparameters, 10⁶ steps,
# seeds 0–2 — except that the state and action grow with the robot (2n + 7 and 2n + 1 values). The runs
# use PPO's update in numpy, so the paper's 8 joints are the `ppof-s0..s2` runs above, trained the same
# way (`python -m locolab regenerate rl-joints`, ~10–15 min per run; `locolab.exp_rl_joints`). LOS runs
# each robot with the gains tuned on 8 joints, untouched.
#
# Before any learning: how fast does each robot crawl under the reset serpenoid (α = 0.4, β = 0.9 rad on
# every joint, no action), against the reference point's 0.1 m/s? (Simulated anew; m/s.)

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_rl_joints as rj

print({n: round(rj.open_loop_speed(n), 3) for n in (4, 6, 8, 12)})

# %% [markdown]
# And the fastest uniform wave (the same α and β on every joint) on a grid over α ∈ [0.2, 1.0] and
# β ∈ [0.3, 1.2] rad for the 4-joint robot (`rj.fastest_wave`; 90 simulations):

# %%
# NBVAL_CHECK_OUTPUT
print({k: round(v, 3) for k, v in rj.fastest_wave(4).items()})

# %% [markdown]
# The test rollouts of every run (3 per size) and of LOS, on the four test paths, and the training reward
# (`rj.summary`, table `rl-joints`): `reached_end` of `rollouts` reach the end of their path, `below_paper`
# of them have both maximum errors under the paper's, `best_run_below` is the most paths under the paper's
# for one run (the target for the paper's robot is 4).

# %%
# NBVAL_CHECK_OUTPUT
joints = rj.summary()
tables.save(joints, "rl-joints")
print(joints.round(3).to_string(index=False))
print(rj.rollouts().round(3).to_string(index=False))

# %%
fig = rj.plot()
figures.save(fig, "rl-joints")

# %% [markdown]
# Fig 4 for every size: seed 0's body every 20 control steps on the 0° path (8 joints: `ppof-s0`, the
# same update), drawn from the logged poses, the reference point's path dashed (`rj.plot_bodies`).

# %%
fig = rj.plot_bodies("0")
figures.save(fig, "rl-joints-bodies");

# %% [markdown]
# What the number of joints does, with everything else the paper's:
# - **4 joints cannot keep up.** Under the reset wave the 0.5 m robot crawls at 0.04 m/s, and no uniform
#   wave on the grid gets it past 0.076 m/s; the reference point moves at 0.10. Every rollout of every
#   seed loses the reference point (e_d reaches 0.5 m) after 190–274 steps. PPO did learn something: its
#   robots go 0.062–0.074 m/s, close to that best uniform wave and almost twice what LOS gets out of the
#   same body (0.035–0.044 m/s, lost after 105–128 steps). The training reward never leaves −100 or so:
#   the task, not the learner, is out of reach.
# - **6 joints learn as well as 8.** Mean training reward −20.2 (SD 1.4 over seeds) against −25.9 (SD 5.3)
#   for the paper's 8 joints; 11 of 12 test rollouts reach the end of their path (8 joints: 8 of 12, the
#   rest passing the reference point). The maximum errors are somewhat larger: 0.143 / 0.074 m (x / y,
#   mean over the rollouts) against 0.099 / 0.059 m.
# - **12 joints learn more slowly.** Mean training reward −41.0 (SD 4.1), its last logged value −13.6
#   against −7.9 for 8 joints: with 25 actions the same 10⁶ steps buy less. 11 of 12 rollouts reach the
#   end, with the largest PPO errors of the sizes whose rollouts reach the end, 0.183 / 0.087 m. A run also costs more: 15 min on this machine,
#   against 9–10 for 4 and 6 joints.
# - **LOS gains from a longer body on a straight path**: on 12 joints it tracks 0° with 0.079 / 0.021 m,
#   under the paper's PPO maxima there, the only rollout of this section that is. On the turns its
#   errors grow with the body (combined path: 0.234, 0.184 and 0.388 m in x for 6, 8 and 12 joints).
# - No PPO run of any size is under the paper's maxima on any test path.
#
# So the method carries over to other modular snakes, within limits the physics sets: the body needs
# enough joints for the serpenoid to travel at the reference's speed at all (more than 4 here), and each
# pair of joints added makes the policy's problem bigger for the same training budget. The paper's 8
# joints sit in the middle of that range; 6 do as well on every count but the errors.

# %% [markdown]
# ## Beyond the paper: a central pattern generator between the policy and the joints
# The paper's closing section: "future work will focus on integrating CPG-based controllers to enhance
# locomotion/trajectory tracking and conducting a rigorous comparative study against these classical
# control paradigms". In eq. 5 the policy's parameters are the wave itself: a change of β moves every
# joint's phase at once, by the change of the cumulative sum (up to 8 × 0.05 rad per step at the head).
# Experiment `rl-cpg` puts a CPG between them (`locolab.cpg.SerpenoidCPG`, after Ijspeert et al. 2007):
# one phase oscillator per joint, each pulled toward its tail-side neighbour's phase plus β_i (the first
# toward a clock running at ω), and critically damped amplitudes and offset pulled toward α_i and γ.
# Its fixed point is eq. 5 exactly, so under a constant action the robot moves exactly as under eq. 5
# (a test checks qpos for qpos); when the parameters change, the phases run on continuously and
# the wave settles to the new one within a few steps. The CPG's output at step k is held over that step,
# as eq. 5's is (`SnakeTrackingEnv(drive="cpg")`). State and action stay the paper's. Compared, each on
# the four test paths under both drives:
# * the committed policies trained on eq. 5 (`ppo-s0..s2`, the paper's settings; `ppof-s0..s2`, the
#   numpy update) and LOS, the classical paradigm;
# * new: `ppoc-s0..s2`, `ppof`'s settings and seeds trained through the CPG (10⁶ steps), with the paper's
#   state, whose first 17 values are then the CPG's targets; and `ppocs-s0..s2`, the same with the wave
#   the joints actually receive in those 17 values (the CPG's amplitudes, phase differences and offset,
#   `SnakeTrackingEnv(cpg_obs=True)`).
#
# Beside how each rollout ends and its errors, two measures of the locomotion itself: how fast the commanded
# joint angles change (RMS and largest rate over joints and steps, rad/s; the reset wave alone: 0.44 rad/s
# RMS) and the servos' mechanical power, Σ|τ q̇| (W), as a cost of transport P / (m g v).
# The CPG's constants (`cpg`; 1/s), then the joint behind the head's commands under the two drives, for
# LOS and for `ppoc-s0` on the combined path's first 12 s. Eq. 5's step near 11.5 s is LOS moving every β
# at once at the second corner, where the path turns by 45°:

# %%
# NBVAL_CHECK_OUTPUT
from locolab import cpg, exp_rl_cpg as rcp
print({"W_phase": cpg.W_PHASE_1_S, "A_amplitude": cpg.A_AMP_1_S, "substeps": cpg.SUBSTEPS})

# %%
fig = rcp.plot_commands(("los", "ppoc-s0"), "combined")
figures.save(fig, "rl-cpg-commands");

# %% [markdown]
# Training through the CPG beside the same settings on eq. 5:

# %%
fig = rcp.plot_training()
figures.save(fig, "rl-cpg-training");

# %% [markdown]
# Per kind of controller and drive, its seeds together (`rcp.by_kind`; table `rl-cpg` per run): rollouts
# reaching the end under eq. 6 and let past the reference point, those under the paper's maxima, the
# mean over runs of the worst x and y errors (m), speed (m/s), RMS command rate (rad/s) and cost of
# transport; then every run's maximum errors on each path.

# %%
# NBVAL_CHECK_OUTPUT
tables.save(rcp.cpg_table(), "rl-cpg")
print(rcp.by_kind().round(3).to_string(index=False))
err = rcp.errors()
print(err.pivot_table(index=["controller", "drive"], columns="trajectory", values=["max_err_x_m", "max_err_y_m"],
                      sort=False).round(3).to_string())

# %% [markdown]
# What the CPG changes, on these four paths:
# * **For the classical controller it is a pure gain.** LOS reaches the end of all four paths under both
#   drives, at the same speed and power. Its commands become much smoother: the RMS second difference
#   falls from 1.05 to 0.73 rad/s² (the steady wave alone: 0.69), and the largest from 36 to 4.8 rad/s². The
#   36 is eq. 5's phase jump at the combined path's second corner, where LOS's speed law moves every β at once.
#   The errors grow a little (worst 0.22 / 0.18 m against 0.19 / 0.16 m), because the CPG lags the
#   parameters by a few steps.
# * **Policies trained on eq. 5 do not carry over.** Through the CPG the same actions make `ppo` and
#   `ppof` faster (0.12–0.13 m/s, against 0.10 under eq. 5 and the reference's 0.10). Eq. 6 then ends most
#   of their rollouts by a pass: 5 and 3 of 12 reach the end, against 6 and 8 under eq. 5. Their commands are
#   no smoother on average (2.5 against 2.0 rad/s² RMS), though the largest jumps roughly halve (9–18
#   against 11–30 rad/s² per run). A policy learns the dynamics of its own interface, and the CPG is a different one.
# * **PPO trained through the CPG (`ppoc`) is the most reliable PPO here, and the least accurate.** All 12
#   of its rollouts reach the end under either drive. That is every rollout, against 6 for `ppo` and 8 for
#   `ppof`, and as many as LOS. Its commands are among the smoothest of any PPO (1.41–1.51 rad/s² RMS through the
#   CPG, largest 10–14; `ppocs`, below, is as smooth). But it keeps behind the reference point: 0.094 m/s, worst x errors 0.26–0.37 m,
#   against 0.13–0.16 m for `ppof`. Its training reward ends lower too (−12, −13, −12 against −6, −12 and −5
#   for `ppof`). Eq. 6 charges −100 for a pass and only the squared error for lagging, and with a lagging
#   interface the policy buys safety from passes with distance.
# * **Showing the policy the CPG's own state (`ppocs`) changes nothing in kind.** All 12 rollouts reach the
#   end again, at 0.095 m/s, with worst x errors of 0.20–0.27 m through the CPG and y errors up to 0.20 m.
#   The training reward ends at −8, −14 and −9. With the wave its joints receive in its state the policy
#   still keeps behind, so the lag is not a state the policy could not see. It is the policy's answer to
#   eq. 6 when its interface responds late.
# * **Energy.** Every PPO policy spends 2–4 times LOS's mechanical power per metre (cost of transport
#   0.43–0.80 per run against 0.20; the table above). Its waves bend the body more: on the 0° path the mean β of `ppo-s0..s2`
#   and `ppof-s0` is 1.0–1.2 rad against LOS's 0.82, with amplitudes of 0.41–0.64 against 0.40 rad. Eq. 6 has no term for
#   effort, and the CPG does not add one.
#
# So the CPG keeps its promise where the paper's future work puts it, as the drive of a classical
# controller: the same tracking with smooth commands, for free. For the learned controller it is no
# shortcut to the paper's error table. No rollout of any controller, under either drive, is under the
# paper's maxima. Trained through it, PPO becomes more reliable and slower, which is eq. 6's trade once
# more. The paper's "rigorous comparative study" would need a reward that also charges the lag, or a
# reference that waits for the robot. Both are changes to the task, not to the drive (the section on a reward
# that charges the error, above, tries the first).

# %% [markdown]
# ## What differs from the paper, and why
# - **Simulator and robot**: MuJoCo instead of Webots; segment length, radius, servo gains and friction
#   are ours (the paper gives only the masses and the 64 ms step). Anisotropic friction is what makes a
#   wheelless snake move forward under lateral undulation; its values set the speed (≈0.1 m/s here).
# - **Interface details the paper leaves open** — ω, the parameter bounds and increments, the
#   reference speed, the look-ahead and the lead — are stated above; different values change the numbers.
#   ω most of all: with the wave twice as fast (`rl-lag`'s `ppow2` and `ppow2along30` runs) every PPO test
#   rollout reaches the end of its path.
# - **Tracked point**: centre of mass rather than the head (see the set-up); the head's path is drawn.
# - **Why our x errors stay above the paper's**: eq. 6 ends an episode with −100 as soon as the robot is
#   ahead of *and* left of the reference (e_x < 0 and e_y < 0). The learned policy therefore keeps the
#   reference a few centimetres ahead (on 0° e_x stays positive, Fig 6a) rather than on top of it; the maximum
#   x error is this margin (its mean is printed under the error table) plus its swing with every undulation cycle.
#   The paper does not say where its errors are measured from; ours are from the moving reference point.
#   The policies that keep a smaller margin pay for it: all but one of the PPO test rollouts that fail are
#   ended by this rule, a few millimetres to 12 cm from the reference point (the table of how the rollouts
#   end). Letting them go on brings four of 28 under the paper's maxima (the whole-path diagnosis
#   above), so the rule does not hide better tracking. Charging the error more in training (`rl-lag`,
#   above) removes the margin and brings the x maxima under the paper's, but the policies then keep to the
#   side of the point where the rule cannot end an episode, and their y maxima grow above the paper's.
#   Trained under a pass rule for either side, they keep to neither side but keep their margin, and one
#   rollout of 24 (`ppoalong30-s2` on −22.5°) is under both maxima; in y the centre of mass's sway with the
#   undulation alone is 3 cm (`ppo-s0`) to 7 cm, against the paper's maxima of 4–5.6 cm. With the same
#   training and the wave twice as fast (`ppow2along30`), three rollouts of 12 are under both (on 0° and
#   +22.5°) and every rollout reaches the end; no run is under both on all four paths. Trained on paths that
#   turn as well (`ppow2turns30`, `ppow3turns30`), the combined path's y maxima come under the paper's and
#   its x maxima down to 0.093–0.100 m; the margin stays. Trained with no pass at all (`ppow2free30`), the
#   margin goes: let go on past the point, one run of six (`ppow2free30-s2`) is under both maxima on all
#   four paths, but under eq. 6's rule its rollouts end by a pass within seconds. So the issue's target is met
#   only in that sense: by one seed of six, and not under the rule that ends a rollout at a pass. Aiming 3 cm
#   or 1 cm behind the point (`ppow2trail30`, `ppow2trail30e6`, `ppow2trail10e6`) does not meet it under the
#   rule either: the start's surge and the corners still cross the point, or, trained under the rule, the
#   margin comes back on top of the aim; none of those fourteen runs is under both maxima on more than one path.
#   Setting the aim again after training, chosen on validation paths (`rl-aim`), does better: 42 of 208 test
#   rollouts are under both (34 at the trained aims), and `ppow2trail30e6-s2` aimed 1 cm behind on three of
#   the four paths (over in y on −22.5°: 0.063 against 0.056 m, while it turns onto the path). Trained twice as long (`ppow2trail30e6x2`, five seeds),
#   the 3 cm policies reach the end of every test path at their own aim and 8 of 20 rollouts are under both
#   (5 of 32 after 10⁶ steps), but none on more than three paths at any aim. With the body's velocity in
#   the state (`ppow2trail30e6v`) two of four seeds do not learn at all, and started at random headings in
#   training (`ppow2trail30e6h`) the turn onto −22.5° is no tighter; neither brings a policy past two paths
#   facing +x. With the wave's phase in the state (`ppow2trail30e6p`, eight seeds: the paper's state does not
#   say where in its period eq. 5's wave is) four of the six seeds that learn turn onto −22.5° inside both
#   maxima, and `ppow2trail30e6p-s0` and `-s5` are under both on three paths at their chosen aims, `-s0` on
#   all four aimed 1 cm behind, an aim the validation paths tie with the 2 cm they choose; but two of its
#   eight seeds never learn, and trained twice as long (`ppow2trail30e6px2`) the learning seeds swing wider
#   in y. With the next corner in the state as well (`ppow2trail30e6pc`) two of four seeds never learn and
#   the other two are under both on no test path at their trained aims. Nor do the seeds together help:
#   the mean action of a training's learning seeds (`rl-ensemble`) falls behind the point and is under both
#   on no test path, and choosing the seed as well as the aim on the validation paths takes a policy under
#   both on two. Chosen instead on 30 validation paths at angles the training never saw (`rl-unseen`), the
#   policy and aim over all 52 is `ppow2trail30e6p-s0` at 1 cm, under both maxima on all four test paths
#   facing +x: the target, met by a PPO policy and aim chosen without reading the test, but with three
#   qualifications. That choice was the third procedure tried, designed after seeing that the misses fall
#   on −22.5° and the combined path; the pair it takes was already known to be one of the two pairs (one per start,
#   each of 312) under all four; and along the path the same rule takes a pair under both on two. A blind test does not confirm
#   it: six fresh seeds of the same training, trained and judged by the same rule fixed before they were
#   trained (`rl-confirm`), give a chosen pair under both on one of four, and no fresh seed is under all
#   four; of the 14 seeds of that training, only `-s0` is. And the policy is not PPO with the
#   paper's settings (those are under both on none of the four): it is trained on paths that turn, with
#   charges on the errors along and across the path, aiming 3 cm behind the point, with a wave twice as
#   fast as ours and the wave's phase in its state. Mirroring the policies on paths that turn right first (`rl-mirror`,
#   the same physics to 1e-9 m) brings `ppow2trail30e6-s2` to all four facing +x (foreseen from the test
#   rollouts before the rule was fixed), but trades −22.5° for +22.5°, which helps as many policies as it
#   harms.
# - **Start heading**: the robot starts at rest facing +x, so on ±22.5° it turns onto its path first; the
#   paper does not say how its robot started. Turned along the path instead (`rl-start`), the same
#   procedure brings 52 of 208 test rollouts under both maxima (42 facing +x), and `ppow2trail30e6-s2` aimed
#   1 cm behind is under both on all four paths — but the validation paths choose 2 cm for it, where it is
#   under both on two. Chosen on the unseen-angle paths (`rl-unseen`), the pair from this start is under
#   both on two, and mirrored (`rl-mirror`) no policy is under all four.
# - **PPO collects with two environments** (2 × 1024 steps = the paper's 2048-step rollouts), stepped at
#   the same time in two threads (mj_step releases Python's GIL, so the two physics run on two cores;
#   the numbers are those of stepping them one after the other, which a test checks); the update
#   (minibatches of 64, 10 epochs) is unchanged. The policy's two calls (an action per step, the log-probabilities
#   and values per minibatch) run as the same torch operations without stable-baselines3's wrappers
#   (`locolab.lean_policy`), with the same numbers bit for bit (tests compare outputs and gradients), and
#   Adam's step runs over one flat copy of the policy's 13 parameter tensors instead of one tensor at a time
#   (`locolab.flat_adam`: the same float32 operations on every element, so the parameters and the saved
#   optimiser state are bit-identical; 0.53 → 0.13 ms per minibatch on this machine, which takes about a
#   tenth off the update's time). SB3's PPO.train runs as a line-for-line copy (`locolab.lean_update`:
#   minibatches gathered from tensors of the whole rollout, gradient clipping and Adam's step in one call
#   on the flat copy; bit-identical, about 0.72 of SB3's update time). `python -m locolab bench rl` times it,
#   against SB3's own PPO.train, and beside it the
#   physics alone: the bare mj_step of 10⁶ steps in two threads, a floor no PPO implementation can beat.
#   Above the floor SB3's time goes mostly into torch's per-operation overhead on these tiny networks; the
#   same algorithm in numpy (`locolab.numpy_ppo`, the `ppof` runs above) takes under twice the floor.
#   Where that floor is above 15 minutes the target cannot be met whatever the code: on one of our machines
#   it was 17 min (its bare mj_step 3.6 times slower than on the machine that trained these runs), and PPO
#   took 3.7 times the floor there (the policy calls and the update are the rest).
# - **"The original PPO study's" hyperparameters** are read as stable-baselines3's PPO defaults, which have the
#   study's numbers. The study's own code also standardised the advantages over the whole rollout, did not
#   clip the gradient, filtered the observations and weighted the value loss 1; `ppo1-s0..s2` (above) run
#   with those and `ppo1u-s0..s5` with all but the filter: one test path of four under the paper's at best.
# - **Off-policy runs** (SAC, TD3, DDPG) are much slower per step (one gradient step per environment
#   step); a run not yet `complete` in the table of steps above has Table 2 statistics over the steps it
#   reached only (n), which are not comparable with the paper's 10⁶-step statistics yet.
# - **Wall time**: the paper's hours are for Webots on its hardware; ours for 2 shared CPU cores.
