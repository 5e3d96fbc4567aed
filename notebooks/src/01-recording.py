# %% [markdown]
# # 01 · Kinesthetic input: recording and replaying obstacle trajectories (Sec. II, Table I)
#
# Paper: *Using Kinesthetic Input to Overcome Obstacles with Snake Robots* (`../shared/papers/kinesthetic-snake.txt`).
#
# **Claim.** With the motor current limits at zero a snake is easily backdriven while its encoders keep
# reading; a person moving a *master* snake sends its joint angles (about 20 Hz, 60–180 s, 16 joints) to a
# *slave* snake, which so gets over obstacles that gaits could not: a 4x4 beam (3.5 × 3.5 in) and a
# 15.24 cm ledge. Five approaches per obstacle (flop, roll, head-to-tail, tail-to-head, pinch), each recorded
# once and replayed five times: 46 of 49 replays succeed (Table I, its rows).
#
# Here, all in MuJoCo: a 16-module snake in the unified snake's form (`models/mjcf/snake_*.xml`,
# `locolab.snake_robot`), the two worlds (`locolab.snake_worlds`), a master snake at zero current moved by a
# scripted, seeded operator with two hands (`locolab.operator`, `locolab.kinesthetic`), 20 Hz encoder
# stream to the slave, replays with seeded trial variation (`locolab.replay`). Everything is computed by
# `python -m locolab regenerate recording`; this notebook only loads `data/recording/`.

# %% tags=["parameters"]
REGENERATE = False

# %%
import os

os.environ.setdefault("MPLBACKEND", "Agg")
import locolab  # noqa: F401  (selects the offscreen GL backend before mujoco is imported)
import pandas as pd
from locolab import exp_recording as er, figures, kinesthetic_log as kl, logs, paper, replay, tables
from locolab import operator as op, recording_figures as rf, snake_robot as sr, snake_worlds as sw

pd.set_option("display.width", 160)
if REGENERATE:  # a few minutes on one core: 10 recordings, 50 replays
    from locolab import runner
    runner.regenerate("recording", command="notebook 01-recording REGENERATE=True")

# %% [markdown]
# ## The robot and the worlds
#
# Each figure of the robot and where it comes from is written into the MJCF as a comment
# (`models/mjcf/snake_beam.xml`). Diameter and module length are the CMU snake's published form factor;
# mass, torque and speed are **recalled** figures of Wright et al. (ICRA 2012), not checked against the
# stored text (the search did not return that paper's specification table). The servo's stiffness,
# damping, rotor inertia and backdrive friction are our choices. Modules touch the ground over a patch,
# not a line: rolling and torsional friction lengths of 6 and 5 mm (our choice) keep a lifted arch from
# toppling at the slightest tilt, which a perfectly round chain of capsules does.

# %%
# NBVAL_CHECK_OUTPUT
print(f"modules {sr.N_MODULES}, diameter {sr.DIAMETER_M * 100:.1f} cm, module length {sr.MODULE_LENGTH_M * 100:.1f} cm, "
      f"module mass {sr.MODULE_MASS_KG * 1000:.0f} g, total {sr.TOTAL_LENGTH_M:.3f} m")
print(f"joints alternate pitch/yaw, range +-{sr.JOINT_RANGE_RAD:.3f} rad, torque limit {sr.TORQUE_LIMIT_NM} N m, "
      f"speed limit {sr.SPEED_LIMIT_RAD_S} rad/s, encoders {sr.ENCODER_BITS} bit")
print(f"beam {sw.BEAM_SIDE_M * 100:.2f} cm square x {sw.BEAM_LENGTH_M} m; ledge {sw.LEDGE_HEIGHT_M * 100:.2f} cm high, "
      f"{sw.LEDGE_DEPTH_M} m deep; start gap {sw.START_GAP_M * 100:.0f} cm")

# %% [markdown]
# **Fig. 2** — the two worlds and the common start pose: the snake lies on the floor parallel to the
# obstacle's near face, 3 cm from it (the paper's photographs show the start poses; we read them as
# "alongside the obstacle"). Success, from the simulation state after the replay and 2 s of holding the
# last command: *beam* — every module's capsule beyond the beam's far face; *ledge* — during the last
# second the snake touches the ledge and never the floor.

