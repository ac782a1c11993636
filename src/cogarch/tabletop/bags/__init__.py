"""A robot's ROS bags in and out: ``cogarch import-bag`` and ``--record-bag``.

- :mod:`~cogarch.tabletop.bags.mapping`: the TOML mapping from topics to modalities, checked;
- :mod:`~cogarch.tabletop.bags.read`: bags → observations, with the simulated robot's sensing;
- :mod:`~cogarch.tabletop.bags.importer`: the dataset directory ``cogarch learn`` reads;
- :mod:`~cogarch.tabletop.bags.write`: the simulated robot records bags.

Reading and writing go through ``rosbags`` (pure Python; the ``bags`` extra), imported only
here, so the rest of cogarch runs without it.
"""
