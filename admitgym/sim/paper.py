"""The paper's measured figures (Tables 2, 3 and 4), for side-by-side comparison with the twin."""

from __future__ import annotations

#: Table 2: std over period B of Experiment I (hand). Table 3: std from t = 1.58 s to 4.0 s of Experiment II
#: (contact). Table 4: std of the 15 Hz high-pass filtered f_c, t = 0 to 13 s, Experiment III (circle).
PAPER: dict[str, dict[str, dict[str, object]]] = {
    "hand": {
        "cN": {"q": 2.53e-3, "v": 2.17e-2, "a": 2.32, "j": 2.99e2, "f_c": 7.21},
        "cP": {"q": 6.91e-4, "v": 0.18e-2, "a": 0.19, "j": 1.00e2, "f_c": 0.81},
    },
    "contact": {
        "cN": {"q": 1.65e-4, "v": 4.88e-3, "a": 0.60, "j": 1.55e2, "f_c": 1.95},
        "cP": {"q": 1.20e-4, "v": 1.66e-3, "a": 0.19, "j": 0.96e2, "f_c": 0.75},
    },
    "circle": {
        "cN": {"f_c_hp": [2.48, 2.30, 0.86, 0.17, 0.11, 0.06]},
        "cP": {"f_c_hp": [0.70, 0.93, 0.35, 0.08, 0.06, 0.04]},
    },
}

TABLES = {"hand": "Table 2", "contact": "Table 3", "circle": "Table 4"}
FIGURES = {"hand": "Fig. 8", "contact": "Fig. 9", "circle": "Fig. 10"}
UNITS = {"q": "rad", "v": "rad/s", "a": "rad/s^2", "j": "rad/s^3", "f_c": "Nm"}
