# %% [markdown]
# # 02 · Low-dimensional parameterization of the kinesthetic trajectories
#
# *Kinesthetic input paper, Section III ("Low dimensional parameterization of data"), Fig. 4 and the
# summary of Section III.B.*
#
# **Claim.** A recorded joint-angle trajectory (16 joints, about 3000 samples at 20 Hz) is represented
# by a piecewise-linear function per joint: start from every sample as an endpoint, repeatedly remove the
# endpoint whose removal increases the mean squared error (eq. 1) least, until a threshold of
# 0.004 rad² per joint; then optionally move every endpoint in time and angle by gradient descent on
# eq. 1. Typical result: 10–14 endpoints per joint, a reduction factor of about 120, about 360
# parameters; the optimization improves the fidelity noticeably.
#
# **Ours.** `locolab.reduction` (heap-based greedy removal, O(n log n) per joint, checked against the
# plain O(n²) algorithm; coordinate-wise gradient descent with the analytic gradient of eq. 1),
# keyframe files `data/reduction/{obstacle}-{approach}.json` (`locolab.keyframes`, times in s, angles in
# rad, loadable as Θ̂(t) and Θ̂(t, i)), run on the simulated reference recordings of notebook 01 by
# `python -m locolab regenerate reduction`. This notebook only reads those files.

# %% tags=["parameters"]
REGENERATE = False

# %%
from locolab import exp_reduction as exp, figures, paper, runner, tables

if REGENERATE:
    runner.regenerate("reduction")
HAVE_DATA = exp.have_data()

# %% [markdown]
# ## What is here
# One row per recording of the recording experiment (notebook 01): is the recording present, and are
# its keyframes present and reduced from that very recording (sha256 kept in the keyframe file)?

# %%
# NBVAL_CHECK_OUTPUT
print(exp.status().to_string(index=False))

# %% [markdown]
# ## Fig. 4: three joint trajectories, reduced and refined
# Original (black), reduced (circles, dotted blue deviation on the right axis) and refined (triangles,
# red deviation), at the paper's threshold of 0.004 rad² per joint. "Module k" is `joint_k` in the
# repository's numbering (0-based, head first); the paper does not say whether it counts from 0 or 1.
# The replays of notebook 03 command these keyframes: `locolab.keyframes.load(path, "refined")` gives
# Θ̂ with `Θ̂(t_s)` → 16 angles and `Θ̂(t_s, i)` → joint i.

# %%
if HAVE_DATA:
    fig = exp.plot_fig4()
    figures.save(fig, "02-fig4-reduction");

# %% [markdown]
# ## Reduction summary over the recordings (Section III.B)
# `python -m locolab table reduction`: endpoints per joint (min, median, max over the 16 joints), the
# reduction factor (16 n values over 2 numbers per endpoint), and eq. 1 (the mean over joints and
# samples) after the reduction and after the refinement.

# %%
# NBVAL_CHECK_OUTPUT
if HAVE_DATA:
    table = tables.build("reduction")
    tables.save(table, "reduction")
    print(table.round({"reduction_factor": 1, "mse_reduced": 5, "mse_refined": 5}).to_string(index=False))

# %% [markdown]
# Ours beside the paper's typical figures (Section III.B and the caption of Fig. 4):

# %%
# NBVAL_CHECK_OUTPUT
if HAVE_DATA:
    summary = exp.summary_table()
    tables.save(summary, "reduction-summary")
    print(summary.to_string(index=False))
    for p in exp.fig4_panels():
        print(f"paper Fig. 4: module {p['module']}, {p['approach']} on the {p['obstacle']}: "
              f"{p['samples']} samples -> {p['endpoints']} endpoints")

# %% [markdown]
# ## Beyond the paper: wavelets at the same error budget
# The paper's future work (1) proposes wavelet analysis to shrink the parameterization further. Per
# joint we keep the fewest largest coefficients of a discrete wavelet transform (PyWavelets,
# periodization, after removing the chord between the first and last sample) whose reconstruction stays
# within the same 0.004 rad² per joint, and count 2 numbers per coefficient (position, value), as we
# count 2 per endpoint (time, angle). The default wavelet (sym4) was picked on synthetic trajectories
# before the recordings existed; the grid shows the others on the recordings.

# %%
# NBVAL_CHECK_OUTPUT
if HAVE_DATA:
    grid = exp.wavelet_grid()
    tables.save(grid, "reduction-wavelets")
    print(grid.to_string(index=False))

# %%
if HAVE_DATA:
    fig = exp.plot_parameters()
    figures.save(fig, "02-parameters-wavelet");

# %% [markdown]
# ## The threshold, interactively
# With a live kernel the slider reduces and refines the three Fig. 4 joints afresh at another threshold
# (a fraction of a second). The committed output is the static Fig. 4 above; the slider needs a kernel.

# %%
if HAVE_DATA:
    display(exp.threshold_explorer())

# %% [markdown]
# ## Speed and baselines (`python -m locolab bench reduction`)
# Not run here (timings are not reproducible outputs). The benchmark measures, in one run: the heap
# reduction against the plain O(n²) algorithm on a 3000-sample, 16-joint recording (target ≥ 20×,
# with identical endpoints); endpoints at equal MSE against ruptures' BottomUp with the continuous
# linear cost and against simplification's Visvalingam–Whyatt; and all 10 recordings reduced and refined
# (target < 5 s of CPU on one core).
#
# ## What differs from the paper, and why
# - **The data, hence the counts.** Our recordings come from a simulated master–slave snake driven by a
#   scripted operator (notebook 01), not from a human moving a real snake. Where the scripted approach
#   is a few acyclic moves (flop, head to tail, tail to head), a joint keeps about as many endpoints as
#   the paper's 10–14 (a median of 13–13.5 on the beam, 11.5 for ledge tail to head; 7.5–8 for ledge flop
#   and head to tail). Where it repeats a wave many times (roll on both obstacles; see the
#   Fig. 4 panels), a piecewise-linear fit needs a few endpoints per half-wave, so those joints
#   keep six to twenty times more. The two pinches (found by the stricter operator search of notebook 01)
#   climb within seconds and keep about as few endpoints as the other short climbs. Most of our recordings are also shorter (about 60 s, 1200 samples, against the
#   paper's 2000–3000 samples), and the reduction factor is samples per parameter (two per endpoint): with the same endpoint
#   counts it is lower than the paper's 120 by the same ratio. The algorithm is the paper's; the
#   differences are in what was recorded.
# - **Compact keyframes (beyond the paper).** Since the refinement lowers the error well below the
#   budget, we also continue the greedy removal past the threshold and keep the fewest endpoints whose
#   *refined* error is still within 0.004 rad² per joint (variant `compact` of each keyframe file).
# - **The stopping rule.** "Repeated until a specified error threshold has been reached": we stop
#   before the removal that would take the joint's MSE over 0.004 rad², so every joint ends within it.
# - **The optimization.** The paper says "a simple gradient descent". Ours steps each endpoint along its
#   analytic gradient scaled by the inverse of its 2×2 Gauss–Newton matrix, with Armijo backtracking;
#   even and odd endpoints are updated in turn (endpoints of one parity share no segment, so this is
#   one endpoint at a time); a joint has converged when one cycle lowers its squared error by no more than
#   10⁻⁵ of it. The ends keep their times and move only in angle; every endpoint stays at least 1 ms
#   (and 0.1 % of the gap) from its neighbours, so the time order is kept.
# - **Reduction factor.** We divide the 16 n joint values by the 2 numbers stored per endpoint
#   (the paper's "48000 values to around 360" reads the same way).