# %%
fig = rf.fig_worlds()
if fig is not None:
    figures.save(fig, "01-fig2-worlds");

# %% [markdown]
# ## Kinesthetic input
#
# *Simultaneous mode* (used for all ten recordings): the master snake's servos have a zero current limit,
# so its joints are backdriven (gearbox damping and static friction hold a shape once let go); the master
# is held by the operator (no gravity on it; some damping of its free motion stands for the grip). The
# scripted operator's two hands each hold a span of eight joints (about half of the master, hand and
# forearm) and twist them toward the intended shape with saturated torque pairs (1.2 N m at most, applied
# to the links as external wrenches, never as joint torques), with 8–12 Hz tremor, drifting misjudgement
# of the angles, re-gripping every 0.25–0.55 s where the shape is most wrong, a drifting tempo (±8 %)
# and 0.2–0.4 s reaction times. With hands of five joints (our first choice) the master followed the
# intent with about 0.2–0.3 rad rms error and most approaches that worked with a perfect master failed
# through it; with eight, about 0.04–0.1 rad.
# The operator watches the slave: when it is over the obstacle they go on for 4 s more (16 s for the
# beam roll, the value its search chose), then stop and hold the shape until at least 60 s (on the ledge they stop at once: going on swings the tail back
# over the edge). The master's 14-bit encoders are sampled at 20 Hz; each sample is
# the slave's command. No trajectory is written as joint angles: the reference *is* the encoder stream.
# The *pre-recorded* mode (one snake records at zero current, is reset, replays) is
# `locolab.kinesthetic.record_prerecorded`; `python -m locolab teleop --obstacle beam` is the interactive
# version (MuJoCo viewer, mouse perturbation).
#
# **Fig. 1** — master and slave at the same moment of a recording.

# %%
fig = rf.fig_master_slave("beam", "tail_to_head", snapshot=1)
if fig is not None:
    figures.save(fig, "01-fig1-master-slave");

# %% [markdown]
# **The approaches.** The snake starts alongside the obstacle, so every approach carries body sections up
# and sideways over it with a travelling wave of lifting (pitch) and sideways (yaw) bends; they differ in
# where the motion starts and how it travels: *head-to-tail* (the kink starts at the head), *tail-to-head*
# (starts at the tail — the paper's bullet repeats "head to tail" by mistake), *pinch* (the middle first,
# then the sides), *roll* (every joint nearly in step — a lag of 0.45 rad per pitch/yaw pair, at
# 0.15 Hz on the beam and 0.3 Hz on the ledge — so the arched body mostly rolls about its own axis; a pure roll, all in step, jams against
# the 9 cm face in our simulation), *flop* (the front is
# raised high and swung toward the obstacle, flopped down onto it, then a wave brings the rest). On the
# ledge, head-to-tail and tail-to-head also begin by raising the section where they start (front, tail)
# and putting it down in 3 s (flop drops it in 0.8 s), then their wave. The ledge *pinch* sets in at the
# middle: the middle pair starts to move, each further pair joins 1.75 s later (the ends 6 s after the
# middle), and once the whole body moves it is a head-to-tail wave (column `start` below). The first
# lift is the middle's (a few cm, 4–5 s into trial 1), but the first part *onto* the ledge is the front
# (7 s), then the middle (9–10 s), the tail last (13 s): a middle-first start, not the paper's middle
# put up first. No motion we tried put the middle onto the ledge first (see the end). The
# numbers of each (tempo, amplitudes, phase lag) were found with `python -m locolab.operator_tuning`
# against the success criterion, on seeds the trials never use; they are in `locolab/operator_tuned.py`.
# On the beam the search kept its first, hand-found candidate for three approaches (flop, head-to-tail,
# tail-to-head), so they share tempo and amplitudes and differ in their phase profile (and flop's
# raise-and-drop). Four pairs (beam roll, ledge roll, ledge pinch, and later beam pinch) went through a
# second, stricter search, because a choice scored on 3 + 6 runs
# did not hold on the trials (beam roll: 6/6 in tuning, 2/5 in the trials): a candidate must get over
# in 7 of 8 seeded replays of its direct run (A) before it is recorded by 3 operator seeds, each live
# run and 2 replays counting (B, of 9); a roll must also turn the body at least 3 times about its own
# axis, and a beam run does not count if the snake went round the beam's end. The scores below were
# earned with the earlier start-pose variation (heading turned about the head, see *Replay trials*); the
# search is not re-run, so they stand as found.

