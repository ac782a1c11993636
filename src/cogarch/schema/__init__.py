"""JSON Schemas of cogarch's output files, generated from dataclasses, and a validator for them.

- :mod:`cogarch.schema.generate` — a JSON Schema from dataclasses and their field docstrings;
- :mod:`cogarch.schema.validate` — checks a value against such a schema, naming the bad key path;
- :mod:`cogarch.schema.markdown` — a table of key paths, types and meanings from a schema.

The schemas themselves are declared where their files are written (``cogarch.results_schema``
for ``results.json``) and shipped here as ``*.schema.json``.
"""
