"""hdmdpy: the Python side of the hdmd suite, one package that the workflow scripts
(workflows/scripts/), the benchmark gate (benchmarks/) and the tests (tests/) import.

  common     the atomic writer (text, JSON with NaN as null, figures), input errors, formatting
  formats    the engine's files read and written independently of the engine (state files,
             event logs, summaries), overlaps, Henderson's equation of state
  machine    what the machine is (/proc/cpuinfo, load)
  table1     the paper's Table 1 rows and their populations
  enginerun  running `hdmd run` and comparing event logs (tests)
  states     seedable test states; refmd: a tiny independent event-driven MD (the oracle)
  bench      the benchmark gate's scenes, kernel and comparison

Installed editable into .venv (requirements.txt: `-e .`), so an edit here is seen at once.
"""
