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
    # The plots are the states, at the shown samples.
    assert [p["label"] for p in s["plots"]] == ["x", "theta", "x'", "theta'"]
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
