"""Paper B: H. Lian (2024), MPC-DC vs MPC-CBF for a double integrator (bib key ``lian2024``).

:mod:`.scenario` (``CASE1``, ``CASE2``, ``PAPER_ROWS``), :mod:`.published_mpc` (the published
formulation, moved verbatim: its operation order is what makes the published rows come out),
:mod:`.audit` (Tables I-IV re-run and audited), :mod:`.corrected` (DCBF MPC and HOCBF on the same
cases), :mod:`.speed` (per-step wall time against the published mode), :mod:`.figures` and
:mod:`.corrected_figures`.
"""
