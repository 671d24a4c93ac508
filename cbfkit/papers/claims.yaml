# The claims ledger: the claims of the two reproduced papers, one entry per claim, each with
# its verdict and the check that decides it. Read and validated by cbfkit.papers.claims;
# rendered into book/claims.md by scripts/claims_sync.py; checked against the notebooks and
# tests by tests/test_claims.py.
#
# How it was made: a pass over each paper section by section, sentence by sentence, equation
# by equation and figure by figure. Every sentence that asserts something about the method
# (models, discretisation, each formulation as written), the results, the comparisons, the
# scope or the benefits is an entry; a sentence that repeats an entry's claim is folded into
# that entry's 'where'. The sentences left out on purpose are listed under 'omitted' with
# their kind; the book page counts both lists.
#
# Verdicts (the rubric is RUBRIC in cbfkit/papers/claims.py and is printed on the page)
#   supported | supported with corrections | refuted | not testable as stated
# Fields of an entry
#   id          A01, A02, ... (paper A), B01, ... (paper B)
#   paper       A | B
#   section     one of the paper's section headings listed under 'sections'
#   kind        method | math | result | comparison | scope | benefit | figure | provenance
#   where       section, equation, table or figure of the paper
#   claim       short paraphrase of what the paper says
#   verdict     see above
#   correction  only for 'supported with corrections': typo fixed | partly true | reinterpreted
#   reason      one or two sentences, with the numbers that decide it (math in $...$)
#   numbers     the deciding numbers exactly as the reason writes them. Each must occur in the
#               stored output of the linked check's own code cells, or in the source of the
#               linked test function (where it is asserted); a bare single digit is refused
#               (write the words printed next to it, e.g. '6 violated'). Other numbers of the
#               reason must occur somewhere in the chapter or the test file.
#   evidence    chapter: the notebook (notebooks/NN_name) whose box cites the claim (required
#                        with a check; a test alone needs no chapter)
#               check:   a MyST label (check-...) on the markdown cell that introduces the
#                        code cells holding the deciding assert and printing the numbers
#               test:    a test node id, tests/test_x.py::test_y
#               Optional only for 'not testable as stated'.
sections:
  A:
    - 'Abstract'
    - '1 Introduction'
    - '2 Literature review'
    - '3 Simulation scenario (Figures 1-4)'
    - '3.1 Mathematical model (eqs. 1-18)'
    - '3.2 Control design (eqs. 19-28, Figures 5-6)'
    - '3.3 Validation: equilibria and KKT (eqs. 29-51)'
    - '4 Results: Figures 7-10'
    - '4 Results: Tables 1-2'
    - '5 Conclusions'
  B:
    - 'Abstract'
    - 'I Introduction'
    - 'II Problem statement (model, scenarios, MPC, CBF)'
    - 'III Methods (MPC-DC, MPC-CBF)'
    - 'IV Discussion, case I (Tables I-II)'
    - 'IV Discussion, case II (Tables III-IV)'
    - 'V Conclusion'
claims:
# ------------------------------------------------------------------ paper A
- id: A01
  paper: A
  section: 'Abstract'
  kind: 'comparison'
  where: 'Abstract'
  claim: 'CBF-QP improves the steady-state error over RRT by 93 %.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'Read as a statement about Table 1 it holds: the 93 % is Table 1''s control-gain error cell, $(0.7 - 0.05)/0.7$ = 92.86 %; but it is not an error of the robot''s motion (the position error improves by 75.00 %), and whether the CBF-QP improves on RRT at all is not testable as stated, for the reason given in A33.'
  numbers: ["92.86", "75.00"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A02
  paper: A
  section: 'Abstract'
  kind: 'result'
  where: 'Abstract; Conclusions; section 4 (discussion of Figures 7 and 9)'
  claim: 'The CBF-QP controller is highly effective for collision avoidance of wheeled robots.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'On our stated scenes the body stays clear (minimum body clearance 0.2186 m with one obstacle, 0.1971 m with two) with the obstacle inflated by body radius, look-ahead distance and margin and chapter 7''s sampled-data rows, but with the obstacle on the straight path (the paper''s rows) the robot stops on the boundary 6.4497 m from its goal.'
  numbers: ["0.2186", "0.1971", "6.4497"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A03
  paper: A
  section: 'Abstract'
  kind: 'math'
  where: 'Abstract; sections 1, 2, 3.1 and 3.2 (eqs. 27-28)'
  claim: 'CBFs ensure forward invariance of the safe set, hence collision avoidance.'
  verdict: 'supported'
  reason: 'The sampled CBF-QP filter keeps $\min h$ = 1.13e-04 m$^2$ $\ge -10^{-6}$ on every run. For these sampled (zero-order-hold) runs it is the sampled-data result of chapter 10, $a\,\Delta t \le 1$ keeps $h \ge 0$ at and between samples, that predicts this, not the continuous-time forward-invariance theorem, which assumes the input changes continuously with the state.'
  numbers: ["1.13e-04"]
  evidence: {chapter: notebooks/01_cbf_basics, check: check-ch01-filter-safe}
- id: A04
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'method'
  where: 'Section 3.1, eqs. 3-7'
  claim: 'Ellipsoidal obstacles (eq. 3) and the deployment conditions (eqs. 4-7): starts and targets clear of the obstacles and of each other, straight routes free.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'Corrected (eq. 3 as a quadratic form, the labels of eqs. 4-5 swapped, the missing start/obstacle condition added), the check rejects a bad scene and names each of its 6 violated conditions; eq. 7 is not needed for safety.'
  numbers: ["6 violated"]
  evidence: {chapter: notebooks/08_multi_robot, test: "tests/test_claims_evidence.py::test_a04_bad_deployment_lists_six_violated_conditions"}
- id: A05
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'method'
  where: 'Section 3.1, eqs. 8-11'
  claim: 'The gain matrix $p_i(\tilde x)$ of eqs. 8-11, built from static and dynamic obstacle terms $g_i^s$, $g_i^d$, defines the "dynamic strategies" that steer every robot to its target without collisions.'
  verdict: 'not testable as stated'
  reason: 'The weights $\alpha_i$, $\beta_i^s$, $\beta_i^d$, the exponent $c$ and $\gamma_i$ are never given values, $p^i_{kj} \in \mathbb R^{2N\times 2N}$ does not fit eq. 8''s sum with $\gamma_i I$, and the strategy is never used in the paper''s results, so the book implements the centralized CBF-QP in its place instead of a guess.'
  numbers: []
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-field8}
- id: A06
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'math'
  where: 'Section 3.1, eqs. 2, 17-18'
  claim: 'The virtual agents are single integrators (eq. 2), and the look-ahead ("centre of mass") point of eq. 17 turns the unicycle into one, with the matrix $T_i(\theta_i)$ of eq. 18.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'With eq. 17''s plus read as a comma, eq. 18''s $T(\theta)$ is the derivative of the look-ahead point (to 1e-8 in finite differences) and its exact inverse drives the unicycles of chapter 7.'
  numbers: ["1e-8"]
  evidence: {chapter: notebooks/07_unicycle, test: "tests/test_core.py::test_lookahead_jacobian_is_derivative_and_inverse"}
- id: A07
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'result'
  where: 'Section 1 (aim); section 3.1 (problem formulation); Conclusions'
  claim: 'A centralized CBF-QP, every robot knowing all positions, avoids collisions between N robots and static obstacles.'
  verdict: 'supported'
  reason: 'Eight unicycles of the FIELD8 scene cross a field of ellipses with 0 violations and all 8 goals reached, minimum body-body clearance 0.2153 m and body-obstacle clearance 0.1601 m at the samples (and certified between them), although the paper itself shows no multi-robot run.'
  numbers: ["0.2153", "0.1601"]
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-field8}
- id: A08
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'benefit'
  where: 'Section 4 (discussion of Fig. 9)'
  claim: 'CBFs make multi-robot systems scalable, collision-free even in densely populated environments.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The safety half holds: the centralized QP solved as a sparse problem keeps N = 100 robots at 0 violations (minimum body-obstacle clearance 0.287 m) and agrees with cvxpy to 1e-3 m/s. "Scalable" is a claim about computation, which chapter 8 prints but does not assert (computation is measured by the benchmarks, not by the book''s checks), so that half is not decided here.'
  numbers: ["100", "0.287", "1e-3"]
  evidence: {chapter: notebooks/08_multi_robot, check: check-ch08-scaling}
- id: A09
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'math'
  where: 'Section 3.2, eqs. 19-25'
  claim: 'The HJ safety value function (eq. 22: min over disturbance strategies, max over controls of the worst-case $l$) is the viscosity solution of the HJI variational inequality (eq. 23), computable by dynamic programming backwards in time, and eqs. 24-25 give the optimal and the admissible safe controls.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'With the terminal condition $V(x, 0) = l(x)$ that eq. 23 omits and its garbled "max min" read as $\max_u \min_d$, the grid value converges to the closed-form wall value with observed order 2.0 (error 1.30e-03 m at 101$^2$ nodes, asserted below 2e-3 m) and its zero superlevel set is the viability kernel.'
  numbers: ["2.0", "1.30e-03"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-convergence}
- id: A10
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'math'
  where: 'Section 3.2, eqs. 27-28'
  claim: 'A function $B$ satisfying eq. 27 is a CBF, and any Lipschitz controller with values in $K_B(x)$ (eq. 28) renders its zero superlevel set forward invariant; applied to the paper''s hand-made position barrier.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'For the paper''s unicycle that can stop, the hand-made barrier satisfies the CBF inequality on its safe set, which makes that set invariant ($V = l$ to 1e-9), though not on a neighbourhood of it, so it is not a CBF in the strict sense; for a constant-speed car even that fails: heading straight at the obstacle, the car is lost from closer than the exact escape distance 1.1180 m to the centre (grid: 1.0443 m), far outside the obstacle.'
  numbers: ["1e-9", "1.0443", "1.1180"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-dubins}
