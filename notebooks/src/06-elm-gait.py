# %% [markdown]
# # 06 — An embodied gait learned online: ELM + delay buffer + RLS on a compliant quadruped
#
# Degrave, Caluwaerts, Dambre, wyffels (2015), *Developing an Embodied Gait on a Compliant Quadrupedal
# Robot*. **Claim:** a controller that maps only the 8 hip and knee encoders of the Oncilla through a fixed
# random tanh layer (H units), an optional buffer of the last B hidden vectors and a linear RLS readout,
# trained online in a few seconds from an open-loop teacher, generates a stable trot (H = 50, B = 5) and
# walk (H = 50, B = 12) that return after a power cut; the minimal complexity is B >= 16 at H = 12,
# H = 128 +- 32 at B = 0, and 1.18 s per training stage at H = 250, B = 0; and what decides is the number
# of RLS inputs N = (B+1)H+1.
#
# Here: the same controller and training schedule on a simulated Oncilla-like robot
# (`models/mjcf/oncilla.xml`), all runs logged by `python -m locolab regenerate elm` into `data/elm/`.
# This notebook only loads those logs.

# %% tags=["parameters"]
REGENERATE = False

# %%
from locolab import (elm_figures, exp_elm, exp_elm_body, exp_elm_cut, exp_elm_cutlen, exp_elm_knee, exp_elm_ridge,
                     exp_elm_stop, exp_elm_walk, figures, paper, runner, tables)
if REGENERATE:
    runner.regenerate("elm")
    runner.regenerate("elm-stop", workers=2)
    runner.regenerate("elm-body", workers=2)
    runner.regenerate("elm-cut", workers=2)
    runner.regenerate("elm-ridge", workers=2)
    runner.regenerate("elm-cutlen", workers=2)
    runner.regenerate("elm-knee", workers=2)
    runner.regenerate("elm-walk", workers=2)
summary = exp_elm.load_summary()

# %% [markdown]
# ## The robot, the teacher and the controller
# * Robot: 5.1 kg (the published mass), 12 actuated DOF: hip abduction and flexion servos, a three-segment
#   pantograph leg (segment 3 kept parallel to segment 1 by a joint equality) whose knee is flexed by a
#   one-way cable actuator and extended by a strong spring (25 N m/rad); hip flexion servos with position
#   gain 40 N m/rad. Segment lengths, the mass split, the gains and the spring are our estimates (stated in
#   the MJCF). Physics step at most 1 ms (converged: the teacher trot's speed changes by a few % between
#   2.5 ms and 0.25 ms, `locolab.quadruped.MAX_DT`).
# * Teacher: open-loop trot and walk at 1.7 Hz (walk: every leg a quarter period apart).
# * Controller (`locolab.elm`): normalisation over the first 5 s, N(0, 0.01²) input noise while training,
#   W_hidden and w_bias from N(0, 1), buffer of B hidden vectors, a bias input, RLS from P = I, W = 0;
#   stages 10 s / 10 s (walk 30 s / 30 s) / 30 s running; period 8.2 ms with ±15 % seeded jitter.
# * Evaluation (`locolab.gait_eval`): after the 30 s run the servos go limp for 1 s, then 10 s with power.
#   Each run is classified as *stable*, *fixed_point* (outputs die out), *erratic* (wrong or no cycle,
#   or fallen) or *no_return* (stable, but the gait does not come back after the cut), by the thresholds
#   stated in that module.

# %% [markdown]
# ## Teacher speed (paper: 0.76 m/s at 1.7 Hz on the real robot)

# %%
# NBVAL_CHECK_OUTPUT
for gait in ("trot", "walk"):
    runs = summary[summary["experiment"] == gait]
    ok = runs[runs["stable"]]
    print(f"{gait}: teacher {runs['teacher_speed_m_s'].mean():.2f} m/s (mean of {len(runs)} runs); "
          f"learned, 25-30 s of running: {ok['run_speed_m_s'].mean():.2f} m/s (mean of the {len(ok)} stable runs)")
print(f"paper (real robot, trot at {paper.ELM['trot_hz']} Hz): {paper.ELM['trot_speed_m_s']} m/s")

# %% [markdown]
# ## Trot H = 50, B = 5 and walk H = 50, B = 12: every seed

# %%
# NBVAL_CHECK_OUTPUT
cols = ["id", "N", "kind", "run_shape_corr", "rec_shape_corr", "run_speed_m_s"]
print(summary[summary["experiment"].isin(["trot", "walk"])][cols].round(2).to_string(index=False))

# %% [markdown]
# What do the two erratic trot seeds do? `elm_figures.leg_stalls` cuts the 30 s run into 1 s windows and
# lists those in which the right hind hip barely moves (its encoder's SD below 0.3 of the teacher's):

# %%
# NBVAL_CHECK_OUTPUT
for r in summary[(summary["experiment"] == "trot") & ~summary["stable"]].itertuples():
    st = elm_figures.leg_stalls(r.id)
    print(f"{r.id}: {r.kind}, cycle at {r.run_freq_hz:.2f} Hz, shape correlation {r.run_shape_corr:.2f}, "
          f"{len(st)} stalled 1 s windows")
    if len(st):
        print(st.round(3).to_string(index=False))

# %% [markdown]
# They fail in two different ways. Seed 4 *stops*: 24 s into the run the hind leg stands still for about
# 3 s, its knee flexed 0.03–0.09 rad below the spring's rest angle (not resting at it, as the dead-zone
# fixed points below do), then the cycle starts again; the last 5 s, which the rules judge, mix standing
# and trotting. It is a fixed point the controller escapes from. Seed 9 never stops: it trots at a little
# higher frequency than the teacher (and slower over the ground) with a joint pattern that no longer
# matches the teacher's (correlation below the rule's 0.8).

# %% [markdown]
# ## Beyond the paper: how often does the trot controller work?
# The paper shows one working controller. A random hidden layer (W_hidden, w_bias), input noise and
# period jitter is drawn per seed, so the honest figure is a rate. Seeds 300-329 were never used to tune
# anything (the robot's gains were chosen on seeds 100-119); the same H = 50, B = 5 controller with the
# paper's 10 s stages and with 20 s stages:

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.heldout_rates(summary).to_string(index=False))

