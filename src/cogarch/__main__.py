"""``python -m cogarch``: the ``cogarch`` command (:mod:`cogarch.cli`)."""

from cogarch.cli import main

if __name__ == "__main__":
    main()
