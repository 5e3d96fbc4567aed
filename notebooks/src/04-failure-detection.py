# %% [markdown]
# # 04 — Detecting controller failure (kinesthetic paper, Section V: Figs 6–7)
#
# **Claim (paper).** The first module's accelerometer, averaged over a 5-sample window and compared
# with a low-pass filtered *successful* baseline trial of the same approach, separates failed from
# successful replays: the magnitude of the difference crosses a fixed threshold in failed trials, well
# before the replay ends (Fig 6: ledge, roll, baseline trial 2, failed trial 3, success 4; Fig 7).
#
# **Ours.** The same detector (`locolab.failure_detection`) on the replay trials that notebook 01 logged
# from the MuJoCo physics (every module's accelerometer, averaged over each 50 ms logging interval,
# 20 Hz). The baseline of an approach is its first successful trial; the baseline filter is a zero-phase
# 2nd-order Butterworth at 1 Hz (the paper does not state its filter). The error signal is causal: it
# could run on the robot during the replay.

# %% tags=["parameters"]
REGENERATE = False
THRESHOLD_M_S2 = 8.0   # detection threshold on the error magnitude
MODULE = 0             # the head module, as in the paper

# %%
import matplotlib.pyplot as plt
import numpy as np

import locolab
from locolab import failure_detection as fd, figures, kinesthetic_log as kl, paper, tables

if REGENERATE:
    from locolab import runner
    runner.regenerate("recording")
summary = kl.load_summary()
errors = fd.trial_errors(summary, module=MODULE)
evaluation = fd.evaluate(summary, errors, THRESHOLD_M_S2)

# %% [markdown]
# ## Which trials failed
# Detection needs a successful baseline and at least one other trial of the same approach. These are the
# replay outcomes of notebook 01 (Table I), counted per approach:

# %%
# NBVAL_CHECK_OUTPUT
counts = summary.groupby(["obstacle", "approach"], sort=False).success.agg(["sum", "count"])
print(counts.rename(columns={"sum": "successes", "count": "trials"}).to_string())

# %% [markdown]
# ## Fig 6 — accelerometer of the first module, baseline against a failed and a successful trial
# We take the approach with both a failed and a second successful trial, preferring the paper's
# (ledge, roll). Neither roll succeeds in any trial here (Table I), so there is no roll baseline and the
# pair printed below is another approach's.

# %%
pair = fd.example_pair(summary)
print(pair)
fig = fd.plot_fig6(pair, module=MODULE)
figures.save(fig, "04-fig6-accelerometer");

# %% [markdown]
# ## Fig 7 — error magnitude against the threshold

# %%
fig = fd.plot_fig7(pair, errors, THRESHOLD_M_S2)
figures.save(fig, "04-fig7-error");

# %% [markdown]
# ## Every trial at the threshold
# Per trial: the maximum error over the replay and the first time it crosses the threshold.

# %%
# NBVAL_CHECK_OUTPUT
tables.save(evaluation, "failure-detection")
print(evaluation.round(2).to_string(index=False))
c = fd.confusion(evaluation.max_error_m_s2, ~evaluation.success, THRESHOLD_M_S2)
print(f"\nthreshold {THRESHOLD_M_S2} m/s^2: {c['true_alarms']}/{c['failures']} failures detected, "
      f"{c['false_alarms']}/{c['successes']} successful trials flagged")

# %% [markdown]
# ## Beyond the paper: the threshold's trade-off, head module against all 16 modules
# The paper sets one threshold by eye and suggests using more modules (Section V). Sweeping the threshold
# gives the detection/false-alarm trade-off for the head alone, for the mean error over all 16 modules, and
# for the head with the running trial also low-passed at 1 Hz (tilt only, since the paper argues that
# failure shows as a change of pitch or roll).

# %%
detectors = {"head module (paper)": errors,
             "all 16 modules": fd.trial_errors(summary, module="all"),
             "head, tilt only (1 Hz)": fd.trial_errors(summary, module=MODULE, trial_cutoff_hz=1.0)}
evaluations = {k: fd.evaluate(summary, e, THRESHOLD_M_S2) for k, e in detectors.items()}
fig = fd.plot_roc(evaluations)
figures.save(fig, "04-failure-detection-roc");

# %%
# NBVAL_CHECK_OUTPUT
for name, ev in evaluations.items():
    best = fd.best_separation(ev)
    print(f"{name:24s} failures' max error {ev[~ev.success].max_error_m_s2.min():5.1f}..{ev[~ev.success].max_error_m_s2.max():5.1f}"
          f"  successes' {ev[ev.success].max_error_m_s2.min():5.1f}..{ev[ev.success].max_error_m_s2.max():5.1f} m/s^2;"
          f"  best threshold {best['threshold']:.1f}: {best['true_alarms']}/{best['failures']} detected, "
          f"{best['false_alarms']}/{best['successes']} false alarms")

# %% [markdown]
# ## Explore the threshold
# Move the slider to see the error signals of the Fig 6 trials against another threshold (needs a live kernel;
# the static output shows the default).

# %%
fd.threshold_explorer(pair, errors, THRESHOLD_M_S2)

