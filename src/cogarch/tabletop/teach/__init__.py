"""A person as the robot's partner: ``cogarch teach`` (the protocol of paper §4.1, Fig. 7B).

The robot acts in the simulated world with its current policy; a person gives the reward and
speaks, through a localhost web page or a terminal; the robot learns online after each episode
and says what it knows. One module per job:

- :mod:`~cogarch.tabletop.teach.session`: the loop (decide, act, hear, learn, resume);
- :mod:`~cogarch.tabletop.teach.feedback`: the checks of a person's reward and utterances;
- :mod:`~cogarch.tabletop.teach.knowledge`: what the robot makes of a step and knows after an
  episode;
- :mod:`~cogarch.tabletop.teach.store`: every step in SQLite, as it happens;
- :mod:`~cogarch.tabletop.teach.web` / :mod:`~cogarch.tabletop.teach.terminal`: the two ways to
  answer;
- :mod:`~cogarch.tabletop.teach.picture`: the camera image with the chosen toy outlined;
- :mod:`~cogarch.tabletop.teach.speech`: the robot's voice (espeak-ng);
- :mod:`~cogarch.tabletop.teach.export`: a session as a dataset directory for ``cogarch learn``.

The web page needs the ``teach`` extra (Starlette, uvicorn); the rest needs nothing more.
"""
