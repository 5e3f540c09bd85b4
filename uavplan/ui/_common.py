"""Small pieces the widgets share: message HTML, CSS class names, callbacks, display."""

from __future__ import annotations

import html
from collections.abc import Callable
from typing import Any

ERROR_COLOUR = "#b00020"
OK_COLOUR = "#1b7a1b"
MUTED_COLOUR = "#666666"


def message_html(text: str, kind: str = "info") -> str:
    """``text`` escaped and coloured for an ``ipywidgets.HTML`` (kind: info, error, ok, muted)."""
    colour = {"error": ERROR_COLOUR, "ok": OK_COLOUR, "muted": MUTED_COLOUR}.get(kind)
    body = html.escape(text)
    return f'<span style="color:{colour}">{body}</span>' if colour else f"<span>{body}</span>"


def html_widget(css_class: str, value: str = ""):
    """An ``ipywidgets.HTML`` with a CSS class (the browser tests find widgets by it)."""
    import ipywidgets as w

    out = w.HTML(value)
    out.add_class(css_class)
    return out


def button(description: str, css_class: str, *, icon: str = "", style: str = "", tooltip: str = "", width: str = ""):
    """An ``ipywidgets.Button`` with a CSS class."""
    import ipywidgets as w

    layout = w.Layout(width=width) if width else w.Layout()
    b = w.Button(description=description, icon=icon, button_style=style, tooltip=tooltip or description,
                 layout=layout)
    b.add_class(css_class)
    return b


class Callbacks:
    """A list of listeners called with one argument; a failing listener does not stop the others."""

    def __init__(self) -> None:
        self._listeners: list[Callable[[Any], None]] = []

    def add(self, listener: Callable[[Any], None]) -> None:
        self._listeners.append(listener)

    def __call__(self, value: Any) -> None:
        errors = []
        for listener in list(self._listeners):
            try:
                listener(value)
            except Exception as exc:  # report after every listener had its turn
                errors.append(exc)
        if errors:
            raise errors[0]


class WidgetMixin:
    """``display(obj)`` shows ``obj.widget``."""

    widget: Any

    def _repr_mimebundle_(self, **kwargs):
        return self.widget._repr_mimebundle_(**kwargs)