# %% [markdown]
# ## Beyond the paper: closing the loop — detect on-line, rewind, try again
# The paper's future work (Sec. VI, item 4) is to "extend the failure detection scheme to close the loop and
# apply corrective action in real-time". Three failures at the common start pose (above) are too few to judge
# a detector, let alone a correction, so the `recovery` experiment (`locolab.exp_recovery`) replays each
# recording from notebook 03's 14 start poses (8 gaps, 6 headings), where the ledge throws often fail:
# - the same detector runs on-line during the replay (head module, 5-sample mean against the approach's
#   Table I baseline trial low-passed at 1 Hz; a test checks that it gives this notebook's error signal);
# - each approach's threshold is the one with the most correct decisions on 3 *tuning* seeds per pose that no
#   trial uses, and is then fixed for Table I's five seeds per pose ("open": the same 70 replays per approach
#   as notebook 03's start-offsets, now watched by the detector);
# - the corrective action is the simplest an operator has: on detection, play the recording backwards for
#   5 s of recording time, then forward again (at most twice per trial: "closed"); and once more with a single
#   rewind ("once"), so that whatever the detector does after a rewind cannot matter.
#
# The rolls have no successful trial, hence no baseline, and are left out. Each row: 42 tuning replays, then
# 70 replays in each other phase.

# %%
# NBVAL_CHECK_OUTPUT
from locolab import exp_recovery

rec = exp_recovery.recovery_table()
tables.save(rec, "recovery")
print(rec.iloc[:, :7].to_string(index=False))
print()
print(rec.drop(columns=rec.columns[2:7]).to_string(index=False))

# %% [markdown]
# Off the common pose the detector does its job on the ledge: with thresholds fixed on other seeds it flags
# 84 of the 87 ledge failures and 23 of the 193 ledge successes, 14 of those the pinch's (its tuning seeds had
# no failure, so its threshold sits just above their errors). On the beam 7 of the 13 failures go unseen: their
# largest errors lie among the successes'. Each dot below is one open-loop replay's largest error:

# %%
fig = exp_recovery.plot_errors()
figures.save(fig, "04-recovery-errors");

# %% [markdown]
# The rewind, though, rescues nothing, and a false alarm it acts on often costs a success. After a rewind
# the detector fires again almost always, and mostly *before* the replay is back at the recording time where
# it first fired. The trials whose outcome a rewind changed:

# %%
# NBVAL_CHECK_OUTPUT
r = exp_recovery.redetections()
print(f"acted on: {r['acted_on']} trials; flagged again after a rewind: {r['flagged_again']}, "
      f"{r['before_first_time']} of them before the replay was back where it first fired; "
      f"median {r['median_s_after_rewind']:.2f} s after the rewind ended")
changed = exp_recovery.changed_trials()
print(changed.to_string(index=False))

# %%
ex = changed.iloc[0]       # the first trial a rewind changed: open loop, closed loop, one rewind
fig = exp_recovery.final_poses(ex.obstacle, ex.approach, ex.gap_cm, ex.yaw_deg, int(ex.trial))
if fig is not None:
    figures.save(fig, "04-recovery-changed");

# %% [markdown]
# **Reading.** Playing the joints backwards does not take the body back. Stepping back along the recording
# undoes the joint angles, not the slides and turns of the body over the ground and the ledge on the way; the
# replay starts again from elsewhere and deviates from the baseline sooner than the first time (the detector
# fires again, above). A single rewind, with no second firing to act on, does no better: neither rescues any
# of the 100 failures, and of the 24 successes a false alarm sends back, up to two rewinds lose 10 and one
# rewind loses 8 (the two ledge pinches come back). So the correction fails, not the detector. One that
# works needs what the recorded climb does not contain: a motion that moves the body relative to the obstacle
# (back off and approach again), and a reference for the state after a correction — this detector compares
# with the baseline at the same recording time, which the corrected replay no longer shares.

# %% [markdown]
# ## What differs from the paper, and why
# - The paper's trials ran on the real robot; ours replay the recorded trajectories in MuJoCo with seeded
#   variation of start pose, friction and servo response (notebook 01), so our failures come from the
#   simulated physics, and their number depends on how often our replays fail.
# - The paper's low-pass filter and threshold are not stated: we use a 1 Hz Butterworth and show the whole
#   threshold sweep instead of one hand-picked value; "best threshold" above is picked on these same trials,
#   so it is an upper bound on what a threshold fixed in advance would do.
# - Recovery (beyond the paper): the paper proposes closing the loop but not how; the rewind-and-retry is our
#   choice of the simplest corrective action, the start poses are notebook 03's, and the thresholds are chosen
#   per approach on tuning seeds. The detector acts one 20 Hz tick after the sample that crossed the threshold.
#   Renders follow the snake, so the three final poses above are seen from where each body ended.
# - In our simulation the error of *successful* replays is already several m/s² within seconds: the seeded
#   start-pose and latency variation shifts the timing of contacts and impacts, and the snake's waves make
#   the head's acceleration change fast, so a fixed-time comparison with one baseline separates failures from
#   successes only partly. The paper's real replays were slower and matched more closely (its Fig 6 bottom).
