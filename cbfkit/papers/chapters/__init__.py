"""Chapter-only material: the scenes and experiments that belong to no paper.

:mod:`.basics_scenario` and :mod:`.basics` (chapter 1), :mod:`.kkt` (chapter 5, the closed-form
CLF-CBF QP checked against cvxpy), :mod:`.robustness_scenario` and :mod:`.robustness` (chapter 10),
:mod:`.benchmarks` (the comparisons of chapters 8 and 9 against cvxpy and OMPL).
"""
