"""Shared look of the iisim figures: sizes, resolution and one colour per baseline.

Every figure colours a baseline by its position in the table's baseline order (which is
the order of :func:`iisim.geometry.pair_indices`), so "P1-P2" has the same colour in the
layout, the (u, v) coverage, the |V|^2 map and the signal plots.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps

DPI = 150
SINGLE = (6.4, 4.8)        # one panel (inches)
DOUBLE = (12.8, 5.2)       # two panels side by side

DISH_COLOUR = "saddlebrown"    # the paper's brown dish outline
PANEL_COLOUR = "black"
END_COLOUR = "darkred"         # the paper's dark red dot at the end of each track
MAP_CMAP = "Greys"             # |V|^2 map: grey so the coloured tracks stand out
MAX_LABELLED = 15              # baselines drawn one by one and named in legends

# tab10, then the light shades of tab20: the first ten baselines keep the same colours
# whatever the array size.
_PALETTE = tuple(colormaps["tab10"].colors) + tuple(colormaps["tab20"].colors[1::2])


def baseline_colour(index: int, n_baselines: int | None = None):
    """Colour of baseline number ``index`` (0-based, table order).

    tab10 for the first ten, the light tab20 shades for the next ten, cycling beyond.
    ``n_baselines`` is accepted for call-site clarity; the colour depends on ``index`` only.
    """
    return _PALETTE[index % len(_PALETTE)]


def baseline_colours(names) -> dict:
    """``{baseline name: colour}`` for baseline names in table order."""
    names = list(names)
    return {name: baseline_colour(k, len(names)) for k, name in enumerate(names)}


def unique_in_order(values) -> np.ndarray:
    """Distinct values of ``values`` in order of first appearance."""
    values = np.asarray(values)
    _, first = np.unique(values, return_index=True)
    return values[np.sort(first)]
