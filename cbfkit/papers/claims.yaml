# The claims ledger: every claim of the two reproduced papers, its verdict, and the check
# that decides it. Read and validated by cbfkit.papers.claims; rendered into book/claims.md by
# `python -m cbfkit claims --markdown`; checked against the notebooks by tests/test_claims.py.
#
# Fields of an entry
#   id        A01, A02, ... (paper A), B01, ... (paper B)
#   paper     A | B
#   where     section, equation, table or figure of the paper
#   claim     short paraphrase of what the paper says
#   verdict   supported | supported with corrections | refuted | not testable as stated
#   reason    one sentence, with the numbers that decide it
#   numbers   the deciding numbers exactly as the reason writes them; these, and every other
#             number of the reason, must occur in a stored output or an assert of the evidence
#             chapter, or in the evidence test's file
#   evidence  chapter: the notebook (notebooks/NN_name) whose box cites the claim
#             check:   a MyST label (check-...) on the markdown cell that introduces the code
#                      cells holding the deciding assert, and/or
#             test:    a test node id, tests/test_x.py::test_y
claims:
# ------------------------------------------------------------------ paper A: abstract
- id: A01
  paper: A
  where: 'Abstract'
  claim: 'CBF-QP improves the steady-state error over RRT by 93 %.'
  verdict: refuted
  reason: 'The 93 % is Table 1''s control-gain error cell, (0.7 - 0.05)/0.7 = 92.86 %, not an error of the robot''s motion; the paper''s own position steady-state error improves by 75.00 %.'
  numbers: ["92.86", "75.00"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A02
  paper: A
  where: 'Abstract; Conclusions'
  claim: 'The CBF-QP controller is highly effective for collision avoidance of wheeled robots.'
  verdict: supported with corrections
  reason: 'On our stated scenes the body stays clear (minimum body clearance 0.2373 m with one obstacle, 0.2180 m with two) with the obstacle inflated by body radius, look-ahead distance and the sampled-data margin, and with the obstacle on the straight path the robot stops on the boundary 6.4766 m from its goal.'
  numbers: ["0.2373", "0.2180", "6.4766"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A03
  paper: A
  where: 'Abstract; sections 2 and 3.2 (eqs. 27-28)'
  claim: 'CBFs ensure forward invariance of the safe set, hence collision avoidance.'
  verdict: supported
  reason: 'The sampled CBF-QP filter keeps min h = 1.13e-04 m^2 >= -1e-6 on every run, as the forward-invariance theorem predicts.'
  numbers: ["1.13e-04", "-1e-6"]
  evidence: {chapter: notebooks/01_cbf_basics, check: check-ch01-filter-safe}
# ------------------------------------------------------------------ paper A: methods
- id: A04
  paper: A
  where: 'Section 3.1, eqs. 3-7'
  claim: 'Ellipsoidal obstacles (eq. 3) and the deployment conditions (eqs. 4-7): starts and targets clear of the obstacles and of each other, straight routes free.'
  verdict: supported with corrections
  reason: 'Corrected (eq. 3 as a quadratic form, the labels of eqs. 4-5 swapped, the missing start/obstacle condition added), the check rejects a bad scene listing all 6 violated conditions, and eq. 7 is not needed for safety.'
  numbers: ["6"]
  evidence: {chapter: notebooks/08_multi_robot, test: "tests/test_multi_agent.py::test_deployment_violations_raise"}
- id: A05
  paper: A
  where: 'Section 3.1, eqs. 8-15'
  claim: 'The differential-game "dynamic strategies" steer every robot to its target without collisions.'
  verdict: not testable as stated
  reason: 'As printed the strategy is implicit (u on both sides of eq. 12), uses undefined weights and mismatched dimensions, and is never used in the paper''s results, so the book implements the centralized CBF-QP in its place instead of a guess.'
  numbers: []
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-field8}
- id: A06
  paper: A
  where: 'Section 3.1, eqs. 16-18'
  claim: 'The look-ahead ("centre of mass") point turns the unicycle into a single integrator.'
  verdict: supported with corrections
  reason: 'With eq. 17''s plus read as a comma and eq. 16''s reference velocity moved outside the gain, eq. 18''s T(theta) is the derivative of the look-ahead point (to 1e-8 in finite differences) and its exact inverse drives the unicycles of chapter 7.'
  numbers: ["1e-8"]
  evidence: {chapter: notebooks/07_unicycle, test: "tests/test_core.py::test_lookahead_jacobian_is_derivative_and_inverse"}
- id: A07
  paper: A
  where: 'Section 3.1; Conclusions'
  claim: 'A centralized CBF-QP, every robot knowing all positions, avoids collisions between N robots and static obstacles.'
  verdict: supported
  reason: 'Eight unicycles cross a field of ellipses with 0 violations and all 8 goals reached (minimum body-body clearance 0.2131 m), although the paper itself shows no multi-robot run.'
  numbers: ["0", "8", "0.2131"]
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-field8}
- id: A08
  paper: A
  where: 'Section 4 (discussion of Fig. 9)'
  claim: 'CBFs make multi-robot systems scalable, collision-free even in densely populated environments.'
  verdict: supported
  reason: 'The centralized QP solved as a sparse problem keeps N = 100 robots at 0 violations (minimum body-obstacle clearance 0.287 m) and agrees with cvxpy to 1e-3 m/s.'
  numbers: ["100", "0.287", "1e-3"]
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-scaling}
- id: A09
  paper: A
  where: 'Section 3.2, eqs. 19-26'
  claim: 'The HJ safety value function (min over disturbance strategies, max over controls) solves the HJI variational inequality and gives the largest safe set; along optimal controls l'' = V'' >= 0.'
  verdict: supported with corrections
  reason: 'With the terminal condition V(x, 0) = l(x) that eq. 23 omits, the grid value converges to the closed-form wall value with observed order 2.0 (error below 2e-3 at 101^2 nodes) and its zero superlevel set is the viability kernel, but it is V, not l, that never decreases (eq. 26 is wrong).'
  numbers: ["2.0", "2e-3", "101"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-convergence}
