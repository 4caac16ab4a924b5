"""The one JSON serialiser: complex numbers, non-finite floats and numpy values."""
import json
import math

import numpy as np

from continuation.records import Root, to_jsonable


def test_complex_nan_inf_and_numpy_values():
    data = {"z": 1 - 2j, "nan": math.nan, "inf": (math.inf, -math.inf),
            "array": np.array([0.5 + 1j, 2.0]), "scalar": np.float64(0.25), "count": np.int64(7)}
    out = to_jsonable(data)
    assert out == {"z": {"re": 1.0, "im": -2.0}, "nan": None, "inf": ["inf", "-inf"],
                   "array": [{"re": 0.5, "im": 1.0}, {"re": 2.0, "im": 0.0}],
                   "scalar": 0.25, "count": 7}
    assert type(out["count"]) is int and type(out["scalar"]) is float
    json.dumps(out, allow_nan=False)     # strict JSON


def test_dataclass_records_are_serialised_field_by_field():
    root = Root(omega=0.5 + 0.25j, multiplicity=1, residual=1e-16, precision="double")
    out = to_jsonable(root)
    assert out["omega"] == {"re": 0.5, "im": 0.25} and out["multiplicity"] == 1
