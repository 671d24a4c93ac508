"""Reference solutions of the book's coding exercises, one module per chapter.

Each chapter's notebook shows its module in the (hidden) solution of its coding
exercise (``literalinclude``); ``tests/test_exercises.py`` checks every solution
against the package and against an independent computation.
"""