- id: A10
  paper: A
  where: 'Section 3.2, eqs. 27-28'
  claim: 'A position barrier is a CBF, and any controller in K_B(x) renders its zero superlevel set forward invariant.'
  verdict: supported with corrections
  reason: 'For the paper''s unicycle that can stop the hand-made barrier satisfies the CBF inequality on its safe set, which makes that set invariant (V = l to 1e-9), though not on a neighbourhood of it, so it is not a CBF in the strict sense; for a constant-speed car even that fails: heading straight at the obstacle, the car is lost from closer than the exact escape distance 1.1180 m to the centre (grid: 1.0443 m), far outside the obstacle.'
  numbers: ["1e-9", "1.0443", "1.1180"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-dubins}
- id: A11
  paper: A
  where: 'Section 3.2 (HJI safety in the presence of disturbances, least-restrictive control)'
  claim: 'Filters built on the HJ value function keep the system safe where a hand-made CBF may not.'
  verdict: supported
  reason: 'Both value-function filters keep V >= 0 and reach the goal, while the hand-made CBF-QP with alpha = 5 gives up with V = -0.202 m, when even the optimal safety policy collides.'
  numbers: ["5", "-0.202"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-filters}
- id: A12
  paper: A
  where: 'Section 3.2 and Conclusions (handcrafted CBF recovering a subset of the safe set)'
  claim: 'Constructing a CBF for the whole safe set is hard; one that recovers a subset is practical.'
  verdict: supported
  reason: 'For the constant-speed car the hand-made set {h >= 0} is larger than the viability kernel (a car heading straight at the obstacle is lost from closer than 1.1180 m to its centre although h > 0 there), so a valid CBF describes a strict subset.'
  numbers: ["1.1180"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-dubins}
- id: A13
  paper: A
  where: 'Section 3.3, eqs. 34-38'
  claim: 'The Lagrangian of the CLF-CBF QP and its KKT conditions.'
  verdict: supported with corrections
  reason: 'With L_fh in place of the printed L_fV in the CBF term (eqs. 34 and 38) and the slack renamed, sympy''s solution of the KKT system matches the closed form to < 1e-12 (relative) on every case.'
  numbers: ["1e-12"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-sympy}