# %% [markdown]
# ### And the walk? 50 fresh seeds, and the trot on the same ones
# **The walk is stable on every one of 50 fresh seeds; on the same seeds, with a controller of the same
# size, the trot is not (42 of 50).** Above, the walk was stable in all of its 5 seeds. The experiment
# `elm-walk` asks whether that holds or whether 5 seeds were too few. It was fixed before it was run: the
# paper's walk controller (H = 50, B = 12, N = 651) and training (30 s stages) on seeds 1600-1649, used for
# nothing else. It also runs the walk with the trot's 10 s stages. After the first result (all stable) we
# added the trot on the same seeds, to tell the gait from the controller's size: once with the walk's
# controller (B = 12, the same N = 651) and once with the paper's trot controller (B = 5), both with 10 s
# stages. A seed draws the same W_hidden, w_bias, noise and period jitter in every condition.
# `only_this` and `only_paper_walk` count the seeds stable in this condition only and in the paper's walk
# only.

# %%
# NBVAL_CHECK_OUTPUT
tables.save(exp_elm_walk.elm_walk_table(), "elm-walk")
print(exp_elm_walk.rates().to_string(index=False))

# %% [markdown]
# * **The walk holds.** It is stable on 50 of 50 seeds with the paper's 30 s stages (95 % interval
#   0.93-1.00) and on 49 with 10 s stages (one seed does not come back after the cut).
# * **The trot does not, with either controller.** It is stable on 42 of 50 with the walk's controller and on
#   43 with its own. Against the walk on the same seeds the difference is significant: p = 0.008 and 0.016
#   (McNemar). So the trot's failures belong to the trot on this body, not to the controller's size, the
#   seeds' hidden layers or the stage length.
#
# Why is the trot harder? Two obvious readings are not what the robot shows:
# * **Redundant encoders?** In the trot the diagonal legs move together, so the encoders might tell the
#   controller less. In training phase 1 they do read nearly the same (r = 0.94 to 0.99, first table below).
#   Yet the 8 encoders' variance spreads over as many directions as in the walk (5 principal components
#   for 99 %, against 4).
# * **Fewer feet on the ground?** A walk can keep three feet down where a trot has two. Ours does not:
#   run open loop, both teachers stand on two feet about 60-70 % of the time, and the walk's trunk rolls
#   more, not less (second table).
#
# Our walk also moves faster over the ground than our trot (0.35 against 0.21 m/s). We leave the cause open.

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.encoder_spread().to_string(index=False))
print(elm_figures.teacher_support().to_string(index=False))

# %% [markdown]
# ### Is the failure rate a matter of training details the paper leaves open?
# The paper fixes the stage lengths, the noise of 0.01 and the period's variation "as much as 15 %", but
# not the shape of the teacher's fading share in phase 2, nor whether the noise stays in phase 2, nor how
# the period varies. If one of our readings of these caused the failures, changing it should mend them.
# The sensitivity sweep (`exp_elm.SENSITIVITY`) trains the same H = 50, B = 5 controller on 40 seeds of its
# own (500-539), changing one detail at a time: a cosine or an early-ending phase-2 schedule
# (`elm.teacher_share`), three times or no input noise in phase 2, a perfectly regular or a ±5 % period.
# `same_as_paper` counts the seeds whose outcome (stable or not) is the paper variant's. Two variants
# about the knee's dead zone (`teacher-knee-0.22`, `knee-pretension`) are explained in their own section
# below. Two more change the body (`servo-6`, below) and the hidden layer: `whid-0.5` draws W_hidden from
# N(0, 0.5²) instead of N(0, 1), the same draws halved (w_bias unchanged). The paper notes that W_hidden and w_bias
# were "arbitrarily sampled from a standard normal distribution", so that memory and nonlinearity "could be
# further optimized"; the input weights' scale is the simplest such knob. With 8 standardised inputs, N(0, 1)
# weights give pre-activations of SD about 3, where two thirds of the tanh outputs are saturated
# (|tanh| > 0.9) and the units act as switches; halved, more of them work in their smooth range (below: the
# trot run of seed 0, its own weights and normalisation, over its first training phase, without the noise).

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.tanh_saturation().round(3).to_string(index=False))

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.sensitivity_rates(summary).to_string(index=False))

# %% [markdown]
# No detail mends the failures. Of the training details, none is stable on more seeds than the paper's
# reading, and ending the teacher's share early (the controller alone with RLS still on for the last 4 s)
# is worse. The halved input weights (`whid-0.5`) are stable on 37 of 40 against 35: their three failures
# are all *no return* (the gait runs its 30 s on every seed), but the two intervals overlap, so 40 seeds
# cannot tell the two scales apart.
# Yet every variant changes the outcome of many seeds (`same_as_paper`), and the failed seeds differ from
# variant to variant: *which* seed fails is fragile, *how many* fail is not. So the failure rate is not
# an artefact of how we read the schedule, the noise or the period; it belongs to this body with a
# controller of this size trained the paper's way (in the stability map below, more RLS inputs N help up
# to N ≈ 150; above it about one run in six still fails, up to N = 1101). Where RLS starts, which the
# paper does fix, is tried below ("The start of RLS is a ridge"); on seeds fixed in advance it does not
# change the rate either.

# %% [markdown]
# ### Do the failures come from the robot falling over?
# Most *no return* runs trained the paper's way end tipped over (`fell_over` below: the upright rule of
# `gait_eval` broken; held-out seed 308 is on its back 2 s after the power comes back). When the power
# comes back, the servos jump from the limp pose to the controller's command in one step and kick the robot
# over. Real servos cannot jump: their set point moves at a finite speed. The `servo-6` variant gives
# our servos a speed limit of 6 rad/s, starting from where the limp joints are
# (`quadruped.Quadruped(servo_speed_rad_s=...)`; our choice of figure, above the teacher's largest 5.2 rad/s,
# so the teacher is unchanged). The table counts the H = 50, B = 5 runs with 10 s stages: trot, held-out and
# sensitivity seeds for the paper's reading (80 runs), the 40 sensitivity seeds for `servo-6`.

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.failure_causes(summary).to_string(index=False))

# %% [markdown]
# The speed limit stops the flips, not the failures: its *no return* runs mostly stay upright, yet more
# seeds fail (the sensitivity table above: 29 of 40 stable against the paper's 35; the intervals overlap,
# and only 26 seeds keep their outcome). So the fall is
# how a failure to come back shows, not why it happens: the learned cycle does not restart from rest,
# whether or not the restart kicks the robot over. The body in every other run has no speed limit.

