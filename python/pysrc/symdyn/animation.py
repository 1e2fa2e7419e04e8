"""``symdyn.animate``: a compiled model drawn along a run, as one self-contained HTML page (the
page ``symdyn::viz`` writes: the scene in 3-D, play/pause, a time slider, speed, orbit/pan/zoom and
the time plots linked to the playhead; ``page.html#t=<seconds>`` opens one instant, paused)."""

import html as _html

from . import _symdyn


class Animation:
    """A written page: ``html`` (its text), ``save(path)``, and in Jupyter it shows inline."""

    def __init__(self, text):
        self.html = text

    def save(self, path):
        """Writes the page to ``path`` (open it in any browser, offline); returns the path."""
        with open(path, "w", encoding="utf-8") as f:
            f.write(self.html)
        return path

    def _repr_html_(self):
        # The page in a frame of its own (its script and styles kept apart from the notebook's).
        return ('<iframe style="width:100%;height:640px;border:0" sandbox="allow-scripts" srcdoc="'
                + _html.escape(self.html, quote=True) + '"></iframe>')

    def __len__(self):
        return len(self.html)


def animate(compiled, t, x, r=None, path=None, title="symdyn", max_frames=1001, shapes=None,
            xy=None, follow=None, hide=None):
    """The model of ``compiled`` (from ``symdyn.compile``) drawn along the run ``t`` (n times) and
    ``x`` (n x states, as ``simulate`` returns them), with the inputs ``r`` (n x inputs, or none:
    zeros), which are plotted beside the states. The scene is the model's own: each body as a link
    between its joint points, its mass centre, its ellipsoid of equal inertia and its axes, over a
    grid on the ground. At most ``max_frames`` samples are shown (evenly spaced). Written to
    ``path`` if one is given. Axes carry the units the model declares.

    - ``shapes``: a list of dictionaries, each a shape fixed in a body (in its frame, at its mass
      centre): ``body`` (its name), ``kind`` (``"box"`` with ``size``; ``"sphere"`` with ``radius``;
      ``"ellipsoid"`` with ``semi_axes``; ``"cylinder"`` or ``"capsule"`` with ``radius`` and
      ``length``, along z; ``"mesh"`` with ``path`` to an STL or OBJ file and ``scale``), and
      optionally ``offset``, ``axis`` (the shape's z along it), ``color`` (three numbers in [0, 1]),
      ``opacity`` and ``name``.
    - ``hide``: names of bodies whose default drawing the shapes replace.
    - ``xy``: pairs of column names plotted one against the other, such as ``[("theta", "theta'")]``.
    - ``follow``: the name of a body, or of a shape, for the camera to ride along with.

    >>> import numpy as np, symdyn
    >>> cp = symdyn.compile(symdyn.models.cart_pole())
    >>> t, x, names = cp.simulate([0.0, 0.1, 0.0, 0.0], 1.0, 0.01)
    >>> page = symdyn.animate(cp, t, x, shapes=[{"body": "A", "kind": "box", "size": [0.4, 0.16, 0.2]}],
    ...                       xy=[("theta", "theta'")], follow="A")
    >>> page.html.startswith("<!DOCTYPE html>")
    True
    """
    page = Animation(_symdyn.animate(compiled, t, x, r, title, max_frames, shapes, xy, follow, hide))
    if path is not None:
        page.save(path)
    return page
