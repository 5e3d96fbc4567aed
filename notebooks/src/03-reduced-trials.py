# %% [markdown]
# # 03 — Testing reduced trajectories (kinesthetic paper, Section IV: Table II, Fig 5)
#
# **Claim (paper).** Replaying the piecewise-linear reductions of the recorded trajectories (threshold
# 0.004 rad² per joint) succeeds at least as often as replaying the originals (Table II: three
# obstacle/approach pairs, 5 trials each), and the refined ("optimized") reduction ends in a pose closer
# to the original's than the plain reduction: fewer modules overhang the ledge (Fig 5).
#
# **Ours.** `python -m locolab regenerate reduced-trials` loads the keyframe files of notebook 02
# (`data/reduction/*.json`, both variants) as the commanded-angle source Θ̂(t) and replays them on the
# slave snake in MuJoCo with exactly the original replays' settings (notebook 01): the same duration and
# the same five trial seeds, hence the same start-pose, friction, servo-gain and latency variation. The
# "original" column is the recording experiment's own replays. We replay all ten recordings, not only the
# paper's three.

# %% tags=["parameters"]
REGENERATE = False

# %%
import locolab
from locolab import exp_reduced_trials as rt, figures, paper, tables

if REGENERATE:
    from locolab import runner
    runner.regenerate("reduced-trials")
t2 = tables.build("table2")
tables.save(t2, "table2")

# %% [markdown]
# ## Table II — successes/trials, ours beside the paper's
# The paper's numbers stand in the `paper_*` columns of its three rows; the other seven rows go beyond it.

# %%
# NBVAL_CHECK_OUTPUT
cols = ["obstacle", "approach"] + [f"{v}_{k}" for v in ("original", "reduced", "refined") for k in ("successes", "trials")]
print(t2[cols + ["paper_original", "paper_reduced", "paper_refined"]].to_string(index=False))
tot = t2[[c for c in cols if c.endswith(("successes", "trials"))]].sum()
print("\ntotal: " + ", ".join(f"{v} {tot[v + '_successes']}/{tot[v + '_trials']}" for v in ("original", "reduced", "refined")))

# %% [markdown]
# ## Fig 5 — final pose of "head to tail" onto the ledge: original, reduction, refined reduction
# Counted: links (the 17 rigid bodies between and beyond the 16 joints) whose centres end off the ledge's
# top (behind its near face), in trial 1.

# %%
fig = rt.fig5("ledge", "head_to_tail", trial=1)
if fig is not None:
    figures.save(fig, "03-fig5-final-poses");

# %%
# NBVAL_CHECK_OUTPUT
df = rt.load()
over = df[df.variant.isin(rt.VARIANTS)].groupby(["obstacle", "approach", "variant"]).overhang_modules.mean().unstack()
orig = {(o, a): rt.original_overhang(o, a)[0] for o, a in over.index}
over.insert(0, "original (trial 1)", [orig[i] for i in over.index])
print("links (of 17: rigid links between the 16 joints, half-links at the ends) off the obstacle's top at the end "
      "(reduced/refined: mean over 5 trials)")
print(over.round(1).to_string())

# %% [markdown]
# ## The paper's 10× replay remark
# The paper (Sec. III): the replays ran in real time, but "a speedup factor of 10x was attempted a number
# of times and presented no issues". We replay every original reference 2, 5 and 10 times faster, with the
# same five trial seeds as the real-time replays, and judge the end state as always
# (`python -m locolab table replay-speedup`):

# %%
# NBVAL_CHECK_OUTPUT
sp = tables.build("replay-speedup")
tables.save(sp, "replay-speedup")
print(sp.to_string(index=False))
print("\ntotal: " + ", ".join(f"{x}x {sp[f'successes_{x}x'].sum()}/{sp[f'trials_{x}x'].sum()}" for x in (1, 2, 5, 10)))

# %% [markdown]
# Why: every joint servo is limited to 3 rad/s (notebook 01's robot; a figure we recalled, not verified).
# The recordings already reach that in their fastest moments at 1×; the table gives, per recording, the
# joint speed the fastest joint exceeds in 1 % of the samples and the speed-up at which that hits the limit:

