"""The reproduction layer: the papers' and the chapters' instances, experiments and figures.

It may import the library (every other ``cbfkit`` module); no library module imports it
(``tests/test_layers.py`` checks this). One subpackage per paper, named after its key in
``book/references.bib``, plus the chapters' own material:

``lian2024``      paper B (Lian 2024, MPC-DC vs MPC-CBF): :mod:`~cbfkit.papers.lian2024.scenario`
                  (``CASE1``, ``CASE2``, the published rows), :mod:`~cbfkit.papers.lian2024.published_mpc`
                  (the published formulation, bit for bit), the audit, the corrected controllers,
                  the speed comparison and the figures
``amertet2025``   paper A (Amertet & Gebresenbet 2025, CBF-QP for unicycles): the scenes ``S0``-``S2``,
                  ``FIELD8``, Tables 1-2 and their arithmetic, the printed KKT regions (errata), the
                  baselines experiment and the figures
``chapters``      chapter-only scenes and experiments (chapter 1 basics, chapter 5 KKT verification,
                  chapter 10 robustness) and the chapters' comparisons (chapters 8, 9)
``registry``      the experiments ``python -m cbfkit reproduce NAME`` runs; ``output`` their files
``claims``        the claims ledger of both papers (``claims.yaml``): verdicts, evidence, the book page,
                  ``python -m cbfkit claims``
"""
