"""The live setup workbench: ``fourdof serve VEHICLE`` (a local page that answers as you edit).

* :mod:`.setup_keys` — the editable setup keys, derived from the vehicle file itself;
* :mod:`.evaluate` — one edit set -> loader validation -> the balance audit of ``compare``;
* :mod:`.save` — the edited setup written next to the base as a TOML the loader reads;
* :mod:`.app` — the ASGI app (Starlette): the page, its scripts and a small JSON API;
* :mod:`.server` — running it with uvicorn on loopback.

The design and the reasons for the stack are in ``docs/workbench.md``.
"""