# %%
# NBVAL_CHECK_OUTPUT
print(rt.reference_speed_frame().round(2).to_string(index=False))

# %% [markdown]
# So in our simulation a 10× replay is not "no issue": at 5× and 10× the commanded joint speeds are several
# times what the servos can follow, and nothing climbs except one of the five 10× beam rolls — a roll that
# fails at 1× and 2×, so more likely a lucky end state than a working climb. At 2× the quasi-static beam
# climbs still work (beam head to tail 3/5, the others 5/5), although their fastest moments already exceed the limit, while the dynamic ledge
# climbs fail — except ledge pinch, the one recording whose 99th-percentile joint speed stays under the
# limit at 2×. That is a correlation over ten recordings, not a proof of the cause: the beam climbs pass
# the limit at 2× as well and still get over. The paper's remark may mean that its software pipeline handled 10×, or
# its servos may be faster than the 3 rad/s we use; it gives no success counts for fast replays.

# %% [markdown]
# ## Beyond the paper: ledges of other heights
# The paper hopes (Sec. III) "to generalize these joint angle trajectories so that they can adapt to a
# wider range of obstacles – ledges at different heights, for example", and leaves it there.
# `python -m locolab regenerate ledge-heights` replays each ledge recording of notebook 01 (made on the
# 6 in ledge) on ledges 3 to 9 in high (7.6 to 22.9 cm, in 0.5 in steps) with Table I's five trial seeds:
# unchanged, and with every pitch joint's angle (the joints that lift) scaled by 0.8 to 1.25, the simplest
# one-number adaptation. A second variant asks whether the operator's *intent* carries over where the
# recording does not: on each height the scripted operator records the approach anew (the same intent
# numbers, tuned on 6 in, and the same recording seeds; the person now waits until every module is above
# *this* ledge), and the new recording is replayed five times there. At 6 in and scale 1 both variants are
# Table I's ledge trials again, outcome for outcome (`tests/test_exp_ledge_heights.py`). Roll, which gets
# onto no ledge here (notebook 01's wheel bound: even the 3 in ledge is three body radii high), is
# replayed unscaled only and not re-recorded.

# %%
from locolab import exp_ledge_heights as lh
lt = tables.build("ledge-heights")
tables.save(lt, "ledge-heights");

# %%
# NBVAL_CHECK_OUTPUT
print("successes/trials per ledge height (in); highest_4of5_in: the highest ledge climbed in >= 4 of 5")
print(lt.to_string(index=False))

# %%
fig = lh.plot_heights()
figures.save(fig, "03-ledge-heights");

# %% [markdown]
# Final poses of trial 1 of ledge pinch, the 6 in recording replayed unchanged:

# %%
fig = lh.final_poses("pinch", [4.0, 6.0, 7.0, 8.0])
if fig is not None:
    figures.save(fig, "03-ledge-heights-pinch");

# %% [markdown]
# The re-recordings: how many recordings the operator needed on each height (up to 3, as in notebook 01:
# a person records again when the slave did not get up during the recording) and whether the last one got
# the slave up live:

# %%
# NBVAL_CHECK_OUTPUT
rec = lh.recordings()
print(rec.pivot(index="height_in", columns="approach", values="recordings").to_string())
print("\nlive success of the last recording:")
print(rec.pivot(index="height_in", columns="approach", values="live_success").to_string())

