# Table of contents (Jupyter Book 1.x). Every chapter is one notebook.
format: jb-book
root: book/intro
parts:
  - caption: Front matter
    chapters:
      - file: book/instructors
      - file: book/notation
  - caption: "Part I. Foundations"
    numbered: true
    chapters:
      - file: notebooks/01_cbf_basics
  - caption: "Part II. Paper B: MPC with CBFs on a double integrator"
    numbered: true
    chapters:
      - file: notebooks/02_lian_reproduction
      - file: notebooks/03_lian_corrected
  - caption: "Part III. Paper A: wheeled robots"
    numbered: true
    chapters:
      - file: notebooks/04_hj_reachability
      - file: notebooks/05_clf_cbf_kkt
      - file: notebooks/06_equilibria
      - file: notebooks/07_unicycle
      - file: notebooks/08_multi_robot
      - file: notebooks/09_baselines
  - caption: "Part IV. Beyond the papers"
    numbered: true
    chapters:
      - file: notebooks/10_robustness
      - file: notebooks/11_physics
  - caption: Back matter
    chapters:
      - file: book/claims
      - file: book/errata
      - file: book/reproducibility
      - file: notebooks/appendix_solver_check
      - file: notebooks/own_robot
      - file: book/api
      - file: book/bibliography