- id: A11
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'method'
  where: 'Sections 3.1 and 3.2 (HJI safety under disturbances; the least-restrictive control law)'
  claim: 'The HJI variational inequality gives safety under the worst disturbance, and the least-restrictive law applies the safe optimal control only when $V$ is near zero.'
  verdict: 'supported'
  reason: 'Both value-function filters of chapter 4 (the least-restrictive switch at $V \le 0.1$ and a CBF-QP on $V$) keep $V \ge 0$ and reach the goal, while the hand-made CBF-QP gives up with $V$ = -0.202 m, from where even the optimal safety policy collides.'
  numbers: ["-0.202"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-filters}
- id: A12
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'scope'
  where: 'Section 3.2 (problem formulation, Figure 5); Conclusions'
  claim: 'Constructing a CBF for the whole safe set is hard; one that recovers a subset is practical.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The "hard" half holds: for the constant-speed car the hand-made set $\{h \ge 0\}$ is larger than the viability kernel (a car heading straight at the obstacle is lost from closer than 1.1180 m to its centre although $h > 0$ there), so a valid hand-made CBF describes a strict subset. That a subset CBF is the more practical route is not shown: chapter 4''s value-function CBF recovers the whole kernel.'
  numbers: ["1.1180"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-dubins}
- id: A13
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eqs. 34-38'
  claim: 'The Lagrangian of the CLF-CBF QP and its KKT conditions.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'With $L_fh$ in place of the printed $L_fV$ in the CBF term of the Lagrangian and of its stationarity condition, and the slack renamed, sympy''s solution of the KKT system matches the closed form to < 1e-12 (relative) on every case.'
  numbers: ["1e-12"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-sympy}
