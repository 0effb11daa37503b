"""The JSON narrowing helpers (`json_types`): what they accept, and the error naming the
value's place for what they refuse."""

import json

import pytest

from screwbench.json_types import as_float, as_object, as_optional_float


def test_a_number_read_back_from_json_narrows_to_a_float():
    tree = json.loads('{"f": 2, "g": -0.5, "h": null, "o": {"k": 1}}')
    assert as_float(tree["f"], "f") == 2.0 and isinstance(as_float(tree["f"], "f"), float)
    assert as_float(tree["g"], "g") == -0.5
    assert as_optional_float(tree["h"], "h") is None
    assert as_object(tree["o"], "o") == {"k": 1}


@pytest.mark.parametrize("value", [True, "1.0", [1.0], {"x": 1.0}, None])
def test_anything_but_a_number_is_refused_naming_its_place(value):
    with pytest.raises(TypeError, match="summary.f: a number expected"):
        as_float(value, "summary.f")


@pytest.mark.parametrize("value", [[1], "x", 3.0, None])
def test_anything_but_an_object_is_refused_naming_its_place(value):
    with pytest.raises(TypeError, match="row.summary: a JSON object expected"):
        as_object(value, "row.summary")