# %% [markdown]
# ### Can training teach the restart? A power cut during training
# Nothing in the paper's training shows the readout a restart: the teacher drives a cycle that never
# stops, so the first time the controller meets a robot at rest with its motors coming back on is the
# evaluation's cut. The experiment `elm-cut` (beyond the paper) puts one cut of the same length (1 s) into
# training (`elm.EpisodeConfig(train_cuts=...)`): the servos go limp, RLS pauses, and training goes on
# from the rest pose with the teacher's share its schedule has reached. The cut starts once, at one of six
# places: 2 s into phase 1 (the teacher restarts the cycle alone, and RLS learns from it), or 1, 2, 3, 5 or
# 7 s into phase 2 (the teacher's share 0.9 ... 0.3 then, so the controller takes part in the restart).
# Against it, the same seeds trained the paper's way (`none`). The trot controller (H = 50, B = 5, 10 s
# stages) on 60 seeds, 920-979, used for nothing else. The placements were first tried on seeds 800-919
# (not committed), where a cut 2 s into phase 2 did best (103 of 110 stable against 82 of 110 without
# the cut); it was chosen there and then also run on the reported seeds 0-9 (the last two rows, and the
# second table: `paper_training_data_elm` is the trot experiment above, written on another machine;
# `paper_training` the same runs as the machine that wrote `data/elm-cut` computes them; see "A seed's
# outcome rests on the last bits of its floats" at the end).
# `only_cut` and `only_none` count the seeds stable with one of the two trainings only; `p_mcnemar` is
# McNemar's exact test on those seeds.

# %%
# NBVAL_CHECK_OUTPUT
cut = exp_elm_cut.load_summary()
tables.save(exp_elm_cut.elm_cut_table(), "elm-cut")
print(exp_elm_cut.rates(cut).to_string(index=False))
print()
print(exp_elm_cut.reported(cut).to_string(index=False))

# %%
fig = exp_elm_cut.plot(cut)
figures.save(fig, "elm_cut");

# %% [markdown]
# A cut in training is no cure either. On the fresh seeds four of the six placements are stable on more
# seeds than the paper's training (50-52 of 60 against 44) and take *no return* down from 9 seeds to
# 3-6, but each of those differences is within what 60 seeds cannot tell apart (p = 0.10-0.29). Two
# placements are worse: 7 s into phase 2, when the controller carries 70 % of the restart (39 of 60), and
# 1 s into it (34 of 60, p = 0.08, the worst on the exploration seeds too, which we cannot explain). And
# the placement that looked best on the exploration seeds keeps less than it promised: 50 of 60 on the
# fresh seeds, and on the reported seeds 0-9 (both trainings on the same machine) it mends seed 9 but
# breaks four that the paper's training got right (2 and 3 do not return, 6 is erratic, 8 freezes): 6 of
# 10 against 9. So
# the pattern of the sensitivity sweep holds once more: the training change moves the failures to other
# seeds, and with the paper's training or the better placements one controller in four to seven fails
# (the worse placements fail more often). A restart in the training
# data is not what the failing controllers lack; the target, every seed stable, stays unmet.

# %% [markdown]
# ### Is *no return* a property of the controller, or of the moment of the cut?
# The evaluation cuts the power once, at the end of the 30 s run, wherever the gait cycle is then. The
# second part of `elm-cut` trains every controller the paper's way and cuts the power later by 0, 1/5,
# 2/5, 3/5 or 4/5 of a gait period (the run lengthened by 0 to 0.47 s), on the held-out seeds 300-329 and
# the reported 0-9. Up to the cut the five runs of a seed are one and the same run. `returns`: *always*
# (back at every one of the five moments), *sometimes*, *never*, or *no 30 s gait* (fixed point or
# erratic before any cut).

# %%
# NBVAL_CHECK_OUTPUT
late = exp_elm_cut.late_runs(cut)
print(late.to_string(index=False))
per_moment, classes = exp_elm_cut.late_summary(late)
print()
print(per_moment.to_string(index=False))
print()
print(classes.to_string())

# %% [markdown]
# At any one moment 30 to 33 of the 36 controllers that trot through the 30 s come back, the rate the
# single cut of the other experiments measures. But only 22 come back at all five moments, 13 come back at
# some and not at others, and one (seed 304) never does. So a *no return* is mostly not a controller that
# cannot restart: it is a controller that cannot restart from *some* poses, and whether the one cut of an
# evaluation hits such a pose is chance. The rate of the single-cut experiments (about five in six) is the
# chance that one cut works; the share of controllers that come back from a cut anywhere in the cycle is
# lower, about three in five here. The paper's test, one cut per controller, cannot tell the two apart.
# Seed 9 shows it on the reported seeds: on this experiment's machine it trots the 30 s and does not come
# back at the end of the run, yet comes back when the cut comes 1/5, 2/5 or 3/5 of a period later.

# %% [markdown]
# ### ... and how long the power is off?
# The paper powers the motors "off" and "back on" without saying for how long. Ours are off for 1 s,
# long enough for the limp robot to come to rest. The experiment `elm-cutlen` (beyond the paper) trains
# the same controllers the paper's way, on the same 40 seeds, and cuts the power after the 30 s run for
# 0.25, 0.5, 1 or 2 s. Up to the cut the four runs of a seed are one run. The 1 s runs are `elm-cut`'s
# late0ms runs, outcome for outcome.
# * First table, per length, counting the controllers that trot through the 30 s: how many come back;
#   how many of those did not come back after 1 s; how many came back after 1 s but not after this length.
# * Second table: each seed's class over the four lengths.

# %%
# NBVAL_CHECK_OUTPUT
cutlen = exp_elm_cutlen.by_seed()
tables.save(exp_elm_cutlen.elm_cutlen_table(), "elm-cutlen")
print(exp_elm_cutlen.per_length(cutlen).to_string(index=False))
print()
print(cutlen["returns"].value_counts().reindex(["always", "sometimes", "never", "no 30 s gait"], fill_value=0)
      .to_string())

# %% [markdown]
# How often a controller comes back depends on how long the power is off. Of the 36 controllers that
# trot through the 30 s:
#
# | power off | come back |
# | --- | --- |
# | 0.25 s | 35 |
# | 0.5 s | 34 |
# | 1 s (ours) | 31 |
# | 2 s | 23 |
#
# Our reading, not measured here: after a short cut the robot has not come to rest when the power
# returns, and the learned cycle can pick up from where it is. After a long one it has settled, and the
# controller must start the cycle from a standstill, which training never showed it (see "Can training
# teach the restart?" above).
#
# The trend is not a rule for each seed, though. Seed 9, a reported one, does not come back after
# 0.25 s or 1 s but does after 0.5 s and 2 s. Only 19 of the 40 controllers come back after every length.
#
# So a good part of our *no return* rate is set by a figure the paper does not give: with a 0.25 s cut,
# 35 of 36 controllers return. What stays is the 4 of 40 that fail before any cut, in the 30 s run
# (3 erratic, 1 fixed point). Those, and the one that does not come back after 0.25 s, keep even the
# shortest cut from "every seed stable". The reported seeds 0-9 come back after a 0.25 s cut in 9 of 10.
#
# Do the two findings add up? The weak ridge (`elm-ridge`, two sections on) took away most erratic and fixed-point
# failures, and a short cut most *no return* ones. Before running it, we fixed one test of both together
# on 50 seeds used for nothing else (1400-1449): a 0.25 s cut, with the controller trained from P = I and
# from P = 1000 I.