# %% [markdown]
# What the heights show (the table and the figure above; "climbs" means at least 4 of 5 trials):
# - **A recording transfers over a band of heights, mostly below the one it was made on.** Unchanged,
#   flop climbs every ledge from 3 to 6 in, head to tail 3 to 7 in, pinch 3 to 7.5 in. Tail to head,
#   the least robust recording, climbs only at 6 and 6.5 in, so a lower ledge is not always easier for a
#   motion tuned to a higher one. Nothing climbs 8.5 in or more, and roll climbs nothing.
# - **One number of adaptation helps some motions and ruins others.** Scaling the lift moves the ceiling for
#   two approaches: flop with its pitch angles × 1.1 climbs up to 7 in, and pinch × 0.9 climbs 8 in
#   (5/5), the highest ledge any replay climbs. No scale helps across the board. Pinch × 1.25 fails even
#   the 3 in ledge (0/5), and × 0.8 ruins flop and head to tail. So the lift is a per-approach, per-height
#   parameter that has to be searched, as the paper's proposed optimization would; it is not a gain that
#   follows the height.
# - **Re-recording with the same intent does not raise the ceiling.** Recorded anew on each height, the
#   operator's motions climb about the same band as the 6 in recording replayed unchanged: pinch up to
#   7.5 in, head to tail 7 in, tail to head 6.5 in, flop 6 in. Flop dips at 5 to 5.5 in (1/5, 0/5): there
#   the new recording gets the slave up live, but its replays mostly fail. From 8 in (7.5 in for flop and tail to head) no recording gets
#   the slave up live, even after three tries. What limits the height is the intent, the shapes the
#   search of notebook 01 tuned on the 6 in ledge, not the recording of it. A higher ledge needs a new
#   intent: new shapes and timing, or the optimization the paper proposes.
# - Outcomes at the edge of a band are sensitive. Rounding a reference to float32 (about 1e-8 rad) changes
#   the outcome of some edge trials, so these replays restore each file to the exact 14-bit encoder
#   stream it was recorded as (`lh.as_recorded`). That is also why, at 6 in, they reproduce Table I trial
#   for trial. With 5 trials per cell, a count at a band's edge is a coarse estimate.

# %% [markdown]
# ## Beyond the paper: a gap
# The paper's last section lists the obstacles to come: "Other obstacles we will investigate include those
# commonly found in USAR scenarios, such as gaps, narrow conduits, pipe junctions, etc." Here is the first
# of them. The gap is a trench across the snake's way, where the beam lay: two platforms with tops at floor
# level, 2 to 20 cm apart and 30 cm deep, so a module that falls in stays in. The snake starts as it starts
# before the beam, 3 cm from the near edge, and a run succeeds as a beam run does: every module ends up
# beyond the far edge. `python -m locolab regenerate gaps` runs three variants of the beam's five
# approaches, each with Table I's five beam trial seeds (the same start-pose, friction and servo variation):
# - **replayed**: the beam recordings of notebook 01, unchanged;
# - **re-recorded**: the scripted operator records again on every width, with the beam's intent numbers
#   and recording seeds, now waiting for the tail past *this* gap's far edge;
# - **tuned**: the intent searched anew over the gaps. The search space is the beam's intent family with
#   higher lifts and wider swings: 20 candidates in a seeded order, the beam's own numbers first. Each
#   candidate goes the trials' own way on a 6, a 10 and a 14 cm gap: the operator records it through the
#   master (again, up to three times, while the slave did not get over live), and that recording is
#   replayed twice, on tuning seeds that no trial uses: a score of 0 to 6. The first with a full score
#   (else the best, the first of equals) is then recorded and replayed on every width, as for
#   re-recorded. Two earlier searches were dropped: one scored on the 14 cm gap alone scored 0 for all 30
#   candidates of every approach, and one that scored a single recording's live outcome and one replay,
#   without the retries, scored the beam's flop numbers 0 of 6 though they cross 10 cm in 5 of 5 trials.
#   Roll is not tuned: a rolling body is a wheel of the body's radius.
#
# A trial succeeds when every module ends beyond the far edge and none is down in the trench. The world is
# larger than any motion travels: the platforms reach 24 m either side and the trench is 60 m long, so
# that the far side can be reached only across the gap. An earlier world, 20 m long with 6 m platforms,
# let a fast tuned tail to head travel 11 m sideways round the trench's end; `left_platforms` below
# checks that no trial leaves the platforms now.

# %%
from locolab import exp_gaps as eg
gt = tables.build("gaps")
tables.save(gt, "gaps");

# %%
# NBVAL_CHECK_OUTPUT
print("successes/trials per gap width (cm); up_to_cm: every gap up to this one crossed in >= 4 of 5;")
print("widest_4of5_cm: the widest crossed in >= 4 of 5; fell_in: trials that ended with a module in the")
print("trench; left_platforms: trials whose head ended off the platforms")
print(gt.to_string(index=False))

