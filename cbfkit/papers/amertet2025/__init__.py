"""Paper A: Amertet & Gebresenbet (2025), CBF-QP for wheeled mobile robots (bib key ``amertet2025``).

:mod:`.scenes` (``S0``-``S2``, ``FIELD8``, ``benchmark_scene``), :mod:`.tables` (Tables 1-2 as
printed and their "% change" arithmetic), :mod:`.errata` (the printed KKT case regions),
:mod:`.experiments` (CBF-QP vs RRT vs adaptive MPC), :mod:`.figures` and :mod:`.baseline_figures`.
"""