# %%
# NBVAL_CHECK_OUTPUT
print(er.tuning_frame().to_string(index=False))

# %% [markdown]
# Above: the tuned numbers and their tuning scores — A: replays (of 3, or 8 in the stricter search) of
# the intent played directly on the slave; B: live runs plus replays (of 6, or 9) through the whole
# pipeline (two, or three, operator seeds); `-`: the stage was not reached. Below:
# the committed reference recordings (the master's encoder streams) and whether the slave got over the
# obstacle live, while the operator was recording. Like a person, the operator records again (up to 3
# times, new operator seed) when the slave did not get over during the recording; the replay trials
# never enter that choice. `attempts` counts the recordings made.

# %%
# NBVAL_CHECK_OUTPUT
ref_rows = []
for o in kl.OBSTACLES:
    for a in kl.APPROACHES:
        meta = logs.read_metadata(kl.reference_path(o, a))
        t, th = kl.load_reference(o, a)
        p = meta["operator_params"]
        ref_rows.append({"obstacle": o, "approach": a, "samples": len(t), "duration_s": round(float(t[-1]), 1),
                         "rate_hz": round(float((len(t) - 1) / t[-1]), 2), "f_hz": p["f_hz"], "k_rad": p["k"],
                         "attempts": len(meta["attempts"]), "live_success": meta["live_success"]})
refs = pd.DataFrame(ref_rows)
print(refs.to_string(index=False))

# %% [markdown]
# ## Replay trials
#
# Each reference is replayed five times on the slave, each trial with seeded variation of the kinds
# the real robot meets: start pose (heading ±3°, turned about the body's middle; the body's nearest point
# 3 ± 1 cm from the face, ±1 cm along it), friction of every surface (×0.85–1.15), servo response
# (position gain ×0.85–1.15, command latency 0–50 ms). The trial logs hold time, commands, joint
# feedback and every module's accelerometer at 20 Hz, each row the mean over the 50 ms before it (the
# first row, which has no period before it, holds the mean over the first one; it
# used to log the start state's sensor value, about 0: the snake is set down 1 mm above the floor).
# Until this version the heading was turned about the head, which swings the 1 m body's tail by up to
# 5.4 cm, more than the 3 cm gap: six of the 50 trials started with the tail up to 1.7 cm inside the
# obstacle, pushed out by the contact solver in the first step. The trials are re-run with the body's
# middle as the pivot (`replay.start_head_xy`; a test checks that no trial starts in contact with the
# obstacle); Table I's total stayed 37/50 (beam head-to-tail 4 → 5, ledge flop 5 → 4).

# %%
# NBVAL_CHECK_OUTPUT
print("variation magnitudes:", replay.VARIATION)
summary = kl.load_summary()
print(summary.round(3).to_string(index=False))

# %% [markdown]
# **Fig. 3** — reference and feedback of one module over the five trials (the paper shows one trial).

# %%
fig = rf.fig_reference_feedback("beam", "pinch", joint=5)
figures.save(fig, "01-fig3-reference-feedback");

# %% [markdown]
# ## Table I — ours beside the paper's

# %%
# NBVAL_CHECK_OUTPUT
t1 = er.table1_frame()
tables.save(t1, "table1")
print(t1.to_string(index=False))
print(f"total: ours {t1.successes.sum()}/{t1.trials.sum()}, paper {t1.paper_successes.sum()}/{t1.paper_trials.sum()}")
print("approaches with >= 4/5:", ", ".join(f"{r.obstacle}/{r.approach}" for r in t1.itertuples() if r.successes >= 4))