# %%
fig = eg.plot_gaps()
figures.save(fig, "03-gaps");

# %% [markdown]
# The intents chosen on the gaps beside the beam's (`candidates`: how many the search tried;
# `best_score`: the best score, of 6):

# %%
# NBVAL_CHECK_OUTPUT
print(eg.tuned_params().to_string(index=False))

# %% [markdown]
# Final poses of trial 1 of flop, the beam recording replayed over 10, 12 and 14 cm, and of pinch,
# recorded anew, over 14 and 20 cm (trial 1 of pinch crosses every width):

# %%
fig = eg.final_poses("flop", [10, 12, 14])
if fig is not None:
    figures.save(fig, "03-gaps-flop");

# %%
fig = eg.final_poses("pinch", [14, 20], variant=eg.RERECORDED)
if fig is not None:
    figures.save(fig, "03-gaps-pinch");

# %% [markdown]
# What the gaps show ("crosses" means at least 4 of 5 trials):
# - **The beam's motions carry over to narrow gaps, and they fall in.** Unchanged, the beam recordings
#   cross every gap up to 10 cm (flop), 6 cm (head to tail, tail to head) or 2 cm (roll); pinch is uneven
#   (3 to 4 of 5 from 2 to 12 cm). Wider, the failure is the trench: every failed flop trial ends with a
#   module in it, and 40 of roll's 50 trials do. A module is 5.1 cm across: roll, a wheel of the body's
#   radius, drops into the 4 cm gap already. The motions that keep part of the body on each side while
#   the rest moves cross gaps about two diameters wide.
# - **Recording again with the same intent changes little, except for pinch.** Flop, head to tail, tail
#   to head and roll cross the same widths as their beam recordings. Pinch recorded anew crosses 12 cm in
#   5 of 5 and 14 to 20 cm in 2 to 3 of 5 (10 cm in 3 of 5), the only approach that gets over anything
#   wider than 12 cm.
# - **A small search finds wider swings for two approaches, and shows how noisy it is.** The best
#   candidates scored 2 to 5 of 6. For head to tail and tail to head the search chose a wider sideways
#   swing (yaw amplitude 1.0 and 1.2 rad against the beam's 0.7); that swing crosses every gap up to 10
#   cm, where their beam intents stop at 6 cm. Tail to head's swing is also a fast sideways gait: over the
#   wide gaps it travels up to 13 m along the trench before its recording ends, which is why the world is
#   60 m long. For flop the search chose worse numbers than the beam's (on the tuning seeds 2 of 6 against
#   the beam numbers' 1 of 6, which the table does not show: its best_score is each search's best, on
#   both rows; on the trial seeds it crosses up to 4 cm, against 10): six replays, from three
#   recordings, are still too few to rank candidates whose outcome turns on the operator's recording.
#   Pinch kept its beam numbers (5 of 6, the best).
# - So up to about 10 cm, two body diameters, the beam's approaches transfer to a gap, and their intent
#   family, searched, crosses there. Beyond 12 cm nothing in this family crosses reliably on the trial
#   seeds. Wider gaps need another motion, not another setting of these.

# %% [markdown]
# ## Beyond the paper: how far from the start pose does a recording still climb?
# The paper's future work (Sec. VI) is to optimise the reduced trajectories "to improve robustness …
# (especially with respect to initial position relative to the obstacle)". Before one optimises, one
# needs to know how robust they are. `python -m locolab regenerate start-offsets` replays every recording
# (`original`, the stream as recorded) and its refined reduction (`refined`, Table II's last column) from
# start poses moved away from the common one: the body's nearest point 1 to 12 cm from the face (the
# common pose: 3 cm), and the body turned by ±5, ±10 and ±20° about its middle at the 3 cm gap (+: the
# head end nearer the face). Each condition uses Table I's five trial seeds, whose own variation (±1 cm,
# ±3°, friction, servo) comes on top, so the common pose is Table I and Table II again, trial for trial
# (`tests/test_exp_start_offsets.py`). `gaps_4of5_cm` and `yaws_4of5_deg` give the unbroken range around
# the common pose in which at least 4 of 5 trials climb ("-": not even the common pose does).

