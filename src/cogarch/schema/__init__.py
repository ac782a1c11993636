"""The JSON files cogarch writes, declared as dataclasses: their JSON Schemas, docs and checks.

- :mod:`cogarch.schema.shapes` — what a dataclass declares of a JSON value (each field's shape,
  whether it may be absent, its description);
- :mod:`cogarch.schema.codec` — a dataclass to JSON and back, checked against its declaration,
  naming the bad key path;
- :mod:`cogarch.schema.generate` — a JSON Schema from the dataclasses;
- :mod:`cogarch.schema.markdown` — a table of key paths, types and meanings from a schema.

The declarations themselves live where their files are written (``cogarch.results_schema`` for
the shared parts of ``results.json``) and the generated schemas are shipped here as
``*.schema.json``.
"""