# %% [markdown]
# **Did each approach do what its name says, and did it go over?** From the committed logs: how often
# the body turned about its own axis in trial 1 (the direction of gravity in each module's cross-section,
# from its accelerometer, `replay.axial_turns`; mean over the modules), and on the beam in how many of
# the five trials some module passed the beam's end on the way over (checked on the trial's stored
# snapshots). The success criterion (every module beyond the far face) does not see the way the snake got
# there: on a first, 3 m beam this check found the beam roll and beam pinch snakes travelling along the
# beam and round its end in every trial. The beam is now 20 m long (a roll covers at most ~3.5 m in
# 180 s), so `round the end` must read 0/5 (a test checks it).

# %%
# NBVAL_CHECK_OUTPUT
print(er.motion_frame().to_string(index=False))

# %% [markdown]
# **Every approach at its final pose** (trial 1):

# %%
fig = rf.fig_final_poses(trial=1)
if fig is not None:
    figures.save(fig, "01-final-poses");

# %% [markdown]
# **What each approach looks like** — trial 1, from the start to the moment the operator stopped.

# %%
for o in kl.OBSTACLES:
    for a in kl.APPROACHES:
        fig = rf.fig_filmstrip(o, a, trial=1)
        if fig is not None:
            figures.save(fig, f"01-film-{o}-{a}");

# %% [markdown]
# ## Why a roll alone does not get over: a wheel at a step
# Both rolls fail here (Table I), and every roll our searches found either jams against the face or goes
# over only now and then, writhing against the face until it pops over (see *What differs*). A simple
# bound says why. A body that rolls moves like a wheel; a rigid wheel of radius R, driven at its axle,
# that rolls up a step of height h touches only the edge at the moment it lifts off, so the edge must
# carry its weight: the contact force is vertical, at an angle θ to the edge's normal with
# cos θ = (R − h) / R, and friction must supply μ ≥ tan θ. For h ≥ R no friction will do. The wheels a
# rolling snake can be, with the friction each needs (ours: μ = 0.6, `snake_robot.SURFACE_FRICTION`), and
# the smallest wheel that would climb at μ = 0.6:

# %%
# NBVAL_CHECK_OUTPUT
print(rf.rolling_climb_frame().to_string(index=False))
print("smallest wheel that rolls up at mu = %.1f:" % sr.SURFACE_FRICTION,
      ", ".join(f"{o} R >= {rf.min_climbing_radius(h, sr.SURFACE_FRICTION):.2f} m"
                for o, h in (("beam", sw.BEAM_SIDE_M), ("ledge", sw.LEDGE_HEIGHT_M))))

# %% [markdown]
# The body's own radius is under a third of the beam's height (2.55 of 8.89 cm); the helix the committed roll's wave bends the
# body into (a continuum estimate, `recording_figures.serpenoid_helix_radius`) and even the whole snake
# closed into a hoop would need well over twice our friction on the beam and far more on the ledge. So
# a snake cannot *roll* over either obstacle as a rigid wheel: some part must be lifted onto the top, by
# a change of shape, as the progressions, flops and pinches do. This bound is an idealisation (the body
# is not rigid, and sections still on the ground can push those at the face), so it does not prove that
# no roll can climb; it says that a roll that climbs has to lift, which a nearly in-step rolling wave
# does not. The paper's rolls were a person's; the text does not say what the person did at the face,
# and the rolls that succeeded there (4/4, 4/5) probably had lifting in them that its one-line
# description leaves out.

# %% [markdown]
# ## Data size

# %%
# NBVAL_CHECK_OUTPUT
size_mb = sum(p.stat().st_size for p in kl.data_dir().rglob("*.parquet")) / 1e6
print(f"data/recording: {size_mb:.0f} MB (budget 60 MB)")