# %%
from locolab import exp_start_offsets as so
st = tables.build("start-offsets")
tables.save(st, "start-offsets");

# %%
# NBVAL_CHECK_OUTPUT
print("successes/trials per start gap (cm, heading 0) and heading (deg, gap 3 cm)")
print(st.to_string(index=False))

# %%
fig = so.plot_offsets(variant="original")
figures.save(fig, "03-start-offsets-original");

# %%
fig = so.plot_offsets(variant="refined")
figures.save(fig, "03-start-offsets-refined");

# %% [markdown]
# Final poses of trial 1 of ledge flop (the recording) put down 1, 3, 5 and 9 cm from the face. From 5 cm
# on, the throw lands the front on the ledge but leaves the rear on the floor against the face:

# %%
fig = so.final_poses("ledge", "flop", [1.0, 3.0, 5.0, 9.0])
if fig is not None:
    figures.save(fig, "03-start-offsets-ledge-flop");

# %% [markdown]
# What the start poses show:
# - **On the beam the climbs hardly care where the snake is put down.** The four beam climbs that work
#   get over in at least 4 of 5 trials from nearly every start pose tried (65 to 69 of 70 replays each):
#   flop from 1 to 9 cm (2/5 at 12 cm), head to tail from 3 to 12 cm (3/5 at 2 cm, 4/5 at 1 cm), tail to
#   head and pinch from 1 to 12 cm, and all of them at every heading from −20 to +20°, except pinch turned
#   +20° (head end nearer the face: 0/5). Quasi-static crawling forgives a misplaced start.
# - **On the ledge the dynamic climbs want their start pose.** Ledge flop climbs at 4 of 5 only from 1 to
#   3 cm and straight (2/5 at −5°, 3/5 at +5°; 21 of 70 replays in all). Head to tail does not mind the
#   gap (4/5 at every gap but 5 cm, 3/5) but does mind the heading: 4/5 from −10 to +5°, 0/5 at ±20°. Tail
#   to head climbs at 4 of 5 at the common pose but not at 1, 2 or 4 cm (3/5), then 5/5 at 5 and 7 cm,
#   2/5 at 9 cm and 5/5 at 12 cm: its success is no smooth function of the start, so no single tolerance
#   describes it. Ledge pinch, the one ledge climb that is not a throw, climbs 70 of 70: from
#   every gap and heading, recorded and refined.
# - **Rolls climb from no start pose**, on either obstacle, recorded or refined (0 of 280): moving the snake
#   nearer, farther or turned does not get round the wheel bound of notebook 01.
# - **The refined reductions trade robustness differently.** On the beam they are about as robust as the
#   recordings (pinch refined climbs at +20° too, 5/5; tail to head refined fails there, 0/5). On the ledge
#   refined head to tail climbs from no start pose (0 of 70) and refined tail to head in 28 of 70, but
#   refined flop, weaker than the recording at the common pose (3/5 against 4/5), climbs more often away
#   from it (37 of 70 against 21; 5/5 at 9 cm). A reduction's score at one start pose says little about
#   its robustness.
# - So the optimisation the paper proposes has most to gain on the ledge, and the start pose is a
#   parameter it must include. With 5 trials per cell, a 3/5 beside cells of 5/5 is within the noise of
#   the count; the totals over 70 replays are the firmer numbers.

# %% [markdown]
# ## Beyond the paper: buying robustness with one optimised number
# The paper proposes to optimise the reduced parameters for robustness to the start pose; the smallest
# such optimisation is a grid search over one number. `python -m locolab regenerate robust-lift` takes
# the three ledge throws (flop, head to tail, tail to head: the fragile rows above) and searches their
# lift scale (every pitch joint's angle times 0.9 to 1.3, as for the ledge heights), scoring each scale
# by its successes over all 14 start poses above on 3 tuning seeds that no committed trial uses. The best
# scale (ties: the one nearest 1) is then replayed from the same 14 start poses with Table I's five seeds,
# beside the recording's own row of the table above.

# %%
from locolab import exp_robust_lift as rlift
lift = tables.build("robust-lift")
tables.save(lift, "robust-lift");