# %%
# NBVAL_CHECK_OUTPUT
print(exp_elm_cutlen.combined().to_string(index=False))

# %% [markdown]
# With both changes, 48 of 50 controllers trot through the 30 s and come back, and none fails to come
# back. The two failures are erratic in the 30 s run itself. With P = I and the same short cut, 45 of 50
# are stable. The difference between the two starts is within what 50 seeds cannot tell apart
# (p = 0.45).
#
# This is the closest any version of the controller comes to the target, every seed stable, and
# it still misses: about one controller in 25 goes wrong before any cut. Both changes are ours, not the
# paper's. The paper gives no cut length, but it does start RLS at P = I.

# %% [markdown]
# ### Where a frozen controller stops: the knee's dead zone
# A *fixed point* failure is a robot that stands still with its motors on. Where does it stand? The sweep
# logs keep the right hind leg's encoders; over the last 5 s of the run, every distinct fixed-point run:

# %%
# NBVAL_CHECK_OUTPUT
fp = elm_figures.fixed_point_poses(summary)
print(fp.round(3).to_string(index=False))
for rest, g in fp.groupby("spring_rest_rad", sort=False):
    print(f"springs at rest at {rest:.2f} rad: knee within 0.02 rad of it in {int(g.knee_at_spring_rest.sum())} "
          f"of {len(g)} runs")

# %% [markdown]
# With the MJCF's springs (rest at −0.25 rad; every run but the `knee-pretension` variant's, below), about
# half of them stop with the knee at the angle its spring holds it to, with the cable slack.
# That is a property of the Oncilla's knee, which a cable can only flex and a spring extends: any command
# above the spring's rest angle moves nothing. There a small change of the learned outputs changes nothing
# the encoders can see, so the loop through the knee has no gain left to push the robot back into its
# cycle. The teacher never goes there (its knee command stays at or below −0.30 rad), so nothing in training
# tells the readout what to do in that range. The dead zone is not the only way to freeze: the others
# stop with the knee flexed, half of them the small controllers (H ≤ 32) of the minimal-H,
# minimal-B and map sweeps. But it is the commonest single pose, and the paper's real robot has the same
# kind of knee.
#
# Is the dead zone what makes controllers fail? Two more variants of the sensitivity sweep (table above,
# seeds 500-539) take it away in the two ways it suggests. `teacher-knee-0.22` moves the teacher's stance
# knee command from −0.30 to −0.22 rad, above the spring's rest, so the slack-cable range is in the
# training data. `knee-pretension` puts the springs' rest at the knee's extension limit (−0.05 rad), at
# 10 N m/rad instead of 25 (`quadruped.set_knee_spring`): in stance (knee −0.27 to −0.35 rad in the
# teacher's trot) they push with 2.2–3.0 N m against the MJCF springs' 0.5–2.5, and with the knee flexed
# in swing far less (9.5 against 19 N m at −1 rad). Then the cable pulls against its spring for every
# command up to −0.05 rad.
# Neither is stable on more seeds than the paper's reading (33 and 31 of 40, against 35), and with
# pretensioned springs two of the four fixed points stop with the knee against its extension limit, the same
# kind of dead zone, moved: commands above −0.05 rad move nothing there either. So the dead zone is where
# many frozen controllers come to rest, not why controllers fail.

# %% [markdown]
# ### The start of RLS is a ridge: P = I against weaker ones
# In short: weaker ridges than the paper's looked far better on the first seeds, but on seeds fixed in
# advance they are level with it (the confirmation below). They do change *how* controllers fail.
#
# RLS started from P = p0 I and W = 0 gives, after every step, exactly the ridge-regression readout over
# all the samples seen so far, with the penalty 1/p0 on W (`tests/test_elm.py`). So the paper's start,
# P = I, is a ridge of 1. Whether that is small depends on how strongly training excites each direction
# of x_rls. Our simulated robot repeats its cycle almost exactly. Over the first training phase of trot
# seed 0 (its own hidden weights and normalisation, its logged encoders; `exp_elm_ridge.ridge_spectrum`),
# about half of the 301 eigenvalues of Σ x xᵀ lie below 1, with or without the input noise of 0.01
# (fresh draws: the run's own are not logged):

# %%
# NBVAL_CHECK_OUTPUT
print(exp_elm_ridge.ridge_spectrum().round(2).to_string(index=False))

# %% [markdown]
# A ridge of 1 holds the readout's weights along those weak directions near zero. They are where states
# near the cycle differ from it, so they may be what the readout needs to correct its own errors (a
# reading, not a measurement). On the real robot, sensor noise and an irregular body probably excite
# them far more (we cannot check this), and there the same P = I would be a weaker ridge.
#
# The experiment `elm-ridge` (beyond the paper) trains the trot controller (H = 50, B = 5, 10 s stages)
# from P = p0 I.
# * **Exploration** (seeds 1000-1089, not committed). Stronger ridges than the paper's did worse: 14, 18
#   and 22 of 30 seeds stable at p0 = 0.001, 0.01 and 0.1. The paper's p0 = 1 had 69 of 90 and p0 = 3 had
#   48 of 60. Weaker ridges did better: 84, 85 and 81 of 90 at p0 = 10, 30 and 100, and 28 and 27 of 30 at
#   p0 = 1000 and 10⁴. We chose p0 = 10, the smallest value on that plateau.
# * **Fresh seeds 1100-1149:** the paper's start, the chosen one, and p0 = 1000 (almost no ridge) on 50
#   seeds used for nothing else. `only_this` and `only_paper` count the seeds stable with one start only;
#   `p_mcnemar` is McNemar's exact test on those seeds.

# %%
# NBVAL_CHECK_OUTPUT
ridge = exp_elm_ridge.load_summary()
tables.save(exp_elm_ridge.elm_ridge_table(), "elm-ridge")
print(exp_elm_ridge.rates(ridge).to_string(index=False))
print()
print(exp_elm_ridge.reported(ridge).to_string(index=False))

# %%
fig = exp_elm_ridge.plot(ridge)
figures.save(fig, "elm_ridge");

# %% [markdown]
# On the fresh seeds the weaker ridges look better:
#
# | start | stable of 50 | McNemar p against P = I |
# | --- | --- | --- |
# | P = I (the paper) | 38 | — |
# | 10 I | 46 | 0.04 |
# | 1000 I | 48 | 0.006 |
#
# With the weaker ridges, erratic and fixed-point runs become rare.
#
# The second table is the reported trot seeds 0-9, every run on this experiment's machine (the first
# column is `data/elm`'s own, written on another machine):
# * P = I: 9 of 10 (seed 9 does not return);
# * 10 I: 9 of 10 (seed 7 does not return);
# * 1000 I: all 10.
#
# We chose p0 = 1000 after seeing the fresh seeds. So before running anything more we fixed a test of
# it on 50 seeds that took no part in choosing it (1200-1249), against the paper's start on the same
# seeds:

