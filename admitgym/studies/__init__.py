"""Studies of the tuners: comparing them (:mod:`.compare`), sweeps on Ray Tune (:mod:`.sweep`), the tuning
map report (:mod:`.report`) and its Pareto fronts (:mod:`.pareto`)."""