# %%
# NBVAL_CHECK_OUTPUT
print("tuning: successes over 14 start poses x 3 tuning seeds per lift scale; then the chosen scale and the")
print("recording on Table I's seeds: at the common pose and over all 14 start poses")
print(lift.to_string(index=False))

# %%
fig = rlift.plot_lift()
figures.save(fig, "03-robust-lift");

# %% [markdown]
# What one optimised number buys:
# - **Flop: more than twice as robust.** The search picks a lift of × 1.2 (31 of 42 tuning replays,
#   against 16 for the recording). On Table I's seeds it climbs from 49 of the 70 start poses × trials,
#   against the recording's 21, and 5/5 at the common pose (recording 4/5): at least 4 of 5 from 3 to 9 cm
#   and from −10 to +5°, where the recording managed only 1 to 3 cm and 0°. It still fails at ±20° (0/5) and
#   is uneven at 2 cm (2/5).
# - **Head to tail and tail to head: the recording is already the best.** For both, × 1 wins the tuning (25
#   and 42 of 42), so the optimisation changes nothing. One number does not fix every motion; what limits
#   these two is not how high they lift.
# - The tuning seeds are few (3 per start pose) and kinder than the trials: tail to head scores 42/42 in
#   tuning and 56/70 on Table I's seeds. The choice was made on the tuning seeds alone and the Table I
#   seeds only judge it, so the flop gain is not fitted to the trials it is measured on.

# %% [markdown]
# ## What we find
# On the beam, where the motions are slow and quasi-static, the reductions replay as well as the originals
# (beam flop 5/5 original, 4/5 reduced, 5/5 refined; the paper: 4/5, 5/5, 5/5). On the ledge our climbs are
# dynamic: the snake throws its front up and the timing of that throw matters, and the reductions, within
# 0.004 rad² per joint, lose it — ledge flop falls from 4/5 to 0/5 (reduced) and 3/5 (refined), ledge head to
# tail from 4/5 to 0/5 and 0/5. So the paper's "no decrease in success" does not carry over to these climbs,
# and a refined reduction, though closer in the mean-squared sense (notebook 02), is not always the one
# whose end pose is closer (Fig 5 above). Ledge pinch, which climbs since the stricter operator search
# of notebook 01 (5/5), is the exception on the ledge: its reductions climb 5/5 and 5/5 as well. The
# rolls, which never get over their obstacle in notebook 01, do not climb reduced either.
# Beyond the paper, on ledges of other heights: the recordings climb a band of heights, mostly below
# the 6 in they were made on, up to 7.5 in for pinch. One lift scale extends that band to 8 in for pinch,
# but not for every approach. Recording again with the same intent does not raise the ceiling. From
# other start poses: the beam climbs forgive nearly every start 1 to 12 cm from the face and turned up to
# ±20° (65 to 69 of 70 replays each; flop fails at 12 cm, head to tail at 2 cm, pinch turned +20°); the
# ledge throws do not (flop wants the common gap and heading, head to tail the heading, tail to head's
# outcome jumps from one gap to the next), and ledge pinch climbs from every start pose tried. One
# optimised number, the lift scale searched on tuning seeds, makes ledge flop climb from 49 of 70 start
# poses × trials instead of 21; for the other two ledge throws the recording's own scale is the best.
# Over a gap, the paper's first obstacle of future work: the beam's approaches cross gaps up to 2 to 10 cm
# (flop 10, head to tail and tail to head 6, roll 2); recorded anew, pinch crosses 12 cm and sometimes
# 20; a small search widens head to tail's and tail to head's swing and brings them to 10 cm, and
# nothing crosses 14 cm or more reliably.
#
# ## What differs from the paper, and why
# - Our recordings come from a simulated operator on a simulated master (notebook 01), so their "noise" is
#   the operator model's tremor and the master's dynamics, not a person's hand; the paper's hypothesis that
#   reduction helps by removing that noise can only be tested against the noise our model puts in.
# - The replays are deterministic given the seed, so a difference between columns is caused by the
#   commanded trajectory alone: each trial of a row meets the same perturbations in all three columns.
