"""symdyn.animate: the page of a compiled model along a run, and its refusals."""

import json
import pickle
import re

import numpy as np
import pytest

import symdyn


def scene_of(page):
    m = re.search(r'<script type="application/json" id="symdyn-scene">(.*?)</script>', page.html, re.S)
    return json.loads(m.group(1))


def test_a_run_animates_with_every_sample_shown_up_to_the_limit():
    cp = symdyn.compile(symdyn.models.cart_pole())
    t, x, _ = cp.simulate([0.0, 0.1, 0.0, 0.0], 2.0, 0.01)
    page = symdyn.animate(cp, t, x, title="cart & pole")
    assert page.html.startswith("<!DOCTYPE html>")
    s = scene_of(page)
    assert s["title"] == "cart & pole"
    assert len(s["times"]) == len(t) == 201
    assert s["times"][0] == 0.0 and abs(s["times"][-1] - 2.0) < 1e-12
    # The model's own drawing: two bodies' marks, the pole's ellipsoid, its link from the cart.
    assert len(s["markers"]) == 2 and len(s["ellipsoids"]) == 1 and any(line["link"] for line in s["lines"])
    # The plots are the states and the input, at the shown samples, with the model's units.
    assert [p["label"] for p in s["plots"]] == ["x [m]", "theta [rad]", "x' [m/s]", "theta' [rad/s]", "F_c [N]"]
    assert np.allclose(s["plots"][1]["values"], x[:, 1])
    fewer = scene_of(symdyn.animate(cp, t, x, max_frames=50))
    assert len(fewer["times"]) <= 51 and fewer["times"][-1] == s["times"][-1]
    assert "<iframe" in page._repr_html_()


def test_the_page_is_saved_where_asked(tmp_path):
    cp = symdyn.compile(symdyn.models.cart_pole())
    t, x, _ = cp.simulate([0.0, 0.3, 0.0, 0.0], 0.5, 0.01)
    path = tmp_path / "run.html"
    page = symdyn.animate(cp, t, x, path=str(path))
    assert path.read_text(encoding="utf-8") == page.html


def test_wrong_lengths_and_an_unpickled_object_are_refused_by_name():
    cp = symdyn.compile(symdyn.models.cart_pole())
    t, x, _ = cp.simulate([0.0, 0.1, 0.0, 0.0], 0.5, 0.01)
    with pytest.raises(symdyn.LengthError, match="times"):
        symdyn.animate(cp, t[:-1], x)
    with pytest.raises(symdyn.LengthError):
        symdyn.animate(cp, t, x[:, :3])
    with pytest.raises(ValueError, match="unpickled"):
        symdyn.animate(pickle.loads(pickle.dumps(cp)), t, x)
    bad = x.copy()
    bad[3, 1] = np.nan
    with pytest.raises(Exception, match="finite"):
        symdyn.animate(cp, t, bad)


def test_shapes_plots_and_a_following_camera_from_python():
    cp = symdyn.compile(symdyn.models.cart_pole())
    t, x, _ = cp.simulate([0.0, 0.3, 0.0, 0.0], 1.0, 0.01)
    r = np.sin(t)[:, None]
    page = symdyn.animate(
        cp, t, x, r,
        shapes=[{"body": "A", "kind": "box", "size": [0.4, 0.16, 0.2], "color": [0.5, 0.5, 0.55]},
                {"body": "B", "kind": "cylinder", "radius": 0.02, "length": 1.0, "axis": [0, 1, 0],
                 "name": "pole rod"}],
        hide=["B"], xy=[("theta", "theta'")], follow="A")
    s = scene_of(page)
    assert [sh["name"] for sh in s["shapes"]] == ["A box 1", "pole rod"]
    assert s["shapes"][0]["kind"] == "box" and s["shapes"][0]["color"][0] == pytest.approx(0.5)
    # The pole's default drawing is hidden: one marker (the cart's) is left.
    assert len(s["markers"]) == 1 and not s["ellipsoids"]
    assert s["xy"][0]["x_label"] == "theta [rad]" and np.allclose(s["xy"][0]["y"], x[:, 3])
    assert s["follow"] is not None
    # The input is plotted as given.
    assert np.allclose(s["plots"][-1]["values"], np.sin(t))


@pytest.mark.parametrize("spec, words", [
    ({"kind": "box", "size": [1, 1, 1]}, "body"),
    ({"body": "Z", "kind": "box", "size": [1, 1, 1]}, "Z"),
    ({"body": "A", "kind": "cube", "size": [1, 1, 1]}, "cube"),
    ({"body": "A", "kind": "box"}, "size"),
    ({"body": "A", "kind": "box", "size": [1, 1]}, "three numbers"),
    ({"body": "A", "kind": "sphere", "radius": "big"}, "radius"),
    ({"body": "A", "kind": "sphere", "radius": 1, "colour": [1, 0, 0]}, "colour"),
])
def test_a_bad_shape_is_refused_by_name(spec, words):
    cp = symdyn.compile(symdyn.models.cart_pole())
    t, x, _ = cp.simulate([0.0, 0.3, 0.0, 0.0], 0.1, 0.01)
    with pytest.raises(ValueError, match=words):
        symdyn.animate(cp, t, x, shapes=[spec])
    with pytest.raises(symdyn.SymdynError, match="nobody"):
        symdyn.animate(cp, t, x, follow="nobody")