- id: A14
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, case 1'
  claim: 'Case 1 (both constraints inactive) is never applicable, since $\gamma(V) < 0$.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The conclusion holds for the paper''s equilibrium analysis: with $u = 0$ an equilibrium needs $f = 0$, so $L_fV = 0$, and inactivity then forces $\gamma(V) \le 0$, i.e. the goal (chapter 6 proves case 1 holds no other equilibrium of a driftless plant). The stated reason is wrong: $\gamma$ is class $\mathcal K$, so $\gamma(V) \ge 0$, and away from equilibria case 1 holds in 1259 of 10,000 random instances with drift.'
  numbers: ["1259", "10,000"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A15
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eqs. 39, 43, 46, 48-49'
  claim: 'The closed-form QP solutions of cases 2, 3 and 4.'
  verdict: 'supported'
  reason: 'The closed form built from these equations agrees with cvxpy/CLARABEL on 10080 random QPs with a KKT residual below 1e-14.'
  numbers: ["10080", "1e-14"]
  evidence: {chapter: notebooks/appendix_solver_check, check: check-ch05-cvxpy}
- id: A16
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eq. 47, case (i) after it and the text after eq. 49'
  claim: 'The determinant $\Delta$ may be zero or positive, with separate solutions for those cases.'
  verdict: 'refuted'
  reason: '$\Delta \le -\lVert L_gh\rVert^2/p < 0$ unless $L_gh = 0$ (case (i)''s rank loss, whose "solution $L_gh + \alpha(h) = 0$" should read $L_fh$); the largest value of $\Delta + \lVert L_gh\rVert^2/p$ over 10,000 instances is -2.17e-10, so "$\Delta > 0$" never happens.'
  numbers: ["-2.17e-10", "10,000"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A17
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eqs. 32, 33 and 50'
  claim: 'The printed regions where the CLF only, or both constraints, are active.'
  verdict: 'refuted'
  reason: 'As printed, eq. 32 misses 95 of the 3767 CLF-only instances, and eq. 50 misses 474 of the 3414 both-active instances and wrongly includes 1146 others (it divides by $L_fV + \gamma(V)$, which can be negative).'
  numbers: ["95", "3767", "474", "3414", "1146"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A18
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eq. 44'
  claim: 'The region where only the CBF constraint is active.'
  verdict: 'supported'
  reason: 'Eq. 44 predicts case 3 exactly on 10,000 random instances, with 0 missed of 1560 and 0 wrongly included.'
  numbers: ["10,000", "1560"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-regions}
- id: A19
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eqs. 40-42'
  claim: 'Interior equilibria satisfy $f = p\gamma(V)\,G\nabla V$.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'Read as a scalar condition (eq. 41 is not the control law), it predicts the wind example''s equilibrium at 0.3684 m from the goal, where the simulated paths end.'
  numbers: ["0.3684"]
  evidence: {chapter: notebooks/05_clf_cbf_kkt, check: check-ch05-wind}
- id: A20
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eqs. 29-31 and 51'
  claim: 'The closed-loop equilibria are the goal, interior equilibria and boundary equilibria.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'The decomposition holds once eq. 31 stacks $f$, $G\nabla V$ and $G\nabla h$ as columns (it writes rows) and eq. 51(i)''s "for all $x$" is dropped: every equilibrium located numerically is the goal or a predicted case-4 point on the boundary, with residual $\lvert f_{cl}\rvert$ < 1e-9 and eigenvalues matching the theorem; chapter 6 derives the sets without the region conditions of eqs. 30-33.'
  numbers: ["1e-9"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-equilibria}
- id: A21
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, text after eq. 31'
  claim: 'Interior equilibria are safe and stable states; boundary equilibria are states at risk of violating safety.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'Interior equilibria can be safe and attracting (chapter 5''s wind example, entry A19), but boundary equilibria lie on $h = 0$, which is safe, and can be stable nodes, with eigenvalues -55.556 and -1.000 behind the flat ellipse: they are undesired (the robot stops short of its goal), not at risk of violating safety.'
  numbers: ["-55.556", "-1.000"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-equilibria}
- id: A22
  paper: A
  section: '2 Literature review'
  kind: 'math'
  where: 'Sections 1 and 2 (CLFs give asymptotic stability of tracking and goal convergence, citing [11])'
  claim: 'The CLF constraint makes the goal asymptotically stable.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The goal is asymptotically stable but non-hyperbolic, so the distance decays only algebraically, still 0.0911 m after 10 s from 3 m with p = 10.'
  numbers: ["0.0911", "10"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-sse}
- id: A23
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'result'
  where: 'Section 4 (discussion of Figure 10); Conclusions ("enhanced stability")'
  claim: 'With CBFs the WMR achieves globally asymptotically stable tracking, even under external disturbances.'
  verdict: 'refuted'
  reason: 'Every bounded obstacle creates a boundary equilibrium, and behind a flat ellipse it is a stable node that captures a fraction 0.473 of the starting grid.'
  numbers: ["0.473"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-basins}
- id: A24
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'result'
  where: 'Section 4 (discussion of Figs. 7-8)'
  claim: 'WMRs do not halt at obstacles; they adjust their trajectories and continue to their targets.'
  verdict: 'refuted'
  reason: 'With the obstacle on the straight path the CBF-QP robot stops on the boundary for good, 6.4497 m from the goal, which it never reaches (a boundary equilibrium, chapter 6).'
  numbers: ["6.4497"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A25
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'result'
  where: 'Section 4, Figures 7 and 9 (and the narrative: straight path first, then a shortcut around the obstacle)'
  claim: 'The WMR avoids one and two obstacles by maneuvering around them and reaches its goal.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'Reproduced qualitatively on our own fully stated scenes (the paper gives no geometry): the goal is reached at 17.05 s with one obstacle and 25.30 s with two, while the nominal law alone drives the body 0.5221 m into the obstacle.'
  numbers: ["17.05", "25.30", "0.5221"]
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A26
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'figure'
  where: 'Section 4 and Conclusions (Figures 8 and 10, states response)'
  claim: 'Barrier values and control effort decrease at different rates, the barriers moderately and the effort rapidly, until equilibrium.'
  verdict: 'not testable as stated'
  reason: 'Without the scene, gains, bounds or a definition of the plotted "control barriers", the shape of the curves cannot be compared; our own runs only show the barrier values dipping towards zero and recovering.'
  numbers: []
  evidence: {chapter: notebooks/07_unicycle, check: check-ch07-body-clear}
- id: A27
  paper: A
  section: '2 Literature review'
  kind: 'benefit'
  where: 'Sections 1, 2 and 4 (real time, computational efficiency)'
  claim: 'CBF-QP is computationally efficient and suitable for real-time safety-critical control.'
  verdict: 'supported'
  reason: 'Measured as a bound that holds on any machine: the CBF-QP''s controller time per step stays below 5 ms, one tenth of the 50 ms control period of chapter 9''s scenes (a margin of ten, and more than ten times the times measured on the build machine), and the AMPC needs more time per step than the CBF-QP on both scenes. The paper itself states no hardware, period or solve time.'
  numbers: ["5 ms", "50 ms"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A28
  paper: A
  section: '2 Literature review'
  kind: 'math'
  where: 'Section 2 (weaknesses of CBF-QP)'
  claim: 'The QP solver of a CBF-QP may converge to local solutions.'
  verdict: 'refuted'
  reason: 'The CLF-CBF QP is strictly convex with a unique optimum, which the closed form attains with a largest duality gap below 1e-14 over 10080 instances.'
  numbers: ["1e-14", "10080"]
  evidence: {chapter: notebooks/appendix_solver_check, check: check-ch05-cvxpy}
- id: A29
  paper: A
  section: '2 Literature review'
  kind: 'result'
  where: 'Sections 1, 2 and 4 (robustness to disturbances)'
  claim: 'CBF-QP ensures safe trajectories even in the presence of external disturbances.'
  verdict: 'refuted'
  reason: 'Under a worst-case disturbance of 0.2 m/s the nominal CBF-QP enters the obstacle, to a clearance of -0.0855 m (within the input-to-state-safety bound 0.0950 m); only the robust CBF keeps a clearance, 0.0090 m.'
  numbers: ["-0.0855", "0.0950", "0.0090"]
  evidence: {chapter: notebooks/10_robustness, test: "tests/test_claims_evidence.py::test_a29_worst_disturbance_penetrates_within_the_issf_bound"}
- id: A30
  paper: A
  section: '2 Literature review'
  kind: 'benefit'
  where: 'Sections 1 and 2 (dynamic obstacles)'
  claim: 'CBF-QP is particularly effective with dynamic (moving) obstacles.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'Only while the input bound exceeds the obstacle''s speed; a robot limited to 0.60 m/s facing a 1.00 m/s obstacle makes the QP infeasible at 3.50 s, while 1.50 m/s stays safe.'
  numbers: ["0.60", "1.00", "3.50", "1.50"]
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-input-bounds}
- id: A31
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'comparison'
  where: 'Table 1 and section 4 (text on Table 1, "superior efficiency and precision")'
  claim: 'CBF-QP beats RRT in settling time, rise time and error for position, velocity and control gain.'
  verdict: 'refuted'
  reason: 'On our stated scenes, with the same robot, bounds and cruise speed, the CBF-QP settles later than the tracked RRT path, a % change of -6.2 on S1 and -35.6 on S2 where the paper prints +11 %.'
  numbers: ["-6.2", "-35.6"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A32
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'comparison'
  where: 'Table 2 and section 4 (text on Table 2); Conclusions'
  claim: 'CBF-QP beats adaptive MPC in every metric (42-99 % better).'
  verdict: 'refuted'
  reason: 'The AMPC settles first on both scenes (13.90 s against the CBF-QP''s 15.45 s on S1, 14.45 s against 20.70 s on S2), a % change of -11.2 and -43.3 where the paper prints +42 %.'
  numbers: ["13.90", "15.45", "14.45", "20.70", "-11.2", "-43.3"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A33
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'comparison'
  where: 'Tables 1-2 (steady-state error columns); section 4; Conclusions'
  claim: 'CBF-QP improves the steady-state error by 75-99 % over RRT and 94-99 % over AMPC.'
  verdict: 'not testable as stated'
  reason: 'The paper defines no error metric or horizon; with ours every method converges (every final error below 1e-3 m except the CBF-QP''s own 2.64e-03 m on S2), so the percentages have no counterpart.'
  numbers: ["1e-3", "2.64e-03"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A34
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'benefit'
  where: 'Tables 1-2, control gain (J) row; section 4 (reduced energy consumption); Conclusions (efficient energy utilization)'
  claim: 'CBF-QP needs 50-94 % less control gain and less energy than RRT and AMPC.'
  verdict: 'not testable as stated'
  reason: 'A "control gain (J)" has no definition; with our control-energy reading the CBF-QP''s energy settles later, a % change of -6.7 against RRT on S1 and -38.5 against AMPC on S2.'
  numbers: ["-6.7", "-38.5"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A35
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'result'
  where: 'Tables 1-2, "% change" columns'
  claim: 'The percentage columns follow from the tables'' cells.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'Seventeen of the 18 cells are 100 (baseline - CBF-QP)/baseline rounded; Table 2''s position error cell is 98.75 %, printed 98 %.'
  numbers: ["98.75"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A36
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'result'
  where: 'Section 4, text on Table 2'
  claim: 'Against AMPC the WMR''s position and velocity improve by 42 % and 54 %.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'These are the settling-time cells, (1.7 - 0.98)/1.7 = 42.35 % and (1.9 - 0.88)/1.9 = 53.68 %, not improvements of position and velocity themselves.'
  numbers: ["42.35", "53.68"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A37
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'result'
  where: 'Tables 1-2, CBF-QP columns (position error 0.005 m)'
  claim: 'The CBF-QP has a steady-state position error of 0.005 m.'
  verdict: 'not testable as stated'
  reason: 'For a CLF-CBF QP the distance left after a finite run depends on the gains and the horizon, from 0.5957 m (p = 0.1) to 0.0248 m (p = 1000) after 10 s from 3 m, none of which the paper states.'
  numbers: ["0.5957", "0.0248", "1000"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-sse}
- id: A38
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'comparison'
  where: 'Sections 2 and 4 (RRTs explore well but lack real-time safety enforcement)'
  claim: 'RRTs find feasible paths but cannot enforce safety constraints in real time.'
  verdict: 'supported'
  reason: 'With a longer carrot an RRT run clips an obstacle (minimum body clearance -0.0159 m) although its plan is collision-free, while CBF-RRT on the same plans keeps 0.1998 m.'
  numbers: ["-0.0159", "0.1998"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-rrt-collides}
- id: A39
  paper: A
  section: '5 Conclusions'
  kind: 'benefit'
  where: 'Conclusions (future work)'
  claim: 'A hybrid CBF-RRT would combine the CBF''s safety with the RRT''s exploration.'
  verdict: 'supported'
  reason: 'On the scene with the obstacle on the straight line CBF-RRT reaches the goal in 100% of the runs with a positive clearance, where the CBF-QP alone stalls 6.450 m from the goal.'
  numbers: ["100%", "6.450"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-cbf-rrt}
- id: A40
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'scope'
  where: 'Section 4 (hybrid system verification)'
  claim: 'CBFs enforce safety across the continuous and discrete dynamics of hybrid systems.'
  verdict: 'not testable as stated'
  reason: 'The paper has no hybrid system; the nearest case the book tests, a continuous-time CBF under a held (sampled) input, loses safety in some runs, each of them with the gain times the period above 1.'
  numbers: []
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-sampling}
- id: A41
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'math'
  where: 'Section 3.1, eq. 16'
  claim: 'Eq. 16 gives the unicycle inputs as $T_i^{-1}$ applied to $k(x_i - P_i + \dot x_i)$, the virtual agent''s position and velocity inside one gain.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'As printed the look-ahead point tracks a moving reference only for $k = 1$: with $k = 2$ and a reference moving at 0.5 m/s it settles 0.2500 m away; with the reference velocity moved outside the gain, $T_i^{-1}(\dot x_i + k(x_i - P_i))$, the error vanishes (below 1e-6 m).'
  numbers: ["0.2500", "1e-6"]
  evidence: {test: "tests/test_claims_evidence.py::test_eq16_as_printed_tracks_a_moving_reference_only_for_k_equal_1"}
- id: A42
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'method'
  where: 'Section 3.1, eq. 1 and Figure 4; Conclusions'
  claim: 'Each WMR is a unicycle with a passive wheel (eq. 1), the position being the midpoint of the wheel axle.'
  verdict: 'not testable as stated'
  reason: 'A modelling choice, not a result: the paper gives no wheel base, speed or rate bounds and shows no run that could be compared with the model; the book uses eq. 1 with stated bounds in chapters 7-9, and its look-ahead point (A06) is exact for it.'
  numbers: []
- id: A43
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'math'
  where: 'Section 3.1, eq. 12'
  claim: 'The dynamic strategy (eq. 12) gives each agent its input $u_i$.'
  verdict: 'not testable as stated'
  reason: 'Eq. 12 writes $u_i$ in terms of $\dot x_i$, which eq. 2 sets equal to $u_i$, so the input appears on both sides; the matrices $N^i_{ij}$ are never defined and $\zeta$ is only given by eqs. 13-14, so the law cannot be evaluated.'
  numbers: []
- id: A44
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'math'
  where: 'Section 3.1, eqs. 13-14'
  claim: 'Eqs. 13 and 14 give the derivatives $\dot\zeta_i$, $\dot\zeta_j$ of the strategies along the $i$ and $j$ directions.'
  verdict: 'not testable as stated'
  reason: 'Eq. 13 sums over the index $i$ it defines, $\dot\zeta_j$ in eq. 14 uses $R_i$ with the opposite sign to eq. 13, and the weights are undefined; the errata page gives the nearest well-formed reading (a gradient flow on the $\zeta$ variables), which the paper''s results never use.'
  numbers: []
- id: A45
  paper: A
  section: '3.1 Mathematical model (eqs. 1-18)'
  kind: 'math'
  where: 'Section 3.1, eq. 15 and the text before it'
  claim: 'The state equation (eq. 15) describes the WMRs in collision avoidance, with $v_i$, $\omega_i$ computed by a QP that minimises a cost under the CBF constraints.'
  verdict: 'not testable as stated'
  reason: 'Eq. 15''s left side has three components and its right side is eq. 12''s two-dimensional expression, and the QP the text mentions (cost, constraints, gains) is never written down for the unicycle, so neither can be evaluated; the book writes its own CBF-QP in chapters 7 and 8.'
  numbers: []
- id: A46
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'math'
  where: 'Section 3.2, eq. 26'
  claim: 'Along any optimal trajectory $\dot l(x(t)) = \dot V(x(t), t) \ge 0$.'
  verdict: 'refuted'
  reason: 'It is $V$, not $l$, that never decreases along the optimal safe control: for the double integrator braking at its bound towards a wall, $V$ stays 0.50 m while $l$ falls at -1.00 m/s.'
  numbers: ["0.50", "-1.00"]
  evidence: {test: "tests/test_claims_evidence.py::test_eq26_along_the_optimal_safe_control_l_decreases_while_v_is_constant"}
- id: A47
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'method'
  where: 'Section 3.2, text after eq. 28'
  claim: 'A CBF-QP, minimising the distance between $u$ and a reference $u_{ref}$ subject to eq. 28, can serve as an online safety filter for any reference control signal of a control-affine system.'
  verdict: 'supported'
  reason: 'Chapter 9 filters the RRT path tracker''s reference (CBF-RRT): on the same plans where the unfiltered tracker clips an obstacle, the filter keeps a minimum body clearance of 0.1998 m.'
  numbers: ["0.1998"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-rrt-collides}
- id: A48
  paper: A
  section: 'Abstract'
  kind: 'provenance'
  where: 'Abstract; section 3 (first paragraph)'
  claim: 'The entire system was simulated in MATLAB/Simulink.'
  verdict: 'not testable as stated'
  reason: 'No model file, code, scene, gain or bound is published, so the simulation cannot be rerun; every number of this book comes from its own Python runs on stated scenes.'
  numbers: []
- id: A49
  paper: A
  section: '3 Simulation scenario (Figures 1-4)'
  kind: 'figure'
  where: 'Section 3, Figure 1 and the two paragraphs on it'
  claim: 'The simulation checks for obstacles, computes the distance and an objective function, configures the algorithm, detects collisions and stores data, computes avoidance strategies, and so yields an optimal path (Figure 1).'
  verdict: 'not testable as stated'
  reason: 'The flow chart names steps (objective function, terminal criteria, monitoring) that no equation, parameter or result of the paper defines, so there is nothing to run; the controller of the results is a CBF-QP, which yields a feedback law, not an optimal path.'
  numbers: []
- id: A50
  paper: A
  section: '3 Simulation scenario (Figures 1-4)'
  kind: 'figure'
  where: 'Section 3, Figure 2 (reproduced from [3]) and the paragraph on it'
  claim: 'Figure 2 shows a WMR''s planned path, a possible collision and its manoeuvring area.'
  verdict: 'not testable as stated'
  reason: 'The figure is taken from another work ([3]) and carries no data of this paper''s method; it illustrates the problem rather than a result.'
  numbers: []
- id: A51
  paper: A
  section: '3 Simulation scenario (Figures 1-4)'
  kind: 'figure'
  where: 'Section 3, Figure 3 and the paragraph on it'
  claim: 'The collision avoidance and object detection algorithm of Figure 3: drive mode, sweeping, object detection, speed control and decision, edge detection, fault tolerance.'
  verdict: 'not testable as stated'
  reason: 'None of these steps (sensing, edge detection, fault tolerance) appears in the method of sections 3.1-3.3 or in the results, so the algorithm cannot be tested against them.'
  numbers: []
- id: A52
  paper: A
  section: '3.2 Control design (eqs. 19-28, Figures 5-6)'
  kind: 'figure'
  where: 'Section 3.2, Figure 6 and the paragraph on it; Conclusions (data buffer, model-based rollout)'
  claim: 'The CBF-QP architecture of Figure 6: the control is sent to the plant when both an MPC and a learned CBF-QP are safe, feedback is checked for unsafe rollout and sent to a data buffer used for model-based rollout with input preference.'
  verdict: 'not testable as stated'
  reason: 'The architecture is cited from other work ([23]-[25]); no MPC, learned CBF, data buffer or rollout appears in any equation, parameter or result of the paper, so it is not the controller whose numbers Tables 1-2 report.'
  numbers: []
- id: A53
  paper: A
  section: '1 Introduction'
  kind: 'scope'
  where: 'Section 1 (novelty); section 4 ("revolutionized"); Conclusions'
  claim: 'The novelty of the work is the application of CBF-QP to real-time, safety-critical collision avoidance in dynamic agricultural environments, a significant advancement over traditional approaches.'
  verdict: 'not testable as stated'
  reason: 'No agricultural scene, moving obstacle or real-time hardware appears in the results, and the CBF-QP itself is established work (the paper cites it), so neither the application nor the advance over unnamed traditional approaches can be checked.'
  numbers: []
- id: A54
  paper: A
  section: '1 Introduction'
  kind: 'benefit'
  where: 'Section 1 (aim)'
  claim: 'The centralized CBF approach is a significant improvement over traditional single-agent navigation methods, enhancing safety and efficiency.'
  verdict: 'not testable as stated'
  reason: 'No single-agent method is compared and no efficiency measure is defined.'
  numbers: []
- id: A55
  paper: A
  section: '2 Literature review'
  kind: 'comparison'
  where: 'Section 2 (weaknesses of CBF-QP)'
  claim: 'CBF-QP may not always produce globally optimal trajectories, especially in complex environments.'
  verdict: 'supported'
  reason: 'With the obstacle on the straight line (scene S0) the CBF-QP alone stalls 6.450 m from its goal on a boundary equilibrium, while CBF-RRT, with a plan around the obstacle, reaches it.'
  numbers: ["6.450"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-cbf-rrt}
- id: A56
  paper: A
  section: '2 Literature review'
  kind: 'comparison'
  where: 'Section 2 (weaknesses of CBF-QP)'
  claim: 'The effectiveness of CBF-QP depends on the design of the barrier functions, which can be challenging for highly nonlinear systems.'
  verdict: 'supported'
  reason: 'For the constant-speed (Dubins) car the natural hand-made barrier is not a valid CBF: heading straight at the obstacle the car is lost from closer than 1.1180 m to its centre although $h > 0$ there.'
  numbers: ["1.1180"]
  evidence: {chapter: notebooks/04_hj_reachability, check: check-ch04-dubins}
- id: A57
  paper: A
  section: '2 Literature review'
  kind: 'comparison'
  where: 'Sections 2 and 4 (AMPC: finite-horizon, globally or near-optimal, adaptive, better long-term planning)'
  claim: 'AMPC optimises over a finite horizon, giving globally optimal or near-optimal trajectories, adapts to changing dynamics and plans better in the long term than reactive CBF-QP.'
  verdict: 'not testable as stated'
  reason: 'The paper runs no AMPC of its own that is described (Table 2''s column cites [22]) and defines no optimality or adaptation measure; in chapter 9 our AMPC, which sees 1 s ahead, does settle first on both scenes (A32).'
  numbers: []
- id: A58
  paper: A
  section: '2 Literature review'
  kind: 'comparison'
  where: 'Sections 2 and 4 (computational burden of AMPC)'
  claim: 'AMPC''s computational complexity can limit its use in real-time systems with strict timing requirements.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The AMPC is the slower controller, but on chapter 9''s scenes it stays below 25 ms per step, half the 50 ms control period, so its burden does not limit real-time use there; the bound is asserted, with a margin of ten over the times measured on the build machine.'
  numbers: ["25 ms", "50 ms"]
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-claims}
- id: A59
  paper: A
  section: '4 Results: Tables 1-2'
  kind: 'provenance'
  where: 'Tables 1-2, baseline columns ("RRT [26]", "AMPC [22]")'
  claim: 'The baselines'' numbers: Table 1''s RRT column is attributed to [26] and Table 2''s AMPC column to [22].'
  verdict: 'not testable as stated'
  reason: 'The paper does not say whether it ran these baselines or copied their numbers from the cited works, on which scene, or with which metric; our copy has no reference list, and the CBF-QP cells are identical in both tables (0.98, 0.67, 0.005, ...), so one run is compared against two unrelated sources. Chapter 9 runs all baselines on the same stated scenes instead.'
  numbers: []
  evidence: {chapter: notebooks/09_baselines, check: check-ch09-arithmetic}
- id: A60
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'figure'
  where: 'Section 4, Figure 7 (obstacles in the first and second quadrants, WMRs in the third)'
  claim: 'In Figure 7 the obstacles lie in the first and second quadrants and the WMRs operate in the third, which highlights navigation among obstacles distributed across several regions.'
  verdict: 'not testable as stated'
  reason: 'Our copy of the paper has no figure images, and the paper gives no coordinates, so the arrangement cannot be reproduced; a path in the third quadrant would not meet obstacles in the first and second.'
  numbers: []
- id: A61
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'benefit'
  where: 'Section 4 (situational awareness and visual cues); Conclusions'
  claim: 'By leveraging situational awareness and visual cues the system ensures efficient, collision-free navigation.'
  verdict: 'not testable as stated'
  reason: 'No sensing, vision or perception model appears in the method or the results; every run (the paper''s and the book''s) assumes exact positions.'
  numbers: []
- id: A62
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'figure'
  where: 'Section 4, Figure 8 (impacts, temporary instability, energy to restore initial conditions)'
  claim: 'After an impact the WMR becomes temporarily unstable and is quickly stabilised by the instantaneous activation of the control barriers, which spend energy to restore the initial conditions (positive effort drives the states back, negative effort dissipates energy).'
  verdict: 'not testable as stated'
  reason: 'No impact or disturbance is modelled in the paper''s runs, and a CBF-QP drives the state to the goal, not back to its initial condition; without data behind Figure 8 the narrative cannot be compared.'
  numbers: []
- id: A63
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'figure'
  where: 'Section 4, Figures 8 and 10 (nonlinear position and velocity; velocity recovers nonlinearly, position linearly; first barrier needs the most energy)'
  claim: 'In Figure 10 the velocity recovers nonlinearly and the position linearly, the control effort falls rapidly for velocity and gradually for position, and the first barrier requires substantial energy.'
  verdict: 'not testable as stated'
  reason: 'The scene, gains and the plotted "barrier gains" are undefined; in our runs the position of a CLF-CBF QP is not restored linearly (it decays algebraically near the goal, A22).'
  numbers: []
- id: A64
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'benefit'
  where: 'Section 4 (less restrictive than traditional methods; real-time guarantees without compromising performance; minimal deviation from the desired path)'
  claim: 'CBFs are less restrictive and more flexible than traditional, overly conservative constraints, and give real-time safety guarantees without compromising performance, minimising deviations from the desired path.'
  verdict: 'not testable as stated'
  reason: 'No traditional constraint is compared and "performance" is undefined; the minimal deviation holds by construction of the QP, and where performance is measured (settling time, A31) the CBF-QP is slower than the baselines.'
  numbers: []
- id: A65
  paper: A
  section: '5 Conclusions'
  kind: 'benefit'
  where: 'Conclusions (braking mechanisms; monitoring speed, distance and hazards)'
  claim: 'The system navigates by monitoring speed, distance and potential hazards and applies braking automatically when a collision becomes unavoidable, reducing injuries, damage and crop losses.'
  verdict: 'not testable as stated'
  reason: 'Neither monitoring nor braking is part of the method or the results, and no injury, damage or crop-loss measure exists.'
  numbers: []
- id: A66
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'benefit'
  where: 'Section 3.3 (text after eq. 33: the Lagrangian and KKT conditions)'
  claim: 'The KKT conditions ensure that the optimal solution is both feasible and efficient.'
  verdict: 'not testable as stated'
  reason: '"Efficient" has no meaning for a KKT point; that the KKT point is the unique optimum of the convex QP is entry A28.'
  numbers: []
- id: A67
  paper: A
  section: '2 Literature review'
  kind: 'benefit'
  where: 'Section 2 (CBF-QP combined with CLFs)'
  claim: 'CBF-QP can be combined with CLFs to achieve both safety and stability.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'Safety holds, but stability only locally: the CLF-CBF QP creates boundary equilibria, and behind a flat ellipse a stable one captures a fraction 0.473 of the starting grid.'
  numbers: ["0.473"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-basins}
- id: A68
  paper: A
  section: '3.3 Validation: equilibria and KKT (eqs. 29-51)'
  kind: 'math'
  where: 'Section 3.3, eq. 45 and its solutions (i)-(ii)'
  claim: 'The case-3 equilibria solve eq. 45, with solutions (i) $f = 0$ and $G\nabla V = 0$, and (ii) $f = kG\nabla V$, for which eq. 45 becomes $\alpha(h) = 0$ on $\partial\mathcal C$.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'Eq. 45 itself is right, but its solution list has $\nabla V$ where $\nabla h$ is meant ($f = 0$ forces $\alpha(h) = 0$, $f$ must be parallel to $G\nabla h$); and for the paper''s driftless plants case 3 holds no equilibrium at all (with $u = 0$ the slack vanishes and CLF inactivity would need $\gamma(V) < 0$): every equilibrium located numerically is the goal or a case-4 point, with residual < 1e-9.'
  numbers: ["1e-9"]
  evidence: {chapter: notebooks/06_equilibria, check: check-ch06-equilibria}
- id: A69
  paper: A
  section: '4 Results: Figures 7-10'
  kind: 'benefit'
  where: 'Section 4 (after Fig. 8: "a highly adaptive and resilient system ... agricultural fields with uneven terrain and dynamic obstacles")'
  claim: 'The CBF-QP controller yields a highly adaptive and resilient system that operates safely in complex environments such as agricultural fields with uneven terrain.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The paper simulates only the kinematic model, so its results cannot show this; chapter 11 drives a MuJoCo differential-drive robot over wet to dry soil, slopes, bumps, payloads and actuation delay: no body touches an obstacle in its scenes with either filter (smallest body clearance 0.15 m with the kinematic margin, 0.31 m with the robust one), but the kinematic guarantee no longer covers the robot, and a margin from a measured bound on the velocity error is what restores one. Moving obstacles are not part of this test.'
  numbers: ["0.15", "0.31"]
  evidence: {chapter: notebooks/11_physics, check: check-ch11-campaign}
# ------------------------------------------------------------------ paper B
- id: B01
  paper: B
  section: 'II Problem statement (model, scenarios, MPC, CBF)'
  kind: 'math'
  where: 'Section II (CBF), eq. 8'
  claim: 'For a control-affine system the CBF condition (8) keeps the state in the safe set.'
  verdict: 'supported'
  reason: 'The sampled CBF-QP filter keeps $\min h$ = 1.13e-04 m$^2$ $\ge -10^{-6}$ on every run of the single-integrator scene; for sampled runs it is the sampled-data result ($a\,\Delta t \le 1$, chapter 10), not the continuous-time condition (8) alone, that predicts this.'
  numbers: ["1.13e-04"]
  evidence: {chapter: notebooks/01_cbf_basics, check: check-ch01-filter-safe}
- id: B02
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'result'
  where: 'Table I'
  claim: 'The travel times and total costs of MPC-DC at N = 5, 9, 13, 20 in case I.'
  verdict: 'supported'
  reason: 'All four times and costs are reproduced to the printed digits with casadi 3.6.5 (costs 780260, 901565, 908592, 650552).'
  numbers: ["780260", "901565", "908592", "650552"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B03
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'result'
  where: 'Section IV, case I, Table I and Figure 1'
  claim: 'MPC-DC barely avoids the static obstacle at every horizon (a glancing collision with its edge).'
  verdict: 'supported'
  reason: 'At every N the sampled states touch the inflated disc (clearance -2e-09 m, inside the 1e-3 m touching band) and the path between samples dips inside it (clearance -0.000125 m at N = 5, down to -0.00203 m at N = 13): a glancing contact.'
  numbers: ["-2e-09", "-0.000125", "-0.00203"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-contact}
- id: B04
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'result'
  where: 'Section IV, case I, Table I'
  claim: 'As the prediction horizon N increases, the total travel time decreases.'
  verdict: 'supported'
  reason: 'The reproduced times fall from 10.8 s (N = 5) through 8.6 s and 7.8 s to 7.2 s (N = 20).'
  numbers: ["10.8", "8.6", "7.8", "7.2"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B05
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'comparison'
  where: 'Section IV, case I, Table II and Figure 2'
  claim: 'MPC-CBF avoids the obstacle better and earlier than MPC-DC.'
  verdict: 'supported'
  reason: 'Every Table II run keeps at least 1.34 m from the inflated disc, which MPC-DC touches, and turns earlier: MPC-CBF leaves the start-goal diagonal 5.64 m or farther from the obstacle centre, MPC-DC 4.47 m or closer.'
  numbers: ["1.34", "5.64", "4.47"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-contact}
- id: B06
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'result'
  where: 'Section IV, case I, Fig. 2'
  claim: 'The smaller $\gamma$, the further the robot stays from the obstacle.'
  verdict: 'supported'
  reason: 'The minimum clearance falls from 1.87 m ($\gamma$ = 0.2) through 1.61 m and 1.53 m to 1.34 m ($\gamma$ = 0.9).'
  numbers: ["1.87", "1.61", "1.53", "1.34"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-contact}
- id: B07
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II, Table III and Figure 3'
  claim: 'MPC-DC fails to avoid collision at every horizon N.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'Judged as B03 is: the sampled states touch the static disc at every N (-2e-09 m) and the path between samples dips inside it, down to -0.000255 m, the same glancing contact that case I calls "Barely"; against the moving obstacle as simulated the rows only touch or clear it, and the printed collision column follows the author''s animation (entry B11).'
  numbers: ["-2e-09", "-0.000255"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-contact}
- id: B08
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II, Table III'
  claim: 'As N increases, the total travel time tends to decrease.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The time falls from 10.8 s (N = 5) to 7.0 s (N = 8) but then rises again to 7.8 s (N = 20).'
  numbers: ["10.8", "7.0", "7.8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B09
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II, Table III'
  claim: 'As N increases, the total cost tends to increase.'
  verdict: 'refuted'
  reason: 'The largest cost belongs to the shortest horizon, 752102 at N = 5, against 599406 at N = 8 and 644428 at N = 20.'
  numbers: ["752102", "599406", "644428"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B10
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II, Table IV'
  claim: 'Smaller $\gamma$ gives a longer travel time and a higher total cost.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'Cost falls monotonically from 2405130 ($\gamma$ = 0.2) to 1190030 ($\gamma$ = 0.9), but the time is not monotone, 8.7 s at $\gamma$ = 0.7 against 8.8 s at 0.9.'
  numbers: ["2405130", "1190030", "8.7", "8.8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B11
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II, Table IV'
  claim: 'MPC-CBF with $\gamma$ = 0.2 and 0.5 collides with the moving obstacle; $\gamma$ = 0.7 and 0.9 avoid it.'
  verdict: 'refuted'
  reason: 'The verdicts are inverted against the simulated obstacle, $\gamma$ = 0.2 clears it by 0.444 m while $\gamma$ = 0.7 drives 0.556 m deep into it; the printed column follows the animation''s 2 m/s obstacle (8/8 agreement).'
  numbers: ["0.444", "0.556", "8/8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B12
  paper: B
  section: 'III Methods (MPC-DC, MPC-CBF)'
  kind: 'math'
  where: 'Section III (MPC-CBF formulation, its CBF row)'
  claim: 'The MPC-CBF row is a CBF condition built from the Euclidean distance.'
  verdict: 'refuted'
  reason: 'The paper''s printed row is continuous-time and, for the double integrator''s position barrier ($L_gh = 0$), has no input in it; the implemented row holds inside the obstacle, $h(X_0)$ = -1.237 m$^2$ with a row value of 11.505, because it multiplies the gradient by the next position instead of the displacement.'
  numbers: ["-1.237", "11.505"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-cbf-row}
- id: B13
  paper: B
  section: 'III Methods (MPC-DC, MPC-CBF)'
  kind: 'method'
  where: 'Section III (MPC-CBF: "h is the same as the Euclidean distance function of MPC-DC")'
  claim: 'The MPC-CBF barrier $h$ is the same distance function as MPC-DC''s, so its safety row depends only on where the robot is relative to the obstacles.'
  verdict: 'refuted'
  reason: 'The implemented row depends on absolute position: moving the whole case I scene by (-5, -5) changes the MPC-CBF run from 74 to 59 steps and from clear to a collision (minimum clearance -1.35 m), while MPC-DC keeps 78 steps and its cost.'
  numbers: ["74", "59", "-1.35", "78"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-translation}
- id: B14
  paper: B
  section: 'V Conclusion'
  kind: 'comparison'
  where: 'Section V (Conclusion); section IV, case II (Figure 4)'
  claim: 'CBF helps the robot to avoid collision with obstacles in both cases.'
  verdict: 'refuted'
  reason: 'The published MPC-CBF row is not a CBF condition (it is satisfied inside the obstacle, entry B12), and in case II $\gamma$ = 0.7 and 0.9 drive into the simulated obstacle (clearance -0.556 m and -0.339 m).'
  numbers: ["-0.556", "-0.339"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B15
  paper: B
  section: 'Abstract'
  kind: 'scope'
  where: 'Abstract'
  claim: 'MPC can lose recursive feasibility in some situations.'
  verdict: 'supported'
  reason: 'With paper B''s cost and horizons, the corrected MPC formulations of chapter 3 end infeasible in 9 of 32 rows (each reported with its status; the output reads 23/32 reached the goal, 9 ended infeasible), and feasibility returns only with a terminal rest constraint.'
  numbers: ["23/32", "9 ended infeasible"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B16
  paper: B
  section: 'II Problem statement (model, scenarios, MPC, CBF)'
  kind: 'math'
  where: 'Section II (alpha in [0, 1], after Zeng et al.)'
  claim: 'The CBF condition (8) keeps the state safe with $\alpha$ a scalar in $[0, 1]$, as in Zeng et al.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'A scalar in $[0, 1]$ is the range of the discrete-time condition $h(x_{k+1}) \ge (1 - \gamma) h(x_k)$ of Zeng et al., not of the continuous-time condition (8) to which the paper attaches it; read that way, the DCBF condition holds along all 24 DCBF runs and no corrected row collides at the samples; between samples, where the condition says nothing, two of them cut into the disk by millimetres, which chapter 3''s inter-sample rows remove (its table of runs with and without them).'
  numbers: ["24"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B17
  paper: B
  section: 'V Conclusion'
  kind: 'comparison'
  where: 'Section V (Conclusion)'
  claim: 'MPC-DC is easier to formulate and implement; MPC-CBF needs a CBF and tuning of $\gamma$.'
  verdict: 'not testable as stated'
  reason: 'Ease of use is not measured; what the book measures is that the corrected CBF formulations need $\gamma$, N and the gains chosen for feasibility: 9 of their 32 rows end infeasible (the output reads 9 ended infeasible).'
  numbers: ["9 ended infeasible"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B18
  paper: B
  section: 'V Conclusion'
  kind: 'method'
  where: 'Section V (future work)'
  claim: 'A CBF-QP with a nominal controller can be explored as another CBF-based method.'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The double integrator needs a higher-order CBF (relative degree two); the resulting CBF-QP never collides (no row of the 32 does, asserted), but it is no drop-in alternative: chapter 3 shows it deadlocking on the symmetric case I and becoming infeasible with large gains under the input bounds, which its check prints but does not assert.'
  numbers: ["32"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-corrected}
- id: B19
  paper: B
  section: 'V Conclusion'
  kind: 'scope'
  where: 'Section V (future work)'
  claim: 'Disturbances and noise are worth adding to the study.'
  verdict: 'not testable as stated'
  reason: 'A recommendation for further study can be neither supported nor refuted; chapter 10 studies it: Gaussian measurement noise of 0.10 m drives the plain CBF-QP 0.0234 m into the obstacle, and a 3 sigma margin restores a clearance of 0.2671 m.'
  numbers: []
  evidence: {chapter: notebooks/10_robustness, check: check-ch10-noise}
- id: B20
  paper: B
  section: 'Abstract'
  kind: 'scope'
  where: 'Abstract'
  claim: 'MPC can suffer from a high computational cost.'
  verdict: 'not testable as stated'
  reason: 'The paper reports no timing; the book finds most of its per-step cost in rebuilding the solver, which one parametric warm-started solver avoids with the same trajectories (fast and slow paths agree to 1e-6), the speed-up being machine dependent, printed and not asserted.'
  numbers: ["1e-6"]
  evidence: {chapter: notebooks/03_lian_corrected, check: check-ch03-speed}
- id: B21
  paper: B
  section: 'IV Discussion, case I (Tables I-II)'
  kind: 'result'
  where: 'Table II (and "all MPC-CBF algorithms are tested with N = 10")'
  claim: 'The travel times and total costs of MPC-CBF with N = 10 and $\gamma$ = 0.2, 0.5, 0.7, 0.9 in case I.'
  verdict: 'supported'
  reason: 'All four times and costs are reproduced to the printed digits with N = 10 (costs 962287, 946826, 1104570, 988671).'
  numbers: ["962287", "946826", "1104570", "988671"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B22
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Table III'
  claim: 'The travel times and total costs of MPC-DC at N = 5, 8, 13, 20 in case II.'
  verdict: 'supported with corrections'
  correction: 'typo fixed'
  reason: 'All four costs (752102, 599406, 643789, 644428) and three times are reproduced; the N = 13 time is a misprint, 7.2 s (72 solves, as in the author''s own data file) printed 7.5 s.'
  numbers: ["752102", "599406", "643789", "644428", "72 solves", "7.5"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B23
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Table IV'
  claim: 'The travel times and total costs of MPC-CBF with N = 10 and $\gamma$ = 0.2, 0.5, 0.7, 0.9 in case II.'
  verdict: 'supported'
  reason: 'All four times and costs are reproduced to the printed digits (costs 2405130, 2016030, 1226210, 1190030).'
  numbers: ["2405130", "2016030", "1226210", "1190030"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B24
  paper: B
  section: 'II Problem statement (model, scenarios, MPC, CBF)'
  kind: 'method'
  where: 'Section II (robot dynamics, eqs. 1-2, sampling time 0.1 s)'
  claim: 'The robot is a 2D double integrator with acceleration input, discretised as $x_{k+1} = A_d x_k + B_d u_k$ with a sampling time of 0.1 s.'
  verdict: 'supported'
  reason: 'With the exact zero-order-hold $A_d$, $B_d$ at 0.1 s every published total cost is reproduced (total cost as printed: 16/16 rows).'
  numbers: ["16/16"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B25
  paper: B
  section: 'II Problem statement (model, scenarios, MPC, CBF)'
  kind: 'method'
  where: 'Section II, eq. 3 ("we are only able to observe the robot positional information")'
  claim: 'Only the position is observed, $y_k = C x_k$.'
  verdict: 'not testable as stated'
  reason: 'Eq. 3 is never used: both formulations of section III are written in the full state $x_k$, velocities included, and the public code feeds the full state back; no observer appears, so the statement has no consequence to test.'
  numbers: []
- id: B26
  paper: B
  section: 'II Problem statement (model, scenarios, MPC, CBF)'
  kind: 'method'
  where: 'Section II (the two scenarios: start, goal, obstacles, the moving obstacle at 1 m/s, robot radius 0.5 m)'
  claim: 'Case I has one static disc of radius 2 m at (5, 5); case II a static disc of radius 2 m at (2, 4) and a disc of radius 1 m moving between (7, 6) and (9, 6) at 1 m/s; the robot is a disc of radius 0.5 m going from (0, 0) to (10, 10).'
  verdict: 'supported with corrections'
  correction: 'partly true'
  reason: 'The simulation uses exactly this scene, but the author''s animation, from which Table IV''s collision column was read, moves the obstacle at 2 m/s: the printed case II verdicts agree with it in 8/8 rows and with the simulation in 0/8.'
  numbers: ["8/8", "0/8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-verdicts}
- id: B27
  paper: B
  section: 'III Methods (MPC-DC, MPC-CBF)'
  kind: 'method'
  where: 'Section III (MPC-DC formulation as written: stage cost for k = 0..N-1, terminal weight H on x_N, g the Euclidean distance)'
  claim: 'MPC-DC minimises the stage costs for $k = 0, \dots, N-1$ plus a terminal cost on $x_N$, subject to the dynamics, $g(x_k) \ge 0$ with $g$ the Euclidean distance, and the input bounds.'
  verdict: 'supported with corrections'
  correction: 'reinterpreted'
  reason: 'The tables are reproduced (16/16 costs) by the public code''s formulation, which differs from the printed one: its terminal weight sits on $X_{N-1}$, $U_{N-1}$ and $X_N$ carry no cost, and $g$ is the squared distance minus $(r + 0.5)^2$; the printed indexing is not what produced the numbers.'
  numbers: ["16/16"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B28
  paper: B
  section: 'IV Discussion, case II (Tables III-IV)'
  kind: 'result'
  where: 'Section IV, case II ("the similar trend for travel time and total cost as in case I")'
  claim: 'Case II shows the same trends of travel time and total cost with N as case I.'
  verdict: 'refuted'
  reason: 'Case I''s time falls at every step of N (B04), case II''s does not: 10.8 s at N = 5, 7.0 s at N = 8, then up to 7.8 s at N = 20.'
  numbers: ["10.8", "7.0", "7.8"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
- id: B29
  paper: B
  section: 'I Introduction'
  kind: 'provenance'
  where: 'Section I (implementation in Python with CasADi; code at lihanlian/simple-mpc-cbf)'
  claim: 'All implementation is in Python with CasADi, and the code is public.'
  verdict: 'supported'
  reason: 'Run with casadi 3.6.5, the public code''s formulation reproduces 16/16 total costs and the step counts of the author''s committed trajectory files in 16/16 rows.'
  numbers: ["16/16"]
  evidence: {chapter: notebooks/02_lian_reproduction, check: check-ch02-tables}
# ------------------------------------------------------------------ sentences left out
omitted:
- {paper: A, where: 'Abstract', kind: motivation, opening: 'The primary challenge is to design feedback controls'}
- {paper: A, where: 'Abstract', kind: background, opening: 'Various control algorithms, such as the control barrier function-based quadratic programming'}
- {paper: A, where: 'Abstract', kind: motivation, opening: 'The goal of this study is to enhance the safety and mitigation'}
- {paper: A, where: 'Section 1', kind: background, opening: 'By monitoring speed, distance, and potential hazards, collision avoidance systems'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Multi-agent systems have recently gained significant attention'}
- {paper: A, where: 'Section 1', kind: background, opening: 'These systems consist of multiple interacting agents'}
- {paper: A, where: 'Section 1', kind: background, opening: 'However, their implementation often requires novel control strategies'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Existing robot navigation methods frequently rely on navigation functions'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Other approaches draw inspiration from natural swarm behaviors'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Control barrier functions (CBFs) offer additional advantages by ensuring safety across diverse operational conditions'}
- {paper: A, where: 'Section 1', kind: motivation, opening: 'Enhanced safety in agricultural fields not only minimizes accidents'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Despite these advancements, existing research lacks a unified framework'}
- {paper: A, where: 'Section 1', kind: background, opening: 'Furthermore, safety conditions often defined via the forward invariance of safe sets remain insufficiently validated'}
- {paper: A, where: 'Section 1', kind: motivation, opening: 'This approach is particularly relevant in agricultural settings, where multiple wheeled mobile robots'}
- {paper: A, where: 'Section 1', kind: motivation, opening: 'This is particularly relevant in agricultural settings, where obstacles such as crops'}
- {paper: A, where: 'Section 1', kind: organisation, opening: 'The remainder of this work is structured as follows'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'These frameworks form the foundation for developing robust and adaptive control strategies'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Control theory broadly aims to manipulate dynamic systems'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Classical approaches often focus on linear time-invariant (LTI)'}
- {paper: A, where: 'Section 2', kind: background, opening: 'While modern methods prioritize robustness, adaptability, and MIMO system compatibility'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'This trade-off between classical and modern methods highlights the need'}
- {paper: A, where: 'Section 2', kind: background, opening: 'For motion planning in cluttered environments, rapidly exploring random trees'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Despite their advantages, such as computational simplicity'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'These shortcomings underscore the need for more reliable and efficient motion planning'}
- {paper: A, where: 'Section 2', kind: background, opening: 'In multi-agent decision-making scenarios involving non-cooperative agents, game theory'}
- {paper: A, where: 'Section 2', kind: background, opening: 'While game theory enhances risk management and strategic reasoning'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'These challenges highlight the importance of integrating game-theoretic approaches'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Artificial intelligence (AI) technologies further augment WMR autonomy'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Despite their benefits, such as reduced human error and 24/7 availability'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'Addressing these challenges is critical for realizing the full potential of AI'}
- {paper: A, where: 'Section 2', kind: motivation, opening: 'Among these approaches, control barrier functions (CBFs) are particularly critical'}
- {paper: A, where: 'Section 2', kind: background, opening: 'CBFs provide a systematic framework to define and maintain safe sets during operation'}
- {paper: A, where: 'Section 2', kind: organisation, opening: 'When comparing control barrier function-based quadratic programming (CBF-QP) and adaptive model predictive control'}
- {paper: A, where: 'Section 2', kind: background, opening: 'Additionally, AMPC relies on accurate system models'}
- {paper: A, where: 'Section 2', kind: background, opening: 'In summary, the choice between CBF-QP and AMPC depends on the specific requirements'}
- {paper: A, where: 'Section 2', kind: future work, opening: 'A hybrid approach that combines the strengths of both methods could offer a promising solution'}
- {paper: A, where: 'Section 3', kind: motivation, opening: 'The current work is motivated by the growing interest in autonomous wheeled mobile robots'}
- {paper: A, where: 'Section 3', kind: motivation, opening: 'Research into the control of autonomous wheeled mobile robotic platforms in unstructured'}
- {paper: A, where: 'Section 3', kind: motivation, opening: 'For safe navigation in such challenging conditions, wheeled mobile robots must be equipped'}
- {paper: A, where: 'Section 3', kind: background, opening: 'These systems rely on sensors, cameras, and advanced algorithms'}
- {paper: A, where: 'Section 3', kind: motivation, opening: 'Ensuring reliable and consistent performance of these collision avoidance mechanisms is critical'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Wheeled Robots: Typically used in relatively flat and even terrains'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Other Environments: In uneven, rocky, or muddy terrains'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Wheeled Robots: Generally, they offer high speed and efficiency on flat surfaces'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Other Environments: In environments with dense vegetation or narrow pathways'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Wheeled Robots: Often used for tasks like planting, spraying, harvesting'}
- {paper: A, where: 'Section 3 (bullets)', kind: background, opening: 'Other Environments: In environments requiring precise navigation'}
- {paper: A, where: 'Section 3.1', kind: definition, opening: 'The boundary of the region in the multi-agent collision avoidance problem for WMRs is a fundamental concept'}
- {paper: A, where: 'Section 3.1', kind: motivation, opening: 'This approach is particularly important in dynamic and unpredictable environments, such as agricultural fields'}
- {paper: A, where: 'Section 3.1', kind: background, opening: 'A multi-agent system with N > 1 WMRs presents significant challenges'}
- {paper: A, where: 'Section 3.2', kind: definition, opening: 'Define the zero-superlevel set of the handcrafted control barrier function (HCBF)'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'The interplay between the CLF and CBF constraints is crucial in collision avoidance'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'The system must ensure stability (via CLF) while avoiding collisions (via CBF)'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'The distinction between interior equilibria and boundary equilibria helps in understanding'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'The concepts of interior equilibria, boundary equilibria, and states where both CLF and CBF are active are central'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'These concepts help in balancing the competing objectives of stability'}
- {paper: A, where: 'Section 3.3', kind: motivation, opening: 'The mathematical formulations provide a framework for designing control inputs'}
- {paper: A, where: 'Section 3.3', kind: definition, opening: 'The Lagrangian associated with the control law provides a mathematical framework'}
- {paper: A, where: 'Section 4 (Figure 7)', kind: definition, opening: 'The graphical representation of the agricultural area provides a clear visualization'}
- {paper: A, where: 'Section 4 (Figure 7)', kind: definition, opening: 'Black circles denote potential barriers or obstacles'}
- {paper: A, where: 'Section 4 (Figure 7)', kind: definition, opening: 'To enhance clarity, both the vertical and horizontal axes are labeled in meters'}
- {paper: A, where: 'Section 4', kind: background, opening: 'Control barrier functions (CBFs) are essential mathematical tools in control theory'}
- {paper: A, where: 'Section 4', kind: background, opening: 'Analogous to how Lyapunov functions ensure stability, CBFs provide a systematic framework'}
- {paper: A, where: 'Section 4 (Figure 9)', kind: definition, opening: 'The black circles represent potential obstructions, while the red line depicts the trajectory of the DWMR'}
- {paper: A, where: 'Section 4 (Figure 9)', kind: definition, opening: 'Both the horizontal and vertical axes are clearly labeled'}
- {paper: A, where: 'Section 4', kind: motivation, opening: 'This adaptability is particularly crucial in dynamic environments'}
- {paper: A, where: 'Section 4', kind: motivation, opening: 'This capability is particularly valuable in agricultural applications, where multiple robots may be deployed'}
- {paper: A, where: 'Section 4', kind: motivation, opening: 'This stability is critical for applications in unpredictable environments'}
- {paper: A, where: 'Section 4', kind: motivation, opening: 'This capability is particularly valuable in safety-critical applications, where even minor deviations'}
- {paper: A, where: 'Section 4 (Table 1)', kind: background, opening: 'Control barrier functions (CBFs) are widely recognized for their ability to ensure obstacle avoidance'}
- {paper: A, where: 'Section 4 (Table 1)', kind: background, opening: 'CBFs operate within a quadratic programming framework'}
- {paper: A, where: 'Section 4 (Table 1)', kind: background, opening: 'In contrast, RRTs are sampling-based motion planning algorithms'}
- {paper: A, where: 'Section 4 (Table 1)', kind: background, opening: 'RRTs are designed to efficiently discover collision-free paths by randomly sampling'}
- {paper: A, where: 'Section 4 (Table 1)', kind: background, opening: 'On the other hand, RRT focuses on path discovery and exploration'}
- {paper: A, where: 'Section 4 (Table 2)', kind: motivation, opening: 'This is particularly advantageous in scenarios where real-time adaptability and safety are paramount'}
- {paper: A, where: 'Section 4 (Table 2)', kind: background, opening: 'The choice between CBF-QP and AMPC ultimately depends on the specific requirements'}
- {paper: A, where: 'Section 4 (Table 2)', kind: future work, opening: 'In some cases, a hybrid approach that combines the strengths of both methods could be highly beneficial'}
- {paper: A, where: 'Section 4 (Table 2)', kind: future work, opening: 'For instance, integrating CBF-QP for real-time safety enforcement with AMPC'}
- {paper: A, where: 'Section 4 (Table 2)', kind: motivation, opening: 'These advantages are particularly critical in applications where real-time decision-making'}
- {paper: A, where: 'Section 4 (Table 2)', kind: background, opening: 'The choice between these methods should be guided by the specific requirements'}
- {paper: A, where: 'Section 4 (Table 2)', kind: future work, opening: 'In some cases, a hybrid approach that leverages the strengths of both CBF-QP and AMPC'}
- {paper: A, where: 'Section 5', kind: organisation, opening: 'This paper presents a collision avoidance system for smart agriculture'}
- {paper: A, where: 'Section 5', kind: motivation, opening: 'Collision avoidance systems (CASs) are critical in agricultural environments'}
- {paper: A, where: 'Section 5', kind: organisation, opening: 'This study focuses on enhancing the safety and collision mitigation capabilities'}
- {paper: A, where: 'Section 5', kind: background, opening: 'Control barrier functions (CBFs) are mathematical tools in control theory that enforce safety requirements'}
- {paper: A, where: 'Section 5', kind: background, opening: 'By providing a systematic framework to guarantee that a system operates within predefined safe bounds'}
- {paper: A, where: 'Section 5', kind: motivation, opening: 'This is particularly important in dynamic and unpredictable environments, such as agricultural fields, where obstacles'}
- {paper: A, where: 'Section 5', kind: future work, opening: 'The potential for a CBF-RRT hybrid approach further underscores the versatility'}
- {paper: B, where: 'Abstract', kind: motivation, opening: 'Motion planning is one of the most common task for robotics system'}
- {paper: B, where: 'Abstract', kind: background, opening: 'Model Predictive Control (MPC) is known for its capability of handling operational constraints'}
- {paper: B, where: 'Abstract', kind: background, opening: 'MPC has been widely used for robot motion planning problem'}
- {paper: B, where: 'Abstract', kind: background, opening: 'Control Barrier Function (CBF) is another technique that has been widely used'}
- {paper: B, where: 'Abstract', kind: background, opening: 'CBF ensures the safety by linking the control input and safety constraints through its Lie derivative'}
- {paper: B, where: 'Section I-A', kind: motivation, opening: 'Safety-critical motion planning is one the most fundamental task'}
- {paper: B, where: 'Section I-A', kind: motivation, opening: 'From robot arm to legged robot, or from autonomous vehicle'}
- {paper: B, where: 'Section I-A', kind: motivation, opening: 'Having robot violate the safety constraint'}
- {paper: B, where: 'Section I-A', kind: motivation, opening: 'Therefore, research on safety-critical motion planning algorithm is indeed critical'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'With the improvement of hardware performance enabling more complex and intensive online computation'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'Moreover, hardware advancement also accelerates the development of deep learning'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'Many researchers are now working on utilizing the power of generative model'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'All these factors make MPC both a hot research area and practical tool'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'CBF is another powerful techniques that utilize nice math properties'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'For a control affine system, once an appropriate CBF is found'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'CBF is often used together with Control Lyapunov Function (CLF)'}
- {paper: B, where: 'Section I-A', kind: background, opening: 'Both CBF and CLF are becoming more popular in the field of robotics research'}
- {paper: B, where: 'Section I-A', kind: organisation, opening: 'This project aims to study these important techniques'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'MPC has been widely used for many robotics application'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'There is study on using MPC with Bezier Curves for autonomous driving'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'Nonlinear MPC is used together with Augmented Lagrangian'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'For legged robot, researcher also proposed a unified MPC framework'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'However, most literature use Euclidean distance between the robot and obstacle'}
- {paper: B, where: 'Section I-B', kind: motivation, opening: 'This motivates the study on the using the CBF approach'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'CBF is becoming more popular and it tends to appear more frequently'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'The application of CBF-based quadratic program has been demonstrated in the domain of adaptive cruise control'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'Combination of CBF and MPC has been systematically investigated for the discrete-time control system'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'There is also study that uses CBF to ensure multi-layered safety for legged robot'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'The advancement of deep learning also enrich the study of CBF'}
- {paper: B, where: 'Section I-B', kind: background, opening: 'Data-driven, machine learning based approach to reduce model uncertainty'}
- {paper: B, where: 'Section I-B', kind: organisation, opening: 'Due to the time constraint, only model-based approach will be discussed'}
- {paper: B, where: 'Section I-C', kind: organisation, opening: 'The report is organized as follows'}
- {paper: B, where: 'Section I-C', kind: organisation, opening: 'In section III, formulation of different types of algorithms'}
- {paper: B, where: 'Section I-C', kind: organisation, opening: 'Section IV provides figures and discussion of each algorithms'}
- {paper: B, where: 'Section I-C', kind: organisation, opening: 'Finally, section V concludes the report'}
- {paper: B, where: 'Section II', kind: definition, opening: 'The state space contains four state variables'}
- {paper: B, where: 'Section II', kind: definition, opening: 'where x, y are the position at x and y axis'}
- {paper: B, where: 'Section II (MPC)', kind: definition, opening: 'MPC is essentially a control algorithm that solves optimal control input'}
- {paper: B, where: 'Section II (MPC)', kind: definition, opening: 'The prediction horizon N is often set in advance'}
- {paper: B, where: 'Section II (MPC)', kind: definition, opening: 'where x_{k+1} = A_d x_k + B_d u_k stands for the constraints of system dynamics'}
- {paper: B, where: 'Section II (MPC)', kind: background, opening: 'Normally there will also be constraints such as g(x)'}
- {paper: B, where: 'Section II (MPC)', kind: definition, opening: 'Once the control input u is solved, it is applied at time step k = 0'}
- {paper: B, where: 'Section II (MPC)', kind: definition, opening: 'In this way, the constrained optimization problem is solved in a receding horizon fashion'}
- {paper: B, where: 'Section II (CBF)', kind: background, opening: 'CBF is a technique that guarantee safety through the use of set invariance'}
- {paper: B, where: 'Section II (CBF), eqs. 4-6', kind: definition, opening: 'Let''s consider a safe set C defined as the superlevel set'}
- {paper: B, where: 'Section II (CBF), eq. 7', kind: definition, opening: 'For a control affine system define as below'}
- {paper: B, where: 'Section III', kind: organisation, opening: 'Two different algorithms are used for robot motion planning task in this study'}
- {paper: B, where: 'Section III', kind: definition, opening: 'In both cases, the purpose of the robot is to navigate to the goal state'}
- {paper: B, where: 'Section III (MPC-DC)', kind: definition, opening: 'Q and R are the constant matrices that assign the weight of penalty'}
- {paper: B, where: 'Section III (MPC-CBF)', kind: definition, opening: 'L_f h(x_k) is the Lie derivative of function h(x) along the vector field f'}
- {paper: B, where: 'Section III (MPC-CBF)', kind: definition, opening: 'Q, R and H are the same weight matrices as defined in the MPC-DC algorithm'}
- {paper: B, where: 'Section V', kind: organisation, opening: 'In conclusion, this project studied both the concept of MPC and CBF'}
# ------------------------------------------------------------------ verdicts revisited
# The nine verdicts an independent review disputed (three strongly: A01, A14, B07), each
# re-decided against the rubric; 'was' is the verdict before, the ledger holds the new one.
revisions:
- {id: A01, was: refuted, why: 'The 93 % is a real cell of Table 1 (92.86 %), so the abstract misattributes and cherry-picks rather than invents; and refuting one instance of the steady-state claim while A33 calls the general claim untestable was inconsistent. Now the table reading is supported with a reinterpretation and the improvement itself points to A33.'}
- {id: A14, was: refuted, why: 'Section 3.3 is an equilibrium analysis, and its conclusion (case 1 holds no equilibrium but the goal) is right for the paper''s driftless robots; only the stated reason, $\gamma(V) < 0$, is wrong. The random QPs with arbitrary drift tested a reading the paper does not make, so they now decide only the wrong reason.'}
- {id: B07, was: refuted, why: 'Case II has the same profile as case I (sampled contact at -2e-09 m, sub-millimetre dips between samples), which B03 accepts as the paper''s "glancing collision"; judged alike, case II''s "fails to avoid collision" is the same contact. The animation explains the moving-obstacle verdicts (B11), not whether MPC-DC touches the static disc.'}
- {id: A27, was: not testable as stated, why: 'Chapter 9 measures the controller time per step; asserted as a bound that holds on any machine (below a tenth of the control period, with the AMPC slower), it decides the real-time claim, which the paper makes without numbers.'}
- {id: A08, was: supported, why: '"Scalable" is a claim about computation, and no check asserts how the computation scales; only the collision-free half is decided, so the verdict is partly true, consistent with A27 being decided only once its timing is asserted.'}
- {id: A12, was: supported, why: 'The evidence shows only the "hard" half (the hand-made set is too large); it does not show that a subset CBF is the practical route, and chapter 4''s value-function CBF recovers the whole kernel.'}
- {id: A21, was: refuted, why: 'The wording is partly right: chapter 5''s wind example has a safe, attracting interior equilibrium. What is wrong is the boundary half: boundary equilibria are on $h = 0$ (safe) and undesired, not at risk.'}
- {id: A20, was: supported, why: 'The decomposition holds only after correcting eq. 31 (columns, not rows) and dropping eq. 51(i)''s "for all x", and chapter 6 derives the sets without the region conditions of eqs. 30-33, so "supported" needed the typo-fixed qualifier.'}
- {id: B16, was: supported, why: 'The paper attaches the range [0, 1] to the continuous-time condition (8), where it does not fit; the ledger had silently rewritten the claim as a discrete-time CBF. The rewrite is now named as a reinterpretation.'}