# %%
# NBVAL_CHECK_OUTPUT
print(exp_elm_ridge.rates(ridge, part="confirm").to_string(index=False))

# %% [markdown]
# **The confirmation does not confirm.** On these seeds P = I is stable on 43 of 50 and P = 1000 I on 44
# (McNemar p = 1). Thirteen seeds change outcome between the two starts, 7 one way and 6 the other. The
# paper's start had an unlucky draw on the fresh seeds: 38 of 50 there, against 43 here and 69 of 90 on
# the exploration seeds. Whatever the ridge does to the rate, it is far smaller than the 10 seeds in 50
# it first seemed. What the weak ridge still removes on both sets is most *erratic* and *fixed-point*
# failures: 2 runs of 100 against 8 with P = I. *No return* stays, 6 of 100 against 11, and with the
# weak ridge it is nearly the only way to fail.
#
# Against the target, every seed stable:
# * with P = 1000 I, all 10 reported seeds are stable, but 8 of the 100 fresh and confirmation seeds fail;
# * with the paper's P = I, 9 of 10 reported seeds are stable on this machine (8 in `data/elm`).
#
# Neither start meets the target. p0 also sets how fast RLS learns in its first steps (faster with a
# larger p0), and we have not separated that from the ridge.
#
# Does the ridge explain why our minimal values differ from the paper's? We reran the paper's three
# descending searches (the grids and seeds 0-4 of `data/elm`) with p0 = 10 and with p0 = 1000, beside
# `data/elm`'s with P = I. The p0 = 1000 sweeps were added after the fresh seeds, with that start, and
# they were not used to choose anything. Mean ± SD over the seeds whose search finds a minimum, then each
# seed's minimum:

# %%
# NBVAL_CHECK_OUTPUT
mins = exp_elm_ridge.minimal_values(ridge)
print(mins[[c for c in mins.columns if not c.endswith("_per_seed")]].to_string(index=False))
print()
print(mins[["sweep"] + [c for c in mins.columns if c.endswith("_per_seed")]].to_string(index=False))

# %% [markdown]
# With the weak ridge (p0 = 1000), our minimal values move toward the paper's, except the training time:
# * **minimal H at B = 0:** 122 ± 42, the paper's 128 ± 32 (P = I: 179 ± 38). One seed trots with H = 64.
# * **minimal B at H = 12:** 12 ± 6 (4 of 5 seeds find one), nearer the paper's 16 (P = I: 8.8 ± 3).
#   Both values lie within the spread of either start.
# * **minimal training time at H = 250, B = 0:** longer, 6.0 ± 2.3 s per stage (4 seeds) against
#   3.9 ± 1.1 s (3 seeds), five times the paper's 1.18 s.
#
# With p0 = 10 only the minimal B moves (to 15 ± 7); H and the training time stay within their spread.
# That is what a ridge does: it matters least when the samples
# are many (10 s stages, the H and B sweeps) and most when they are few (the shortest stages), where
# less of it lets the readout fit the noise. With five seeds per grid value, these are indications, not
# measurements.
#
# Does the weak ridge also make the restart independent of the moment of the cut? The late cuts of
# `elm-cut` with P = 1000 I: the power goes 0 to 4/5 of a gait period after the 30 s run, on the
# held-out seeds 300-329 and the reported 0-9. The first table counts, per moment, the controllers that
# trot through the 30 s and come back; the second sorts the seeds into the classes above.

# %%
# NBVAL_CHECK_OUTPUT
per_moment_ridge, classes_ridge = exp_elm_ridge.late_compared(ridge, cut)
print(per_moment_ridge.to_string(index=False))
print()
print(classes_ridge.to_string(index=False))

# %% [markdown]
# On these 40 seeds more controllers restart, and from more poses:
# * 39 of the 40 controllers trot through the 30 s (P = I: 36);
# * 36 to 38 of them come back at any one moment (P = I: 30 to 33 of 36);
# * 30 come back at all five moments (P = I: 22), and none never comes back (P = I: one).
#
# But nine still fail at one moment or two of the cycle. One of them is a reported seed: seed 6 does
# not come back when the cut comes 2/5 or 3/5 of a period late. These seeds took no part in choosing
# p0. Still, after the confirmation seeds, a gap between two starts on one set of 40 seeds proves
# little: it may be partly chance, as the first one was.

# %% [markdown]
# ## Fig. 4: right hind leg in joint space, teacher vs learned

# %%
fig = elm_figures.fig4()
figures.save(fig, "elm_fig4_joint_space");

# %% [markdown]
# ## Fig. 5: training MSE, moving average over one gait period

# %%
fig = elm_figures.fig5()
figures.save(fig, "elm_fig5_training_mse");

# %% [markdown]
# The paper (Sec. VI) reads a high training MSE as the sign of a controller that will fail. Over all our
# trot runs trained the paper's way (the sensitivity sweep's variants left out),
# the MSE of the last gait period of training (rad²), per outcome:

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.mse_by_kind(summary).to_string())

# %% [markdown]
# ## The minimal values, ours beside the paper's

# %%
# NBVAL_CHECK_OUTPUT
table = exp_elm.elm_table_frame(summary)
tables.save(table, "elm")
print(table.to_string(index=False))

# %% [markdown]
# How the minimal values are found (`exp_elm.minimal_per_seed`): per seed (W_hidden, noise and jitter draw),
# going down the grid from its largest value, the last value before the first failure, the paper's
# "reduce until the controller fails". Below, per value: stable seeds / seeds; then per seed the
# descending-search minimum and, as a looser reading, the smallest value at which the seed is stable.

# %%
# NBVAL_CHECK_OUTPUT
s = summary
for exp, p in (("minB", "B"), ("minH", "H"), ("minT", "train_s")):
    sel = s[s["experiment"] == exp]
    g = sel.groupby(p)["stable"].agg(["sum", "count"])
    print(exp, ", ".join(f"{p}={k:g}: {int(r['sum'])}/{int(r['count'])}" for k, r in g.iterrows()))
    print("   descending search per seed:", exp_elm.minimal_per_seed(sel, p).round(2).tolist())
    print("   first stable value per seed:", exp_elm.first_stable_per_seed(sel, p).round(2).tolist())

