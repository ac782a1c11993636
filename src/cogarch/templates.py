"""The package's HTML templates (Jinja2), loaded once, with autoescaping on.

Every page cogarch writes (the experiment's report, a ``learn`` run's report) is a template in
a ``templates/`` folder of its package, rendered with autoescaping, so that no text from results,
data or configuration reaches a page as markup.
"""

from __future__ import annotations

from functools import cache

import jinja2

__all__ = ["template"]


@cache
def template(package: str, name: str) -> jinja2.Template:
    """The template ``name`` of ``package``'s ``templates/`` folder."""
    environment = jinja2.Environment(
        loader=jinja2.PackageLoader(package, "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )
    return environment.get_template(name)
