# conda / Binder environment: python 3.11 plus the exact pins of requirements.txt (the same
# universal lock as make book/test; its environment markers pick the platform's packages).
# Nothing else comes from conda (tests/test_platforms.py checks it).
name: cbfkit-book
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r requirements.txt
      - -e .