# %% [markdown]
# ## Beyond the paper: the training MSE as a stopping criterion
# The paper (Sec. VI): "when the MSE is too high during training, the system fails to find a stable
# attractor. This implies that we can use the MSE as a dynamic stopping criterion for training." The
# experiment `elm-stop` tries it. Stage 1 ends at the first controller step, at least one gait period into
# it, at which the mean squared RLS error of its last gait period of updates is below a threshold τ (rad²),
# and after the paper's 10 s at the latest. Stage 2 then lasts as long as stage 1 did (the paper's equal
# stages; its share schedule needs a length fixed in advance). Against the rule, the same seeds train with
# fixed stage lengths from the paper's minimal 1.18 s to its 10 s. Two controllers: the paper's trot
# (H = 50, B = 5) and its minimal-training-time one (H = 250, B = 0). Seeds 600-639 are used by no other
# sweep. `capped`: runs whose rule never fired, so that they trained the full 10 s.

# %%
# NBVAL_CHECK_OUTPUT
stop = exp_elm_stop.load_summary()
tables.save(exp_elm_stop.elm_stop_table(), "elm-stop")
print(exp_elm_stop.rates(stop).to_string(index=False))

# %%
fig = exp_elm_stop.plot(stop)
figures.save(fig, "elm_stop");

# %% [markdown]
# Seed by seed, each threshold against the fixed length nearest its mean stage length. `only_rule` and
# `only_fixed` count the seeds stable under one of the two only; `p_mcnemar` is McNemar's exact test on
# those seeds.

# %%
# NBVAL_CHECK_OUTPUT
print(exp_elm_stop.paired(stop).to_string(index=False))

# %% [markdown]
# Trained a fixed time, the memoryless controller is stable on 12 of 40 seeds with the paper's 1.18 s
# per stage and on 27 with 10 s. So the paper's minimum is where about a third of the seeds already work,
# not where most do (our `minT` sweep above, on 5 seeds, says the same).
# The rule finds a good length for many seeds, but only at the right threshold, and that threshold differs
# between the two controllers:
# * At τ = 10⁻⁴ it stops too early: after about 1.06 s for H = 250 and 1.33 s for H = 50. For H = 50 it
#   does no better than the shortest fixed length (8 of 40 stable against 7). For H = 250 none of the 40
#   seeds is stable, against 12 with fixed 1.18 s, only 0.12 s longer, so the stable fraction rises
#   steeply there. The MSE falls below 10⁻⁴ before the readout can drive the body alone.
# * For H = 250, τ = 5·10⁻⁵ trains 1.62 s on average and is stable on 21 seeds. That is as many as fixed
#   2.36 s (22) gets, with a third less training; against fixed 1.18 s it wins on 15 seeds and loses on 6 (p = 0.08).
# * For H = 50, B = 5 the same τ is no better than fixed stages of its length. τ = 2.5·10⁻⁵ trains 4.5 s
#   and is stable on 27 seeds against fixed 4.72 s's 21 (p = 0.15). Matching fixed 10 s (32) takes
#   τ = 1.25·10⁻⁵, where 25 of the 40 runs never reach the threshold and train the full 10 s.
#
# So the MSE works as the paper suggests in one sense: a rule on it adapts the training time per seed and,
# at a well-chosen threshold, is never clearly worse than a fixed time of the same mean length, sometimes
# better. Apart from τ = 10⁻⁴ stopping H = 250 too early, none of the differences is significant at 40
# seeds, and the threshold has to be
# tuned per controller, which is what a stopping criterion was meant to avoid. The error the RLS makes
# while the teacher drives does not measure what fails later: whether the closed loop, with the
# controller's own errors fed back through the body, stays on the cycle. That is the paper's own argument
# for why a high MSE predicts failure; a low one does not guarantee success.

# %% [markdown]
# ## Does N = (B+1)H+1 alone decide? The stability map

# %%
fig = elm_figures.fig_map(summary)
figures.save(fig, "elm_map");

# %% [markdown]
# Every trot run with 10 s stages of the map (10 seeds per cell), equalN (below), minB, minH, minT and
# trot experiments (not the held-out seeds), per (H, B); a run two experiments share is counted once:

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.map_frame(summary).round(2).to_string(index=False))

# %% [markdown]
# If N alone decided, memoryless (B = 0) and buffered (B > 0) controllers with the same N would do
# equally well. Stable seeds / seeds per band of N:

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.n_bins_table(summary).to_string())

# %% [markdown]
# ### At equal N
# A band mixes different N, so a band table can show a difference that is only N's. The sharper test
# holds N fixed: the `equalN` sweep runs memoryless controllers (B = 0, H = N − 1) at exactly the N of
# six of the map's buffered cells, 10 seeds each, and Fisher's exact test compares memoryless with the
# buffered configurations of the same N (two-sided; a large p means no detectable difference):

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.equal_n_table(summary).to_string(index=False))

# %% [markdown]
# The same configurations pooled over those six N:

# %%
# NBVAL_CHECK_OUTPUT
print(elm_figures.equal_n_pooled(summary).to_string(index=False))

# %% [markdown]
# At equal N, a buffer does not make the controller detectably more reliable: no N separates the two
# kinds (every p above is large), and pooled, the buffered controllers' edge is within what 60 and 85 runs
# can show. So our data agree with the paper's claim that N decides, and they add what one controller
# per configuration could not show: N decides *how often* a controller works, not whether it does. Above
# N ≈ 150 the stable fraction stops rising (the two top bands above); even at N = 1101, 3 of 20 seeds
# fail (1 of 10 with B = 0, 2 of 10 with H = 100, B = 10).

# %% [markdown]
# Pick a cell of the logged map (H, B) to see its seeds:

# %%
elm_figures.map_widget(summary)

# %% [markdown]
# ## Beyond the paper: what part does the body play?
# The paper (Sec. VI) says the controller "does not eliminate the existence of morphological computation"
# and that the authors are working "to show more clearly that morphological computing plays an essential
# role". The experiment `elm-body` keeps the controller and changes the body. The same teacher, the same
# seeds (so the same W_hidden, w_bias, period jitter and noise), and the paper's 10 s stages, on five
# bodies. Each differs from the MJCF's in one compliance: knee springs half or twice as stiff (25 N m/rad
# in the MJCF), or hip flexion servos half or twice as stiff (kp 40 N m/rad). Controllers: memoryless
# (B = 0, H = 100 to 300, around the paper's minimal H) and the paper's trot controller (H = 50, B = 5).
# Seeds 700-719 are used by no other sweep. `teacher_speed_m_s` is the open-loop trot's speed on that body.

# %%
# NBVAL_CHECK_OUTPUT
body = exp_elm_body.load_summary()
tables.save(exp_elm_body.elm_body_table(), "elm-body")
print(exp_elm_body.rates(body).drop(columns=["knee_spring_nm_rad", "hip_kp_nm_rad"]).to_string(index=False))

