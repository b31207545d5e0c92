"""The paper's Table 1: its five rows and the engine's built-in population of each."""

ROW = {"mono": 1, "mono+1x50": 2, "mono+30lin": 3, "mono+200lin": 4, "lognormal": 5}
ROW_NAME = {row: pop for pop, row in ROW.items()}
POPULATIONS = list(ROW)
