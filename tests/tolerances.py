"""Every numerical tolerance of the verification tests, in one place.

Each value is tight enough to catch a real bug (a wrong sign, a missing factor, a first-order
error where second order is expected) and loose enough for the stated discretisation.
"""

# statics
STATIC_STRETCH_RTOL = 1e-6  # relaxed hanging string vs analytic elongation
STATIC_TWIST_RTOL = 1e-3  # steady-rotation twist vs TOB L / (G Ip), 20 elements
# frequencies (modal tests on coarse meshes)
TORSION_FREQ_RTOL = 2e-3  # first torsional frequency, 50 elements
AXIAL_FREQ_RTOL = 2e-3  # first axial frequency, 50 elements
LATERAL_FREQ_RTOL = 5e-3  # first lateral frequencies of the tensioned string
WAVE_TIME_RTOL = 1.5e-2  # torsional wave arrival time at the bit
BUCKLING_MARGIN = 0.05  # stable at (1 - m) P_cr, unstable at (1 + m) P_cr
# energy
ENERGY_CONSERVATION_RTOL = 1e-5  # drift relative to the energy exchanged, rho_inf = 1
ENERGY_BALANCE_RTOL = 2e-3  # with forcing and damping, relative to the external work
QUATERNION_NORM_ATOL = 1e-12
DIRECTOR_ALIGNMENT_RAD = 1e-6  # d3 vs element tangent (shear strain is ~1e-8 here)
# convergence orders
DT_ORDER_MIN = 1.7  # generalized-alpha is second order
MESH_ORDER_MIN = 1.7  # first torsional frequency converges at second order in the mesh
# implicit vs explicit reference on a short run
IMPLICIT_VS_EXPLICIT_RPM = 0.5
# Tucker-Wang law in the core vs the Python reference
TOB_RTOL = 1e-10
# global sensitivity (Ishigami function, exact indices)
SOBOL_ISHIGAMI_ATOL = 0.02  # |estimated - exact| of first and total indices
# Tucker-Wang reference vs the law written directly on the signed speed (round-off only)
TOB_DIRECT_RTOL = 1e-12
# stick-phase ends vs the threshold crossing of the piecewise-linear signal (round-off only)
STICK_CROSSING_RTOL = 1e-6
# memory the core allocates (resident set) vs uqdrill.simulation.memory_estimate
MEMORY_ESTIMATE_RTOL = 0.25
# N-D surrogates on the analytic stand-in (tests/uq/_nd_standin.py), 128 samples
ND_P_ATOL = 0.02  # |P(stick-slip)| error after boundary refinement (64 Sobol + 64 adaptive)
ND_POOLED_KS = 0.04  # KS of the pooled bit speed against the exact mixture
ND_ERROR_BAND_FACTOR = 3.0  # |error| <= factor x the surrogate's stated standard error
# stepped strings and stabilisers (tests/simulation/test_sections.py)
STEPPED_STATIC_RTOL = 1e-12  # discrete static state on bottom vs the sum over sections (exact)
STEPPED_STRETCH_RTOL = 1e-9  # relaxed free-hanging stepped string vs the sum over sections
STEPPED_TWIST_RTOL = 1e-3  # steady twist vs TOB sum L_i / (G_i Ip_i)
STEPPED_TORSION_FREQ_RTOL = 5e-4  # vs transfer matrix, elements of 30-60 m (measured 3e-5)
STEPPED_AXIAL_FREQ_RTOL = 5e-4  # vs transfer matrix, elements of 30-60 m (measured 3e-5)
STABILISER_FORCE_RTOL = 1e-2  # stabiliser force vs Euler-Bernoulli, 48 elements (measured 3e-3)
# calibration (tests/calibrate): posterior of a linear-Gaussian stand-in vs the analytic one
CALIBRATE_GRID_RTOL = 1e-3  # grid posterior mean and sd (in units of the posterior sd)
CALIBRATE_MCMC_SD_TOL = 0.1  # emcee mean and sd, in units of the analytic posterior sd
# stability maps on the analytic envelope stand-in (tests/maps/_standin.py)
MAP_P_ATOL = 0.06  # |P(sustained stick-slip)| error of the map, every cell, 128 Sobol + 192 refined
MAP_BAND_COVERAGE = 0.85  # share of cells whose 2-standard-error band covers the exact P
MAP_EDGE_KN = 0.3  # largest safe WOB vs the closed-form edge, kN (2-kN grid; measured 0.11)
MAP_EDGE_ERROR_RTOL = 0.05  # its delta-method error vs se / (dP/dWOB), exact slope (measured 0.025)
MAP_BOUNDARY_RPM = 4.0  # deterministic boundary vs the analytic one, rpm (grid step 1.7 rpm)
# N-D study on the paper case (data/nd_accuracy_report.json, 300 direct runs)
ND_STUDY_KS = 0.03  # KS of the pooled bit speed, surrogate vs direct runs
ND_STUDY_DP = 0.02  # |P(stick-slip)| surrogate vs direct runs
# analytic Newton matrix vs finite differences (step 1e-7 m / 1e-8 rad: truncation ~1e-6),
# relative to the largest entry of each 3x3 sub-block (translation/rotation rows x columns)
NEWTON_MATRIX_RTOL = 1e-4
# a run with the analytic Newton matrix vs the same run with the finite-difference one:
# equal to the Newton tolerance, carried through 10 s (rad/s of bit speed)
NEWTON_MATRIX_RUN_ATOL = 1e-3
ND_DURATION_KS = 0.03  # KS of the N-D stick-duration law, two-branch stand-in, 64 samples
ND_DURATION_STUDY_KS = 0.07  # stick-duration law of the shipped N-D database vs 300 direct runs
MAP_QUANTILE_REL = 0.05  # map's pooled 5 % bit-speed quantile vs exact, / target speed (cells)
MAP_QUANTILE_SHARE = 0.8  # share of cells within MAP_QUANTILE_REL (the field jumps at an atom)
# N-D calibration (tests/calibrate/test_nd.py): linear-Gaussian stand-in vs the analytic posterior
CALIBRATE_ND_MEAN_TOL = 0.1  # emcee mean, in units of the analytic posterior sd of each parameter
CALIBRATE_ND_COV_RTOL = 0.15  # emcee sd (relative) and correlation (absolute) vs the analytic ones
# stick-slip thresholds in a1 at the default numerics vs converged runs (dt_max 0.0025 s,
# data/step_study.json): relative error for every studied string, and for the paper's pipe
STEP_STUDY_THRESHOLD_RTOL = 0.015
STEP_STUDY_PAPER_THRESHOLD_RTOL = 3e-3
# bisected a1 thresholds of sustained stick-slip (data/thresholds_bisected.json): the bracket's
# relative width hi / lo - 1 (the study's target; the brackets are 0.41 %); a probability
# recomputed from the threshold by the lognormal's closed form vs the study's chaospy law
# (round-off only: measured 6e-16)
THRESHOLD_BRACKET_RTOL = 5e-3
THRESHOLD_P_ATOL = 1e-12
# N-D pooled bit-speed law vs 200 i.i.d. direct runs of a law no study uses
# (data/pooled_law_direct.json, bench/pooled_law_check.py; measured in data/pooled_law_check.json)
POOLED_DIRECT_KS_OVER_NOISE95 = 1.0  # KS <= the runs' bootstrap 95 % noise quantile (0.0125/0.0238)
# honest stated error: |KS| <= factor x (law_error + the runs' median noise) (0.0125 vs 2 x 0.0168),
# and at the runs' own points |KS| <= factor x law_error (0.0057 vs 2 x 0.0062)
POOLED_HONEST_FACTOR = 2.0
# analytic stand-in with a gap (0, 0.3 Omega) between its stick atom and its slip values, 40 samples
POOLED_GAP_MASS = 0.0  # mass the pooled law puts in the gap (regressing whole rows: 0.0098)
POOLED_STANDIN_ATOM_ATOL = 0.01  # |P(speed = 0)| vs exact (measured 0.0042; whole rows: 0.011)
POOLED_STANDIN_KS = 0.02  # KS vs the exact pooled law (measured 0.0125, law_error 0.0149)
# one answer per question (tests/test_one_answer.py): the map's spline interpolation of the
# classifiers' latents and of E[SSI] from its 20 x 20 coarse grid, and its 32 nodes of the law
# against propagate's 4000, at 90 kN / 120 rpm on the envelope database
# (measured at six points: the 32 against 4000 nodes dominate, the splines add < 1e-4)
MAP_SPLINE_P_ATOL = 0.005  # measured 0.0021 (130 kN, 90 rpm)
MAP_SPLINE_SSI_RTOL = 3e-3  # measured 1.0e-3 (80 kN, 80 rpm)
# P(sustained stick-slip) of the envelope database against the bisected thresholds at eleven
# operating points (data/thresholds_bisected.json; tests/uq/test_regime_probability_truth.py)
THRESHOLD_TRUTH_RMS = 0.02  # measured 0.0121 (the mean of the classifier's soft p: 0.027)
THRESHOLD_TRUTH_BIAS = 0.01  # measured +0.0025 (mean signed error)
THRESHOLD_TRUTH_SIGMAS = 2.0  # |error| <= 2 stated standard errors + 0.005; measured 0.8
# well path (tests/params/test_well.py): minimum-curvature arcs vs their closed forms, relative
# to the length of the case (round-off only: largest measured 4.4e-16)
WELL_EXACT_RTOL = 1e-9
# the published worked example, quoted to two decimals of a foot (rounding: 0.005 ft)
WELL_PUBLISHED_FT = 0.005
# feet of nodes 10 mm off the centreline by the walk + Newton search (m; measured 2.3e-12)
WELL_FOOT_ATOL = 1e-9
# static guess of the string in its hole (tests/params/test_initial_state.py): vs the core's
# init_static in a vertical hole, relative to the string length (measured 1.5e-16), and its
# tensions vs the continuous soft string on 20 m elements (measured 1.05e-4)
STATIC_GUESS_CORE_RTOL = 1e-12
STATIC_GUESS_TENSION_RTOL = 5e-4
# soft-string torque and drag (tests/params/test_soft_string.py)
SOFT_STRING_EXACT_RTOL = 1e-12  # closed forms the element recurrence meets exactly (round-off)
SOFT_STRING_ODE_RTOL = 3e-4  # per m of element length, elements vs ODE (measured 2.04e-4/m)
SOFT_STRING_ORDER_MIN = 0.9  # the recurrence is first order in the element length
BUCKLING_HAND_RTOL = 1e-3  # a hand calculation carried to four digits
# compact outputs (tests/test_outputs.py)
COMPACT_LAW_MAX_ROWS = 300  # rows of a law's table: 201 grid values, 19 quantiles, atoms (~230)
DEFAULT_OUTPUT_MAX_BYTES = 3_000_000  # "a few MB"; measured: law.csv 15 kB (1-D paper sweep,
# was 100.8 MB), N-D bit-speed law.csv 15 kB (was 123 MB), posterior_samples.csv 0.7 MB
HTML_REPR_MAX_CHARS = 6000  # a notebook table of a result; measured 1.5-3 kB
# the cache of fitted surrogates: a surrogate read back from the cache against the same one
# fitted afresh (a pickle round trip of deterministic fits; measured difference 0 exactly)
CACHED_VS_FRESH_RTOL = 1e-12
# deviated wells in the core (tests/simulation/test_deviated.py): a vertical well through the
# centreline path against the stored runs of the core before it, relative to each channel's
# largest value (measured 0: bit for bit on the machine that made them)
VERTICAL_REFERENCE_RTOL = 1e-12
# a J well (3 deg/30 m, 30 and 60 deg, 60 elements of 50 m) against the soft string (20 m...
# 1 m elements): relaxed hook load less the top drive and bit weights (measured 1.2e-4 off
# bottom, 1.4e-4 on bottom, 2.8e-4 rotating at 60 deg), total wall contact force (measured
# 4.1e-3 at 30, 5.2e-3 at 60 deg: the bending stiffness at the kickoff and the mesh; rotating,
# against the soft string's / sqrt(1 + mu^2): 4e-3 and 5e-3), steady off-bottom rotating
# surface torque at 100 rpm, wall friction 0.25, against the soft string's / sqrt(1 + mu^2)
# (measured 4.5e-3 at 30, 5.5e-3 at 60 deg; 3.5 % below the soft string itself)
SOFT_STRING_HOOK_RTOL = 1e-3
SOFT_STRING_CONTACT_RTOL = 0.015
SOFT_STRING_TORQUE_RTOL = 0.015
# the hook_load channel at t = 0 of a vertical run against the hanging formula of
# init_static (the imperfection bends the string a little; measured 3.6e-10)
HOOK_LOAD_STATIC_RTOL = 1e-8
# a pinned bit in a J well held on the axis by its spring (fraction of the clearance)
PINNED_BIT_OFFSET = 0.01
# closest-point walk moves per call in a rotating J-well run (one pass per state would allow
# 1 + samples / nodes; measured 0 after the initial state)
WALK_MOVES_PER_CALL = 0.01
# record-length errors of statistics given without them, estimated from the database's runs
# (tests/calibrate/test_record_length.py): the estimate against the errors the twin record
# itself measures, as a factor either way (measured 0.81 to 1.00 on sample 40 of the paper
# sweep), and the posterior sd from such statistics against the record's (measured 1.02; 0.47
# with no record-length error at all)
RECORD_SD_ESTIMATE_FACTOR = 2.0
STATS_POSTERIOR_SD_FACTOR = 1.4
# the torsional shortcut of a deviated well (uqdrill/studies/_torsional.py,
# tests/studies/test_torsional_shortcut.py): the steady rotating surface torque and bit speed
# of a J well against TOB + the lumped wall torques (the run's end against the steady state),
# and the vertical paper case against the Cosserat core at F = WOB (100-s runs at a1 = 3.2 and
# 3.4 mm/s, and a 30-s start-up at 2.5 mm/s): the largest bit-speed difference over the run,
# the difference of the mean bit speed and the mean surface torque's on the analysis window
SHORTCUT_STEADY_RTOL = 1e-4  # the last 20 s of 100 s (kp 1000, ki 300): the start-up's tail
SHORTCUT_VERTICAL_HISTORY_RPM = 0.5  # measured 0.26, 0.29 (100 s), 0.16 rpm (30 s)
SHORTCUT_VERTICAL_MEAN_RPM = 0.02  # measured 7.6e-5, 9.0e-5, 1.5e-4 rpm
SHORTCUT_VERTICAL_TORQUE_RTOL = 1e-4  # measured 5.6e-6, 2.9e-6
# the deviated-well study (data/deviated_study.json, tests/audit/test_audit_deviated_study.py):
# the Cosserat bisection's final bracket, hi / lo - 1 (5 steps in log over a factor 1.3225:
# 0.88 %); the vertical row's shortcut vs Cosserat thresholds (no wall contact: the brackets'
# half widths 0.44 % + 0.14 % and the models' agreement of the torsional tests; measured
# 0.44 %); the shortcut's threshold at half its step (measured 0: the same 0.27 % bracket)
DEVIATED_COSSERAT_BRACKET_RTOL = 0.01
DEVIATED_VERTICAL_THRESHOLD_RTOL = 0.01
DEVIATED_SHORTCUT_STEP_RTOL = 3e-3
# the shortcut's surface-torque excess against the one predicted from the Cosserat runs' own
# wall contact force, W (1 - c) / T (percentage points as a fraction; measured 0.0021, 90 deg/0.4)
DEVIATED_TORQUE_EXPLAINED = 0.005
# pick-up and slack-off (tests/simulation/test_pickup_slackoff.py): the library's vector soft
# string against Johancsik's scalar form written in the test, 1 m elements (both first order
# with the same leading term); a vertical string picked up at 0.2 m/s, servo force vs weight +
# drag; J and S wells (60 elements of 50 m, wall friction 0.25) at 0.2 m/s up and down, not
# turning and at 100 rpm, against the soft string of the same motion with the string moved
# v t along the hole: hook load less the top drive (measured 3.5e-3 at most), wall contact
# force (measured 1.75 % at most), torque turning (measured -1.95 % at most; first order in
# the element length, -0.95 / -0.55 / -0.32 % on 50 / 25 / 12.5 m elements picking up in the
# J well, -1.56 / -0.78 / -0.43 % in pure rotation)
SOFT_STRING_SCALAR_RTOL = 1e-6  # measured 1.4e-7
PICKUP_VERTICAL_RTOL = 1e-4  # measured 9.9e-6 (the axial waves of the start, 10 s)
PICKUP_HOOK_RTOL = 5e-3
PICKUP_CONTACT_RTOL = 0.025
SOFT_STRING_MOVING_TORQUE_RTOL = 0.025
# onset of sinusoidal buckling (tests/simulation/test_buckling_onset.py): the bisection's
# relative bracket of the onset WOB; the onset in a horizontal lateral vs Dawson & Paslay
# (measured within the 1e-3 bracket on 1 m elements, -5e-4 on 4 m, half-wavelength 12.2 m);
# in a 60 deg tangent the onset above F_sin by the compression's fall (measured +10.8 %);
# the sinusoidal pattern's half-wavelength vs pi sqrt(2 E I / F) (measured 0.3 % at 90 deg,
# 8 % at 60 deg where F inside the window is below the bit's)
BUCKLING_BISECTION_RTOL = 1e-3
BUCKLING_ONSET_RTOL = 5e-3
BUCKLING_GRADIENT_BAND = 0.15
BUCKLING_WAVELENGTH_RTOL = 0.15
# the wall-friction study (data/wall_friction_study.json, its audit in tests/audit/):
# the deviated well's QoIs at the chosen numerics (regularisation 0.01 m/s, default step, the
# stiffness of wall_stiffness_for) against the finest run (0.0025 m/s, a quarter of the step;
# measured 0.028 rpm, 0.27 % SSI, 6.9e-5 torque) and ten times the stiffness; the observed
# orders in the regularisation (measured 1.73-1.89 bit speed and SSI, 2.17-2.24 torque); the
# largest penetration against the static soft-string estimate q / k (measured -1.7 to +3.9 %)
WALL_FRICTION_BIT_RPM = 0.1
WALL_FRICTION_SSI_RTOL = 5e-3
WALL_FRICTION_TORQUE_RTOL = 5e-4
WALL_FRICTION_ORDER_MIN = 1.5
WALL_FRICTION_PENETRATION_RTOL = 0.1
# a sharp build (3 and 30 deg/30 m) of the paper's drill pipe at 5 m elements against the soft
# string (tests/simulation/test_deviated.py): hook load measured -4.6e-5 / -3.6e-4, total wall
# contact +0.58 % / +0.57 % (the mesh's share of the end contacts, the same at both doglegs)
SOFT_STRING_DOGLEG_HOOK_RTOL = 1e-3
SOFT_STRING_DOGLEG_CONTACT_RTOL = 1e-2