# %%
fig = exp_elm_body.plot(body)
figures.save(fig, "elm_body");

# %% [markdown]
# Each body against the MJCF's, run by run on the same seed and controller. `only_body` and `only_mjcf`
# count runs stable on one of the two only; `p_mcnemar` is McNemar's exact test on them. Then, per body,
# the N at which half of the memoryless runs are stable (a logistic fit on log N, with a bootstrap over
# the seeds), where that lies inside the N tried:

# %%
# NBVAL_CHECK_OUTPUT
print(exp_elm_body.paired(body).to_string(index=False, float_format=lambda p: f"{p:.2g}"))
print(exp_elm_body.n50(body).drop(columns=["knee_spring_nm_rad", "hip_kp_nm_rad"]).to_string(index=False))

# %% [markdown]
# The body matters as much as the controller's size does:
# * **Softer knees help.** With knee springs half as stiff, 81 of the 100 memoryless runs are stable,
#   against 48 on the MJCF's body. Seed by seed, 41 runs work only on the softer body and 8 only on
#   the MJCF's (p < 10⁻⁴). Even H = 100 works for 15 of 20 seeds there, against 7. Half the seeds are stable
#   below the smallest N tried (101). On the MJCF's body that takes N ≈ 200.
# * **Softer hips hurt.** With hip servos half as stiff, only 24 of 100 are stable (33 runs lost, 9 gained,
#   p = 0.0003), and even at N = 301 it stays under half. Their training MSE is the highest of the five
#   bodies: the readout predicts the teacher's commands worst from these encoders.
# * **Stiffer knees or hips** change nothing that 20 seeds can detect (42 and 40 of 100, p = 0.5 and 0.3).
# * The buffered trot controller (H = 50, B = 5) is stable on 14-19 of 20 seeds on every body. No pair
#   differs detectably.
#
# So "more compliance" is not the rule; where the compliance sits is. One reading, not tested here: a
# compliant knee lets stance load bend the leg, so the knee encoder reports the ground contact as well as
# the command, while a compliant hip servo mostly adds lag and error between the readout's command and the
# leg. The training MSE does not predict the knee's benefit (it is about the same on the softer-knee
# body), as in `elm-stop` above. So the body changes how reliably the learned loop closes, beyond how well
# the readout fits the teacher. That is a measurable part of the body in the computation: at B = 0 and
# H = 100 the softer-knee body is stable on more seeds (15 of 20) than the MJCF's body is at any H up to
# 300 (at most 13).
#
# This is not a proof of the paper's "morphological computation". The softer-knee body also trots faster
# open loop (0.25 against 0.22 m/s), so its teacher cycle is not the same one. And we change one stiffness
# at a time, not the body's nonlinearity as such.

# %% [markdown]
# ### A softer knee for the paper's trot controller? Fixed in advance on fresh seeds
# **It does not help at our 1 s cut: 42 of 50 fresh seeds against 43 on the MJCF's knee.** The knee spring
# (25 N m/rad) is our choice; the Oncilla's is not published. Above, springs half as stiff gave the trot
# controller 19 of 20 seeds against 17. That was a hint on one small seed set, seen before this test was
# planned. The experiment `elm-knee` tests it on seeds 1500-1549, used for nothing else. Everything else
# is as in the paper: H = 50, B = 5, P = I, 10 s stages. Each seed runs on knee springs of 25, 12.5 and
# 6.25 N m/rad, with the power off for 1 s (ours) or 0.25 s (`elm-cutlen`'s shortest). The questions were
# fixed before the run: is 12.5 N m/rad stable on more seeds than 25 at the 1 s cut (McNemar's exact
# test), and is any body and cut stable on all 50? 6.25 N m/rad and the 0.25 s cut are descriptive.
# `only_this` and `only_mjcf` count the seeds stable on this body only and on the MJCF's only, at the same cut.

# %%
# NBVAL_CHECK_OUTPUT
tables.save(exp_elm_knee.elm_knee_table(), "elm-knee")
knee = exp_elm_knee.rates()
print(knee.to_string(index=False))

# %% [markdown]
# * **The hint does not replicate.** At the 1 s cut the half-stiff knee is level with the MJCF's (42
#   against 43; 6 seeds work only on it, 7 only on the MJCF's, p = 1). It changes the kind of failure
#   rather than the count: 1 run fails before the cut (erratic) against 5 on the MJCF's knee, but 7 do
#   not come back after it, against 2.
# * **Still softer is worse.** At 6.25 N m/rad the teacher trots fastest (0.30 m/s) and 33 of 50 seeds are
#   stable (p = 0.04 against the MJCF's knee). The failures come in every kind.
# * **With the short cut as well**, the half-stiff knee reaches 46 of 50 (3 no return, 1 erratic), against 43
#   on the MJCF's knee. That is not a detectable difference (p = 0.55). The MJCF's knee scores 43 at
#   both cuts, but not on the same seeds: one seed comes back only after the short cut, one only after the long.
# * **No body and cut is stable on every seed.** The best, 46 of 50, is below `elm-cutlen`'s 48 of 50,
#   which also needs a weaker ridge than the paper's P = I.
#
# So the target stays out of reach by changing the knee too. The MJCF's knee stays as it is.

# %% [markdown]
# ## The learned trot and its recovery after the power cut (seed 0)
# 3 s of running, the 1 s power cut, then 4 s with power back (rendered from the logged poses).

# %%
from locolab import paths, render
clip = elm_figures.write_clip(paths.FIGURES / "elm_trot_recovery.gif")
render.show_clip(clip)