- id: A14
  paper: A
  where: 'Section 3.3, case 1'
  claim: 'Case 1 (both constraints inactive) is never applicable, since gamma(V) < 0.'
  verdict: refuted
  reason: 'gamma is class K, so gamma(V) >= 0, and case 1 holds in 1259 of 10,000 random instances.'
  numbers: ["1259", "10,000"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A15
  paper: A
  where: 'Section 3.3, eqs. 39, 43, 46, 48-49'
  claim: 'The closed-form QP solutions of cases 2, 3 and 4.'
  verdict: supported
  reason: 'The closed form built from these equations agrees with cvxpy/CLARABEL on 10080 random QPs with a KKT residual below 1e-14.'
  numbers: ["10080", "1e-14"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-cvxpy}
- id: A16
  paper: A
  where: 'Section 3.3, eq. 47 and the text after eq. 49'
  claim: 'The determinant Delta may be zero or positive, with separate solutions for those cases.'
  verdict: refuted
  reason: 'Delta <= -|L_gh|^2/p < 0 unless L_gh = 0; the largest value of Delta + |L_gh|^2/p over 10,000 instances is -2.17e-10.'
  numbers: ["-2.17e-10", "10,000"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A17
  paper: A
  where: 'Section 3.3, eqs. 32, 33 and 50'
  claim: 'The printed regions where the CLF only, or both constraints, are active.'
  verdict: refuted
  reason: 'As printed, eq. 32 misses 95 of the 3767 CLF-only instances, and eq. 50 misses 474 of the 3414 both-active instances and wrongly includes 1146 others (it divides by L_fV + gamma(V), which can be negative).'
  numbers: ["95", "3767", "474", "3414", "1146"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A18
  paper: A
  where: 'Section 3.3, eq. 44'
  claim: 'The region where only the CBF constraint is active.'
  verdict: supported
  reason: 'Eq. 44 predicts case 3 exactly on 10,000 random instances, with 0 missed of 1560 and 0 wrongly included.'
  numbers: ["10,000", "1560"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A19
  paper: A
  where: 'Section 3.3, eqs. 40-42'
  claim: 'Interior equilibria satisfy f = p gamma(V) G grad V.'
  verdict: supported with corrections
  reason: 'Read as a scalar condition (eq. 41 is not the control law), it predicts the wind example''s equilibrium at 0.3684 m from the goal, where the simulated paths end.'
  numbers: ["0.3684"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-wind}
- id: A20
  paper: A
  where: 'Section 3.3, eqs. 29-31 and 51'
  claim: 'The closed-loop equilibria are the goal, interior equilibria and boundary equilibria.'
  verdict: supported
  reason: 'Every equilibrium located numerically is the goal or a predicted case-4 point on the boundary, with residual |f_cl| <= 1e-9 and eigenvalues matching the theorem.'
  numbers: ["1e-9"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-equilibria}
- id: A21
  paper: A
  where: 'Section 3.3, text after eq. 31'
  claim: 'Interior equilibria are safe and stable states; boundary equilibria are states at risk of violating safety.'
  verdict: refuted
  reason: 'For these driftless plants there are no interior equilibria, and the boundary ones lie on h = 0 (safe) and can be stable nodes, with eigenvalues -55.556 and -1.000 behind the flat ellipse.'
  numbers: ["-55.556", "-1.000"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-equilibria}
- id: A22
  paper: A
  where: 'Section 2 (CLFs give asymptotic stability of tracking and goal convergence)'
  claim: 'The CLF constraint makes the goal asymptotically stable.'
  verdict: supported with corrections
  reason: 'The goal is asymptotically stable but non-hyperbolic, so the distance decays only algebraically, still 0.0911 m after 10 s from 3 m with p = 10.'
  numbers: ["0.0911", "10"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-sse}
# ------------------------------------------------------------------ paper A: results and discussion
- id: A23
  paper: A
  where: 'Section 4 (discussion of Fig. 10)'
  claim: 'With CBFs the WMR achieves globally asymptotically stable tracking, even under external disturbances.'
  verdict: refuted
  reason: 'Every bounded obstacle creates a boundary equilibrium, and behind a flat ellipse it is a stable node that captures a fraction 0.473 of the starting grid.'
  numbers: ["0.473"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-basins}
- id: A24
  paper: A
  where: 'Section 4 (discussion of Figs. 7-8)'
  claim: 'WMRs do not halt at obstacles; they adjust their trajectories and continue to their targets.'
  verdict: refuted
  reason: 'With the obstacle on the straight path the CBF-QP robot stops on the boundary for good, 6.4766 m from the goal, which it never reaches (a boundary equilibrium, chapter 6).'
  numbers: ["6.4766"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A25
  paper: A
  where: 'Section 4, Figs. 7 and 9'
  claim: 'The WMR avoids one and two obstacles by maneuvering around them and reaches its goal.'
  verdict: supported with corrections
  reason: 'Reproduced qualitatively on our own fully stated scenes (the paper gives no geometry): the goal is reached at 16.95 s with one obstacle and 22.80 s with two, while the nominal law alone drives the body 0.5221 m into the obstacle.'
  numbers: ["16.95", "22.80", "0.5221"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A26
  paper: A
  where: 'Section 4 and Conclusions (Figs. 8 and 10, states response)'
  claim: 'Barrier values and control effort decrease at different rates, the barriers moderately and the effort rapidly, until equilibrium.'
  verdict: not testable as stated
  reason: 'Without the scene, gains, bounds or a definition of the plotted "control barriers", the shape of the curves cannot be compared; our own runs only show the barrier values dipping towards zero and recovering.'
  numbers: []
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A27
  paper: A
  where: 'Sections 1, 2 and 4'
  claim: 'CBF-QP is computationally efficient and suitable for real-time safety-critical control.'
  verdict: not testable as stated
  reason: 'The paper states no hardware, control period or solve time; our per-step solve times are machine dependent, printed but not asserted, so the book only measures ratios against baselines in the same run.'
  numbers: []
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-ranking}
- id: A28
  paper: A
  where: 'Section 2 (weaknesses of CBF-QP)'
  claim: 'The QP solver of a CBF-QP may converge to local solutions.'
  verdict: refuted
  reason: 'The CLF-CBF QP is strictly convex with a unique optimum, which the closed form attains with a largest duality gap below 1e-14 over 10080 instances.'
  numbers: ["1e-14", "10080"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-cvxpy}
- id: A29
  paper: A
  where: 'Sections 2 and 4 (robustness)'
  claim: 'CBF-QP ensures safe trajectories even in the presence of external disturbances.'
  verdict: refuted
  reason: 'Under a worst-case disturbance of 0.2 m/s the nominal CBF-QP penetrates the obstacle by 0.0855 m (within the input-to-state-safety bound 0.0950 m); only the robust CBF keeps a clearance, 0.0090 m.'
  numbers: ["0.2", "0.0855", "0.0950", "0.0090"]
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-disturbance}
- id: A30
  paper: A
  where: 'Sections 1 and 2 (dynamic obstacles)'
  claim: 'CBF-QP is particularly effective with dynamic (moving) obstacles.'
  verdict: supported with corrections
  reason: 'Only while the input bound exceeds the obstacle''s speed; a robot limited to 0.60 m/s facing a 1.00 m/s obstacle makes the QP infeasible at 3.50 s, while 1.50 m/s stays safe.'
  numbers: ["0.60", "1.00", "3.50", "1.50"]
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-input-bounds}
- id: A31
  paper: A
  where: 'Table 1 and section 4'
  claim: 'CBF-QP beats RRT in settling time, rise time and error for position, velocity and control gain.'
  verdict: refuted
  reason: 'On our stated scenes, with the same robot, bounds and cruise speed, the CBF-QP settles later than the tracked RRT path, a % change of -6.2 on S1 and -35.6 on S2 where the paper prints +11 %.'
  numbers: ["-6.2", "-35.6", "11"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-ranking}
- id: A32
  paper: A
  where: 'Table 2 and section 4'
  claim: 'CBF-QP beats adaptive MPC in every metric (42-99 % better).'
  verdict: refuted
  reason: 'The AMPC settles first on both scenes (13.9 s against the CBF-QP''s 15.45 s on S1, 14.45 s against 20.7 s on S2), a % change of -11.2 and -43.3 where the paper prints +42 %.'
  numbers: ["13.9", "15.45", "14.45", "20.7", "-11.2", "-43.3"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-ranking}
- id: A33
  paper: A
  where: 'Tables 1-2 (steady-state error columns); Conclusions'
  claim: 'CBF-QP improves the steady-state error by 75-99 % over RRT and 94-99 % over AMPC.'
  verdict: not testable as stated
  reason: 'The paper defines no error metric or horizon; with ours every method converges (every final error below 1e-3 except the CBF-QP''s own 2.64e-03 m on S2), so the percentages have no counterpart.'
  numbers: ["1e-3", "2.64e-03"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-ranking}
- id: A34
  paper: A
  where: 'Tables 1-2, control gain (J) row; section 4 (reduced energy consumption)'
  claim: 'CBF-QP needs 50-94 % less control gain and less energy than RRT and AMPC.'
  verdict: not testable as stated
  reason: 'A "control gain (J)" has no definition; with our control-energy reading the CBF-QP''s energy settles later, -6.7 % against RRT on S1 and -38.5 % against AMPC on S2.'
  numbers: ["-6.7", "-38.5"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-ranking}
- id: A35
  paper: A
  where: 'Tables 1-2, "% change" columns'
  claim: 'The percentage columns follow from the tables'' cells.'
  verdict: supported with corrections
  reason: 'Seventeen of the 18 cells are 100 (baseline - CBF-QP)/baseline rounded; Table 2''s position error cell is 98.75 %, printed 98 %.'
  numbers: ["18", "98.75"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A36
  paper: A
  where: 'Section 4, text on Table 2'
  claim: 'Against AMPC the WMR''s position and velocity improve by 42 % and 54 %.'
  verdict: supported with corrections
  reason: 'These are the settling-time cells, (1.7 - 0.98)/1.7 = 42.35 % and (1.9 - 0.88)/1.9 = 53.68 %, not improvements of position and velocity themselves.'
  numbers: ["42.35", "53.68"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A37
  paper: A
  where: 'Tables 1-2, CBF-QP columns (position error 0.005 m)'
  claim: 'The CBF-QP has a steady-state position error of 0.005 m.'
  verdict: not testable as stated
  reason: 'For a CLF-CBF QP the distance left after a finite run depends on the gains and the horizon, from 0.5957 m (p = 0.1) to 0.0248 m (p = 1000) after 10 s from 3 m, none of which the paper states.'
  numbers: ["0.5957", "0.0248", "1000"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-sse}
- id: A38
  paper: A
  where: 'Sections 2 and 4 (RRT lacks real-time safety enforcement)'
  claim: 'RRTs find feasible paths but cannot enforce safety constraints in real time.'
  verdict: supported
  reason: 'With a longer carrot an RRT run clips an obstacle (minimum body clearance -0.0159 m) although its plan is collision-free, while CBF-RRT on the same plans keeps 0.1998 m.'
  numbers: ["-0.0159", "0.1998"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-rrt-collides}
- id: A39
  paper: A
  where: 'Conclusions (future work)'
  claim: 'A hybrid CBF-RRT would combine the CBF''s safety with the RRT''s exploration.'
  verdict: supported
  reason: 'On the scene with the obstacle on the straight line CBF-RRT reaches the goal in 100% of the runs with a positive clearance, where the CBF-QP alone stalls 6.450 m from the goal.'
  numbers: ["100%", "6.450"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-cbf-rrt}
- id: A40
  paper: A
  where: 'Section 4 (hybrid system verification)'
  claim: 'CBFs enforce safety across the continuous and discrete dynamics of hybrid systems.'
  verdict: not testable as stated
  reason: 'The paper has no hybrid system; the nearest case the book tests, a continuous-time CBF under a held (sampled) input, loses safety in some runs, each of them with the gain times the period above 1.'
  numbers: ["1"]
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-sampling}
# ------------------------------------------------------------------ paper B
- id: B01
  paper: B
  where: 'Section II (CBF), eq. 8'
  claim: 'For a control-affine system the CBF condition (8) keeps the state in the safe set.'
  verdict: supported
  reason: 'The sampled CBF-QP filter keeps min h = 1.13e-04 m^2 >= -1e-6 on every run of the single-integrator scene.'
  numbers: ["1.13e-04", "-1e-6"]
  evidence: {chapter: notebooks/01_cbf_basics, check: check-ch01-filter-safe}
- id: B02
  paper: B
  where: 'Tables I-IV'
  claim: 'The travel times and total costs of the sixteen MPC-DC and MPC-CBF runs.'
  verdict: supported with corrections
  reason: 'All 16 total costs and 15 of 16 times are reproduced to the printed digits with casadi 3.6.5; Table III''s N = 13 time is a misprint (72 solves, 7.2 s, not 7.5 s).'
  numbers: ["16", "15", "72", "7.2", "7.5"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B03
  paper: B
  where: 'Section IV, case I, Table I'
  claim: 'MPC-DC barely avoids the static obstacle at every horizon (a glancing collision with its edge).'
  verdict: supported
  reason: 'The sampled states touch the inflated disc (clearance -2e-09 m, inside the 1e-3 m touching band) at every N, and for N = 5 the path between samples dips 0.000125 m inside it.'
  numbers: ["-2e-09", "1e-3", "0.000125"]
  evidence: {chapter: notebooks/02_lian_reproduction, test: "tests/test_lian_reproduction.py::test_case1_mpc_dc_touches_the_obstacle"}
- id: B04
  paper: B
  where: 'Section IV, case I, Table I'
  claim: 'As the prediction horizon N increases, the total travel time decreases.'
  verdict: supported
  reason: 'The reproduced times fall from 10.8 s (N = 5) through 8.6 s and 7.8 s to 7.2 s (N = 20).'
  numbers: ["10.8", "8.6", "7.8", "7.2"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B05
  paper: B
  where: 'Section IV, case I, Table II and Fig. 2'
  claim: 'MPC-CBF avoids the obstacle better and earlier than MPC-DC.'
  verdict: supported
  reason: 'Every Table II run keeps at least 1.34 m from the inflated disc, which MPC-DC touches.'
  numbers: ["1.34"]
  evidence: {chapter: notebooks/02_lian_reproduction, test: "tests/test_lian_reproduction.py::test_case1_mpc_cbf_clears_more_the_smaller_gamma"}
- id: B06
  paper: B
  where: 'Section IV, case I, Fig. 2'
  claim: 'The smaller gamma, the further the robot stays from the obstacle.'
  verdict: supported
  reason: 'The minimum clearance falls from 1.87 m (gamma = 0.2) through 1.61 m and 1.53 m to 1.34 m (gamma = 0.9).'
  numbers: ["1.87", "1.61", "1.53", "1.34"]
  evidence: {chapter: notebooks/02_lian_reproduction, test: "tests/test_lian_reproduction.py::test_case1_mpc_cbf_clears_more_the_smaller_gamma"}
- id: B07
  paper: B
  where: 'Section IV, case II, Table III'
  claim: 'MPC-DC fails to avoid collision at every horizon N.'
  verdict: refuted
  reason: 'Against the obstacle the simulation uses, the four trajectories only touch it (the audit''s verdict is touching, not collision), and the case II verdicts agree with the simulation in 0/8 rows but with the author''s animation, whose obstacle moves twice as fast, in 8/8.'
  numbers: ["0/8", "8/8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B08
  paper: B
  where: 'Section IV, case II, Table III'
  claim: 'As N increases, the total travel time tends to decrease.'
  verdict: supported with corrections
  reason: 'The time falls from 10.8 s (N = 5) to 7 s (N = 8) but then rises again to 7.8 s (N = 20).'
  numbers: ["10.8", "7", "7.8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B09
  paper: B
  where: 'Section IV, case II, Table III'
  claim: 'As N increases, the total cost tends to increase.'
  verdict: refuted
  reason: 'The largest cost belongs to the shortest horizon, 752102 at N = 5, against 599406 at N = 8 and 644428 at N = 20.'
  numbers: ["752102", "599406", "644428"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B10
  paper: B
  where: 'Section IV, case II, Table IV'
  claim: 'Smaller gamma gives a longer travel time and a higher total cost.'
  verdict: supported with corrections
  reason: 'Cost falls monotonically from 2405130 (gamma = 0.2) to 1190030 (gamma = 0.9), but the time is not monotone, 8.7 s at gamma = 0.7 against 8.8 s at 0.9.'
  numbers: ["2405130", "1190030", "8.7", "8.8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B11
  paper: B
  where: 'Section IV, case II, Table IV'
  claim: 'MPC-CBF with gamma = 0.2 and 0.5 collides with the moving obstacle; gamma = 0.7 and 0.9 avoid it.'
  verdict: refuted
  reason: 'The verdicts are inverted against the simulated obstacle, gamma = 0.2 clears it by 0.444 m while gamma = 0.7 drives 0.556 m deep into it; the printed column follows the animation''s 2 m/s obstacle (8/8 agreement).'
  numbers: ["0.444", "0.556", "8/8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B12
  paper: B
  where: 'Section III (MPC-CBF formulation)'
  claim: 'The MPC-CBF row is a CBF condition built from the Euclidean distance.'
  verdict: refuted
  reason: 'The implemented row holds inside the obstacle, h(X_0) = -1.237 m^2 with a row value of 11.505, because it multiplies the gradient by the next position instead of the displacement.'
  numbers: ["-1.237", "11.505"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-cbf-row}
- id: B13
  paper: B
  where: 'Section III (MPC-CBF formulation)'
  claim: 'The MPC-CBF safety constraint depends only on the robot and the obstacles.'
  verdict: refuted
  reason: 'Moving the whole case I scene by (-5, -5) changes the MPC-CBF run from 74 to 59 steps and from clear to a collision (minimum clearance -1.35 m), while MPC-DC keeps 78 steps and its cost.'
  numbers: ["74", "59", "-1.35", "78"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-translation}
- id: B14
  paper: B
  where: 'Section V (Conclusion); Section IV, case II'
  claim: 'CBF helps the robot to avoid collision with obstacles in both cases.'
  verdict: refuted
  reason: 'The published MPC-CBF row is not a CBF condition (it is satisfied at h = -1.237 m^2, inside the obstacle), and in case II gamma = 0.7 and 0.9 drive into the simulated obstacle (clearance -0.556 m and -0.339 m).'
  numbers: ["-1.237", "-0.556", "-0.339"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B15
  paper: B
  where: 'Abstract'
  claim: 'MPC can lose recursive feasibility, a safety problem that CBFs address.'
  verdict: supported with corrections
  reason: 'With paper B''s cost and horizons the corrected CBF formulations are themselves infeasible in 9 of 32 rows (each reported with its status), and feasibility returns only with a terminal rest constraint, not with the CBF.'
  numbers: ["9", "32"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B16
  paper: B
  where: 'Section II (alpha in [0, 1], after Zeng et al.)'
  claim: 'A discrete-time CBF with a constant gamma in (0, 1] keeps the safe set invariant.'
  verdict: supported
  reason: 'The DCBF condition h(x_{k+1}) >= (1 - gamma) h(x_k) holds along all 24 DCBF runs, and no corrected row collides.'
  numbers: ["24"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B17
  paper: B
  where: 'Section V (Conclusion)'
  claim: 'MPC-DC is easier to formulate and implement; MPC-CBF needs a CBF and tuning of gamma.'
  verdict: not testable as stated
  reason: 'Ease of use is not measured; what the book measures is that the corrected CBF formulations need gamma, N and the gains chosen for feasibility: 9 of their 32 rows end infeasible.'
  numbers: ["9", "32"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B18
  paper: B
  where: 'Section V (future work)'
  claim: 'A CBF-QP with a nominal controller can be explored as another CBF-based method.'
  verdict: supported with corrections
  reason: 'The double integrator needs a higher-order CBF (relative degree two); the resulting CBF-QP never collides (no row of the 32 does) but deadlocks on the symmetric case I and becomes infeasible with large gains under the input bounds.'
  numbers: ["32"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B19
  paper: B
  where: 'Section V (future work)'
  claim: 'Disturbances and noise are worth adding to the study.'
  verdict: supported
  reason: 'Gaussian measurement noise of 0.10 m drives the plain CBF-QP 0.0234 m into the obstacle, and a 3 sigma margin restores a clearance of 0.2671 m.'
  numbers: ["0.10", "0.0234", "0.2671"]
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-noise}
- id: B20
  paper: B
  where: Abstract
  claim: 'MPC can suffer from a high computational cost.'
  verdict: not testable as stated
  reason: 'The paper reports no timing; the book finds most of its per-step cost in rebuilding the solver, which one parametric warm-started solver avoids with the same trajectories (fast and slow paths agree to 1e-6), the speed-up being machine dependent, printed and not asserted.'
  numbers: ["1e-6"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-speed}