# %% [markdown]
# ## What differs from the paper, and why
#
# - **Result.** 37 of 50 replays succeed (paper: 46 of 49). Eight of ten approaches reach at least
#   4/5: beam flop, head-to-tail, tail-to-head, pinch; ledge flop, head-to-tail, tail-to-head, pinch.
#   Not reached: beam roll (0/5) and ledge roll (0/5). On the first, 3 m beam, beam roll scored 2/5 and
#   beam pinch 5/5 by going round the beam's end (found by the motion check above); on the 20 m beam
#   the old beam roll never gets over, and beam pinch was searched again (below) and climbs over it 5/5.
# - **Ledge pinch** (0/5 before) was found by the stricter search (8/8 direct replays, 9/9 through the
#   whole pipeline on its tuning seeds; 5/5 in the trials): the motion sets in at the middle and spreads
#   to the ends, then a head-to-tail wave. **Beam pinch** was searched again in the same space on the
#   20 m beam: its second candidate scored 8/8 and 9/9 and climbs 5/5 in the trials. The first lift is the middle's, but the front is first onto
#   the ledge, the middle next, the tail last — not the paper's "lift up the middle first then the
#   sides" to the letter. A tall arch of the middle (a trapezoid of four-module arms, up to 19 cm) does
#   not stand on its round two-module feet: it topples sideways within seconds, and leant toward the
#   face it falls flat (tried by hand, not kept); raised as a tent against the face its apex reached the
#   edge but slid back off when the sides followed (the first session, by hand).
# - **Rolls.** Rolling does move our snake: the committed beam roll (a lag of 0.45 rad per pair)
#   turns many times about its own axis and rolls sideways — away from the beam and along it (round the
#   end of the first, 3 m beam). Rolling *toward* an obstacle jams against its face: the 5 cm body rolls against a
#   9 cm or 15 cm face without getting up it. The stricter search (`ROBUST_SPACE` in
#   `locolab.operator_tuning`: lags 0.3–0.6, with and without a section put up first; 100–120 candidates
#   per run) found on the beam only fast rolls toward it (0.3 Hz, lag 0.6) that writhe against the face
#   until they pop over — at best 4 of 8 direct replays, short of the 7 needed to be recorded (one of
#   them, recorded by hand through the master, wandered over the beam and back and round its end: not
#   kept) — and on the ledge no roll that got up at all. Waves with a lag of 0.6 that did cross the beam
#   hardly roll (under one turn), so the search does not count them as rolls. Run again on the 20 m
#   beam (40 candidates), it found the same: at best 4 of 8. Both roll rows keep the first search's
#   numbers (the beam roll's tuning score in the table above was earned on the 3 m beam, by going round it). The paper's rolls were a person's; what they did at the face we cannot tell
#   from the text.
# - **Fragile climbs.** The
#   ledge climbs are dynamic (the body is flung up within a few seconds) and fragile: ledge flop's first
#   recording failed live, its second replays 4/5; two ledge approaches whose tuning scores were 0 gave
#   recordings that replay 4/5. How well a recording replays depends on the recording as much as on
#   the approach.
# - **Start pose.** The paper shows its start poses only in photographs; we put the snake alongside the
#   obstacle. With it lying across the obstacle (head toward it) we found no open-loop motion that kept
#   the body upright while lifting the front: a pitch-only snake rolls onto its side within seconds.
# - **Approaches are wave families.** Our operator's intents are travelling pitch/yaw waves whose phase
#   profile encodes where the motion starts (head, tail, middle, everywhere at once) plus, for *flop*, a
#   raise-and-drop of the front, and for the ledge pinch a middle-first onset. A person's motions are
#   surely less regular. *Roll* uses a small phase lag (not a pure roll): a pure roll cannot get a 5 cm
#   body over a 9 cm face.
# - **The operator is a model**: two hands with saturated torque pairs, tremor, misjudgement and tempo
#   drift; the master is weightless (held). Its parameters are our choices, not measurements of a person.
# - **Robot figures** partly recalled (mass, torque, speed; see above); the servo model is ours; contact
#   patch friction (rolling 6 mm, torsion 5 mm) is a modelling choice that matters for stability.
# - **Trials** differ by the seeded variation above; the paper's differed by whatever the lab did. The
#   paper's beam/roll row has 4 trials; we ran 5 everywhere.
# - Replays play a recording at its own pace (1×, in simulated time) like the paper's; the replay code
#   accepts a speed-up (`speedup=`).
#   Replay speed: `python -m locolab bench recording` (target ≥ 50× real time on one core).