# %% [markdown]
# ## What differs from the paper, and why
# * **Robot and teacher.** Only the total mass (5.1 kg) and the kinematic structure are published
#   figures; segment lengths, the mass split, servo gains and the knee spring are our estimates (stated in
#   the MJCF). Our open-loop trot is tuned for stability, not speed: about 0.22 m/s against the real
#   robot's 0.76 m/s (a stride of about 0.13 m instead of 0.45 m; larger hip amplitudes tipped our robot
#   over or made the learned gait fail). The learned trot runs at the teacher's speed.
# * **Compliance and the attractor.** A first version of the robot (hip servo gain 20 N m/rad, knee
#   spring 15 N m/rad) learned a stable trot at H = 50, B = 5 in only 5 of seeds 0-9 (2.5 ms physics
#   step) and 13 of held-out seeds 100-119 (1 ms step). Softer hip servos made it much worse (0/10 at
#   10 N m/rad), softer foot contacts too; a stiffer hip servo and a stronger knee spring made it better. The present gains (40 N m/rad, 25 N m/rad) were chosen on
#   the held-out seeds 100-119 (19/20 stable there), never on the reported seeds, and the whole of
#   `data/elm` was regenerated with them. As the paper argues, the body decides how robust the learned
#   attractor is: the same controller, on the same schedule, goes from half to most seeds with the body.
#   The 19/20 was the best of the bodies tried on those seeds, so it overstates the rate; on seeds never
#   used for any choice (300-329, above) it is 25/30.
# * **Power cut.** 1 s of limp servos. Without resistance to back-driving our robot collapsed on its belly
#   and flipped when the power came back; we model the non-back-drivable servo gearboxes as a 1.5 N m
#   friction on the hip and abduction joints while unpowered (our choice). The robot then stands, stops
#   moving, and the controller must restart the cycle from rest. Like the paper we cut once per run;
#   cut at five moments of the gait cycle instead (`elm-cut`), 22 of the 36 controllers that trot the
#   30 s come back from every one, 30 to 33 from any one. The paper does not say how long its power was
#   off, and the length matters (`elm-cutlen`): of the same 36, 35 come back after 0.25 s, 31 after our
#   1 s, 23 after 2 s.
# * **Not every seed works.** The paper reports one working controller per configuration; we run
#   several seeds (W_hidden, noise and jitter) and classify every run. At H = 50, B = 5, 8 of the 10
#   seeds trot stably and come back after the cut; seeds 4 and 9 are *erratic* during the 30 s run
#   (seed 4 stands still for about 3 s and starts again, seed 9 settles into a different cycle). On 30
#   held-out seeds (table above) about five in six work with 10 s
#   stages. 20 s stages make no clear difference (27/30 against 25/30, the intervals overlap): they mend
#   seeds 308, 316, 318 and 329 but break 307 and 312, and 311 fails with both. Most held-out failures are *no
#   return* after the cut. The target, every seed stable, is **not reached**: on this body about
#   one controller in six fails with the paper's schedule, and the 10 reported seeds show that rate, not a
#   bad draw. Changing the training details the paper leaves open (the phase-2 schedule, the phase-2
#   noise, the period's jitter; the sensitivity table above) moves the failures to other seeds but does
#   not remove them, and a servo speed limit stops the robot falling over at the restart without making
#   more seeds come back; nor does taking the knee's dead zone away (a teacher that visits it, or
#   pretensioned knee springs), nor halving the hidden layer's input weights, nor a power cut during
#   training that shows the readout a restart (`elm-cut`: 50-52 of 60 fresh seeds at its best placements
#   against 44, not significant, and 6 of the reported 10 against 9 on the same machine). Nor does where
#   RLS starts (`elm-ridge`, beyond the paper). The paper's P = I is a ridge penalty of 1 on the readout.
#   From P = 1000 I (a ridge of 0.001), 48 of 50 fresh seeds were stable against 38, and all 10 reported
#   seeds were. But on 50 confirmation seeds fixed in advance the two starts are level (44 against 43).
#   What the weak ridge does remove is most erratic and fixed-point failures, leaving *no return*. With a
#   shorter power cut as well (0.25 s; the paper gives no length), 48 of 50 fresh seeds are stable, the
#   closest we come, still short of every seed (`elm-cutlen`, fixed before it was run). Nor does a
#   softer knee, tested the same way on 50 fresh seeds (`elm-knee`): springs half as stiff are level with
#   the MJCF's at the 1 s cut (42 against 43), and reach 46 of 50 with the short cut. The walk
#   (H = 50, B = 12, 30 s stages) is stable in all 5 seeds and moves at about the teacher's speed, and on
#   50 fresh seeds too (`elm-walk`), where the trot on the same seeds is stable on 42 of 50 with the same
#   N = 651. On this body the trot, not the controller, is what fails.
#   Speeds are ground speeds in any direction: the walks turn (already under the open-loop teacher; in
#   walk seed 0 the heading goes from -51° at the start of the run to -125° at its end), so the distance
#   along +x alone would understate them (an earlier version of this notebook measured +x only and
#   wrongly reported three walks as making little progress). Our stability rules
#   (`locolab.gait_eval`) judge the joint cycle, as the paper does, not the speed or the heading.
# * **A seed's outcome rests on the last bits of its floats.** Regenerated on a CPU whose numpy and BLAS
#   kernels differ from those of the machine that wrote `data/elm/`, a run is the same to float32 through
#   normalisation and both training phases, then drifts in the closed-loop run, and some runs change class
#   (stable, erratic, no return) there (`tests/test_elm.py` compares only the training on such a CPU). So
#   "seed 4 fails" is a statement about this machine's arithmetic as much as about the seed's W_hidden. What
#   carries over between machines is the rate, about four or five controllers in five, not the list of
#   seeds.
# * **Minimal values.** The descending search finds a minimum for every seed at H = 12 (B = 8.8 +- 3,
#   below the paper's 16) and at B = 0 (H = 179 +- 38, above the paper's 128 +- 32); the minimal training
#   time at H = 250, B = 0 is found for 3 of 5 seeds only and is longer than the paper's 1.18 s per stage
#   (2 of 5 seeds are stable at 1.18 s, and two seeds fail even at 10 s). The looser "first stable value"
#   reading gives smaller minimal H and training times; the minimal B is the same. From P = 1000 I instead of the paper's I (`elm-ridge`), the minimal H
#   is the paper's (122 ± 42) and the minimal B nearer it (12 ± 6), but the minimal training time is
#   longer (6.0 ± 2.3 s). That is consistent with a ridge that helps short training and holds back long
#   training, on five seeds per grid value.
# * **MSE as a stopping rule.** As the paper argues, runs that end training with a higher MSE fail more
#   often (erratic and fixed-point runs: a median MSE over the last training period 10–15 times that of
#   stable ones, table above), but the ranges overlap, and *no return* runs end training with the MSE of
#   stable ones, so the MSE alone does not predict a single run.
# * **Does N alone decide?** Stability rises with N, as the paper says, up to N ≈ 150, and then stays at
#   about five runs in six (0.6 to 1.0 per cell). An earlier version of this notebook read the band table (3 seeds
#   per map cell then) as "at equal N, buffered controllers do better than memoryless ones". With 10 seeds
#   per cell and memoryless controllers at exactly the buffered cells' N (`equalN`), that difference is no
#   longer detectable: at equal N the buffer's memory is worth about its share of N, as the paper's claim
#   has it. A run shared by two experiments (the trot seeds are the map's H = 50, B = 5 cell) is counted once.
# * **Real time.** Our RLS step (packed symmetric P, BLAS dspmv + dspr) takes about 1.4 ms at N = 2001 on
#   one core of this shared machine; `python -m locolab bench elm` reports the largest N inside the
#   8.2 ms period (the paper's ceiling was N = 651).
